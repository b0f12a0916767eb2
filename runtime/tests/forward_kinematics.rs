//! Forward kinematics on the reference robot: round trips q → L(q) → FK → q at seeded
//! random states of the workspace, from a warm start and from home, and every error.

use parakin_generated::three_platform::{ACTUATORS, DOF, PARAMETERS, ThreePlatform};
use parakin_runtime::forward_kinematics::{
    FkError, FkOptions, ForwardKinematics, Kinematics, MechanismKinematics, Quantity, Workspace,
    solve_in_place,
};
use parakin_runtime::{Mechanism, Role, SplitMix64};

type Robot = ThreePlatform;
type Fk = ForwardKinematics<Robot, DOF, ACTUATORS, PARAMETERS>;

/// Random states of the round trips.
const STATES: usize = 200;
/// The accuracy asked of q (rad or m) wherever J_r is well conditioned.
const Q_TOLERANCE: f64 = 1e-9;

fn solver() -> Fk {
    Fk::new(FkOptions::default()).expect("the default options are valid")
}

fn random_q(rng: &mut SplitMix64) -> [f64; DOF] {
    core::array::from_fn(|i| {
        let [lo, hi] = Robot::RANGES[i];
        lo + (hi - lo) * rng.uniform()
    })
}

fn coordinates(q: &[f64; DOF]) -> [f64; ACTUATORS] {
    let mut l = [0.0; ACTUATORS];
    Robot::actuator_coordinates(q, &mut l);
    l
}

