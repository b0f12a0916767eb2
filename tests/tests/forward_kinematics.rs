//! Forward kinematics on the mechanisms other than the reference robot, compiled through
//! the build API by this crate's build script: round trips q → L(q) → FK → q at seeded
//! random states of each spec's ranges, from a warm start (1 ms at up to 1 rad/s or m/s per
//! coordinate earlier) and from the spec's home; and the singular error on the oracle's
//! mechanism, whose actuators do not determine its coordinates.

use parakin_generated::hexapod;
use parakin_kernel::Mechanism;
use parakin_runtime::{FkError, FkOptions, ForwardKinematics, SplitMix64};
use parakin_tests::test_mechanisms::{embed_robot, oracle_general};

/// States per mechanism and start.
const STATES: usize = 100;

/// The worst |q − q_true| over the round trips of `M`, from a warm start and from home.
fn round_trips<M: Mechanism<N, A, P>, const N: usize, const A: usize, const P: usize>(
    seed: u64,
) -> (f64, f64) {
    let fk = ForwardKinematics::<M, N, A, P>::new(FkOptions::default()).expect("defaults");
    let mut rng = SplitMix64::new(seed);
    let (mut warm, mut home) = (0.0f64, 0.0f64);
    for k in 0..STATES {
        let q_true: [f64; N] = core::array::from_fn(|i| {
            let [lo, hi] = M::RANGES[i];
            lo + (hi - lo) * rng.uniform()
        });
        let previous: [f64; N] =
            core::array::from_fn(|i| q_true[i] - 1e-3 * (2.0 * rng.uniform() - 1.0));
        let mut measured = [0.0; A];
        M::actuator_coordinates(&q_true, &mut measured);
        for (start, worst) in [(previous, &mut warm), (M::HOME, &mut home)] {
            let solution = fk
                .solve(&measured, &start)
                .unwrap_or_else(|e| panic!("{}: state {k}, q = {q_true:?}: {e}", M::NAME));
            let error = solution
                .q
                .iter()
                .zip(&q_true)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            *worst = worst.max(error);
        }
    }
    eprintln!(
        "{}: worst |q − q_true| {warm:e} from the previous period, {home:e} from home",
        M::NAME
    );
    (warm, home)
}

/// 1e-9 in q, as for the reference robot (J_r is well conditioned in these ranges).
fn assert_accurate(name: &str, (warm, home): (f64, f64)) {
    assert!(warm <= 1e-9, "{name}: warm start: {warm:e}");
    assert!(home <= 1e-9, "{name}: from home: {home:e}");
}

#[test]
fn hexapod_round_trips() {
    // Measured here: worst 1.5e-12 from the previous period, 9.6e-13 from home.
    assert_accurate(
        "hexapod",
        round_trips::<
            hexapod::Hexapod,
            { hexapod::DOF },
            { hexapod::ACTUATORS },
            { hexapod::PARAMETERS },
        >(0xf1_0001),
    );
}

#[test]
fn oracle_general_is_singular_everywhere() {
    // The oracle's mechanism tests the dynamics, not the kinematics: its 10 actuators do
    // not determine its 10 coordinates (J_r has lost rank, σ_min ≈ 1e-9 against entries
    // O(1)), so FK matches L but must refuse q at every state: the singular error, with the
    // residual of a converged iteration. Measured here: σ_min ≤ 3.6e-9 (rounding: J_rᵀJ_r has an
    // eigenvalue ≈ 1e-17), residual ≤ 9.7e-13.
    type General = oracle_general::OracleGeneral;
    const N: usize = oracle_general::DOF;
    const A: usize = oracle_general::ACTUATORS;
    const P: usize = oracle_general::PARAMETERS;
    let fk = ForwardKinematics::<General, N, A, P>::new(FkOptions::default()).expect("defaults");
    let mut rng = SplitMix64::new(0xf1_0002);
    let (mut largest_sigma, mut largest_residual) = (0.0f64, 0.0f64);
    for k in 0..STATES {
        let q_true: [f64; N] = core::array::from_fn(|i| {
            let [lo, hi] = General::RANGES[i];
            lo + (hi - lo) * rng.uniform()
        });
        let start: [f64; N] =
            core::array::from_fn(|i| q_true[i] - 1e-3 * (2.0 * rng.uniform() - 1.0));
        let mut measured = [0.0; A];
        General::actuator_coordinates(&q_true, &mut measured);
        match fk.solve(&measured, &start) {
            Err(FkError::Singular {
                sigma_min, report, ..
            }) => {
                assert!(report.converged, "state {k}: {report:?}");
                largest_sigma = largest_sigma.max(sigma_min);
                largest_residual = largest_residual.max(report.residual);
            }
            other => panic!("state {k}: {other:?}"),
        }
    }
    eprintln!("general: σ_min ≤ {largest_sigma:e}, residual ≤ {largest_residual:e}");
    assert!(largest_sigma < 1e-6 && largest_residual <= 1e-10);
}

#[test]
fn embed_robot_round_trips() {
    // Measured here: worst 6.9e-12 from the previous period, 1.1e-11 from home.
    assert_accurate(
        "embed_robot",
        round_trips::<
            embed_robot::EmbedRobot,
            { embed_robot::DOF },
            { embed_robot::ACTUATORS },
            { embed_robot::PARAMETERS },
        >(0xf1_0003),
    );
}

/// The round trips of the mechanism the registry hands over.
struct RoundTrip(u64);

impl parakin_kernel::MechanismVisitor for RoundTrip {
    type Output = (f64, f64);

    fn visit<
        M: Mechanism<N, A, P>,
        const N: usize,
        const A: usize,
        const P: usize,
        const R: usize,
    >(
        self,
    ) -> (f64, f64) {
        round_trips::<M, N, A, P>(self.0)
    }
}

#[test]
fn every_spec_in_model_specs_round_trips() {
    // Every mechanism compiled into parakin-generated, through its registry: 1e-9 in q.
    for (name, worst) in parakin_tests::for_every_spec(|k| RoundTrip(0xf1_1000 + k as u64)) {
        assert_accurate(name, worst);
    }
}