fn max_error(a: &[f64; DOF], b: &[f64; DOF]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// The worst |q − q_true| and the most iterations of round trips from `start(q_true)`.
fn round_trips(
    seed: u64,
    start: impl Fn(&[f64; DOF], &mut SplitMix64) -> [f64; DOF],
) -> (f64, usize) {
    let fk = solver();
    let mut rng = SplitMix64::new(seed);
    let mut worst = 0.0f64;
    let mut most_iterations = 0;
    for k in 0..STATES {
        let q_true = random_q(&mut rng);
        let start = start(&q_true, &mut rng);
        let solution = fk
            .solve(&coordinates(&q_true), &start)
            .unwrap_or_else(|e| panic!("state {k}, q = {q_true:?}: {e}"));
        assert!(solution.report.converged);
        // Solved (‖r‖₂ ≤ 1e-12) or stationary (a step ≤ 1e-12, so ‖r‖₂ ≲ ‖J_r‖·1e-12).
        assert!(
            solution.report.residual <= 1e-10,
            "state {k}: {:?}",
            solution.report
        );
        worst = worst.max(max_error(&solution.q, &q_true));
        most_iterations = most_iterations.max(solution.report.iterations);
    }
    (worst, most_iterations)
}

#[test]
fn round_trip_from_the_previous_period() {
    // The start is the state 1 ms earlier at a random velocity of up to 1 rad/s (m/s) per
    // coordinate: q_true − q̇·1 ms. Measured here: worst |q − q_true| 2.9e-12, at most 3
    // iterations (the stop at ‖r‖₂ ≤ 1e-12 bounds the error by about 1e-12/σ_min(J_r)).
    let (worst, iterations) = round_trips(0xf0_0001, |q, rng| {
        core::array::from_fn(|i| q[i] - 1e-3 * (2.0 * rng.uniform() - 1.0))
    });
    eprintln!("warm start: worst |q − q_true| = {worst:e}, at most {iterations} iterations");
    assert!(worst <= Q_TOLERANCE, "worst |q − q_true| = {worst:e}");
    assert!(iterations <= 5, "{iterations} iterations from a 1 ms old q");
}

#[test]
fn round_trip_from_home() {
    // The whole workspace from HOME (up to 0.2–0.3 rad and 0.04 m away). Measured here:
    // worst |q − q_true| 1.7e-12, at most 4 iterations.
    let (worst, iterations) = round_trips(0xf0_0002, |_, _| Robot::HOME);
    eprintln!("from home: worst |q − q_true| = {worst:e}, at most {iterations} iterations");
    assert!(worst <= Q_TOLERANCE, "worst |q − q_true| = {worst:e}");
}

#[test]
fn the_slice_core_gives_the_wrappers_answer() {
    let kinematics = MechanismKinematics::<Robot, DOF, ACTUATORS, PARAMETERS>::default();
    assert_eq!(
        (kinematics.dof(), kinematics.actuator_count()),
        (DOF, ACTUATORS)
    );
    let mut rng = SplitMix64::new(7);
    let q_true = random_q(&mut rng);
    let measured = coordinates(&q_true);
    let mut buffer = vec![0.0; Workspace::len(DOF, ACTUATORS)];
    let mut workspace = Workspace::split(&mut buffer, DOF, ACTUATORS).unwrap();
    let mut q = Robot::HOME;
    let report = solve_in_place(
        &kinematics,
        &measured,
        &mut q,
        &FkOptions::default(),
        &mut workspace,
    )
    .unwrap();
    let solution = solver().solve(&measured, &Robot::HOME).unwrap();
    assert_eq!((q, report), (solution.q, solution.report));
    let mut short = vec![0.0; Workspace::len(DOF, ACTUATORS) - 1];
    assert!(matches!(
        Workspace::split(&mut short, DOF, ACTUATORS),
        Err(FkError::WrongLength {
            what: Quantity::Workspace,
            ..
        })
    ));
}

#[test]
fn a_perturbed_redundant_actuator_is_inconsistent() {
    let fk = solver();
    let mut rng = SplitMix64::new(0xf0_0003);
    let redundant: Vec<usize> = (0..ACTUATORS)
        .filter(|&i| Robot::ROLES[i] == Role::Force)
        .collect();
    assert!(!redundant.is_empty());
    for k in 0..20 {
        let q_true = random_q(&mut rng);
        let actuator = redundant[k % redundant.len()];
        let mut measured = coordinates(&q_true);
        measured[actuator] += 1e-3;
        match fk.solve(&measured, &q_true) {
            Err(FkError::Inconsistent { tolerance, report }) => {
                // The least-squares residual is the part of the 1 mm that no motion
                // explains: between the tolerance (1e-6) and the 1 mm itself.
                assert!(report.converged);
                assert!(
                    report.residual > tolerance && report.residual <= 1e-3 + 1e-12,
                    "state {k}: {report:?}"
                );
            }
            other => panic!("state {k}, actuator {actuator}: {other:?}"),
        }
    }
}

#[test]
fn non_finite_inputs_are_errors() {
    let fk = solver();
    let mut measured = coordinates(&Robot::HOME);
    measured[3] = f64::NAN;
    assert_eq!(
        fk.solve(&measured, &Robot::HOME),
        Err(FkError::NonFinite {
            what: Quantity::Measured,
            index: 3
        })
    );
    let measured = coordinates(&Robot::HOME);
    let mut start = Robot::HOME;
    start[1] = f64::INFINITY;
    assert_eq!(
        fk.solve(&measured, &start),
        Err(FkError::NonFinite {
            what: Quantity::Guess,
            index: 1
        })
    );
}

#[test]
fn a_threshold_above_every_singular_value_makes_every_pose_singular() {
    // σ_min(J_r) of the reference robot is O(0.1) in its workspace; with a threshold of 1e3
    // every pose counts as singular, and the error carries the estimate below it.
    let fk = Fk::new(FkOptions {
        singular_threshold: 1e3,
        ..FkOptions::default()
    })
    .unwrap();
    let mut rng = SplitMix64::new(0xf0_0004);
    let q_true = random_q(&mut rng);
    match fk.solve(&coordinates(&q_true), &Robot::HOME) {
        Err(FkError::Singular {
            sigma_min,
            threshold,
            report,
        }) => {
            assert_eq!(threshold, 1e3);
            assert!(sigma_min > 0.0 && sigma_min < 1e3, "{sigma_min}");
            assert!(report.converged && report.residual <= 1e-10);
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn an_iteration_limit_too_small_is_no_convergence() {
    let fk = Fk::new(FkOptions {
        max_iterations: 1,
        ..FkOptions::default()
    })
    .unwrap();
    let mut rng = SplitMix64::new(0xf0_0005);
    let q_true = random_q(&mut rng);
    match fk.solve(&coordinates(&q_true), &Robot::HOME) {
        Err(FkError::NoConvergence { report }) => {
            assert!(!report.converged);
            assert_eq!(report.iterations, 1);
            assert!(report.residual.is_finite() && report.residual > 1e-12);
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn bad_options_are_refused_and_every_error_displays() {
    for options in [
        FkOptions {
            max_iterations: 0,
            ..FkOptions::default()
        },
        FkOptions {
            initial_damping: 0.0,
            ..FkOptions::default()
        },
        FkOptions {
            residual_tolerance: f64::NAN,
            ..FkOptions::default()
        },
    ] {
        assert!(matches!(
            Fk::new(options),
            Err(FkError::InvalidOptions { .. })
        ));
    }
    let message = FkError::Inconsistent {
        tolerance: 1e-6,
        report: parakin_runtime::FkReport {
            residual: 5e-4,
            iterations: 4,
            converged: true,
        },
    }
    .to_string();
    assert!(
        message.contains("inconsistent") && message.contains("5e-4"),
        "{message}"
    );
    let _: &dyn std::error::Error = &FkError::InvalidOptions { reason: "x" };
}
