//! The inverse-dynamics regressor Y(q, q̇, q̈) against the inverse dynamics: τ = Y·π at
//! random states and random π, for the reference robot and for the mechanisms compiled by
//! this crate's build script (oracle_general, embed_robot) and the generated hexapod, compiled and
//! interpreted alike. (Compiled against interpreted, the regressor included, is in
//! `codegen.rs`.)

use nalgebra::DVector;
use parakin_generated::hexapod;
use parakin_sim::evaluator::{CompiledEvaluator, Evaluator, Interpreted, Reference};
use parakin_tests::test_mechanisms::{embed_robot, oracle_general};
use parakin_tests::{QD_MAX, QDD_MAX, Rng};
use std::path::{Path, PathBuf};

/// Number of seeded random states per mechanism.
const SAMPLES: usize = 50;
/// ‖Y·π − τ‖∞ ≤ TOLERANCE·‖τ‖∞: the two differ only by the order of the floating-point
/// additions (measured worst: see `regressor_times_parameters_is_the_inverse_dynamics`).
const TOLERANCE: f64 = 1e-12;

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("tests/ has a parent")
        .to_path_buf()
}

fn spec(relative: &str) -> parakin_model::Mechanism {
    parakin_model::load(&workspace().join(relative)).unwrap_or_else(|e| panic!("{e}"))
}

/// The worst relative error of Y·π against τ over `SAMPLES` random (q, q̇, q̈, π): q
/// uniform in the spec's ranges, q̇ in ±QD_MAX, q̈ in ±QDD_MAX, π the nominal one with
/// each entry × U[0.5, 1.5] (so that no column is tested only at its spec value).
fn worst_error(kernels: &dyn Evaluator, ranges: &[[f64; 2]], seed: u64) -> f64 {
    let nominal = kernels.nominal_parameters();
    let mut rng = Rng::new(seed);
    let mut worst = 0.0f64;
    for _ in 0..SAMPLES {
        let q: Vec<f64> = ranges.iter().map(|r| rng.uniform(r[0], r[1])).collect();
        let qd: Vec<f64> = q.iter().map(|_| rng.uniform(-QD_MAX, QD_MAX)).collect();
        let qdd: Vec<f64> = q.iter().map(|_| rng.uniform(-QDD_MAX, QDD_MAX)).collect();
        let p: Vec<f64> = nominal.iter().map(|x| x * rng.uniform(0.5, 1.5)).collect();
        let y = kernels.inverse_dynamics_regressor(&q, &qd, &qdd);
        assert_eq!(y.shape(), (kernels.dof(), nominal.len()));
        let tau = kernels.inverse_dynamics(&q, &qd, &qdd, &p);
        let predicted = &y * DVector::from_vec(p);
        let scale = tau.amax();
        assert!(scale > 0.0, "{}: τ = 0 at a random state", kernels.name());
        let e = (predicted - &tau).amax() / scale;
        assert!(
            e <= TOLERANCE,
            "{}: Y·π differs from τ by {e:e} (relative) at q = {q:?}, q̇ = {qd:?}, q̈ = {qdd:?}",
            kernels.name()
        );
        worst = worst.max(e);
    }
    worst
}

fn ranges(m: &parakin_model::Mechanism) -> Vec<[f64; 2]> {
    m.coordinates.iter().map(|c| c.range).collect()
}

#[test]
fn regressor_times_parameters_is_the_inverse_dynamics() {
    let reference = parakin_model::reference();
    let cases: Vec<(Box<dyn Evaluator>, parakin_model::Mechanism)> = vec![
        (Box::new(Reference::default()), reference.clone()),
        (Box::new(Interpreted::new(reference.clone())), reference),
        (
            Box::new(CompiledEvaluator::<
                hexapod::Hexapod,
                { hexapod::DOF },
                { hexapod::ACTUATORS },
                { hexapod::PARAMETERS },
            >::default()),
            spec("model/specs/hexapod.toml"),
        ),
        (
            Box::new(CompiledEvaluator::<
                oracle_general::OracleGeneral,
                { oracle_general::DOF },
                { oracle_general::ACTUATORS },
                { oracle_general::PARAMETERS },
            >::default()),
            spec("codegen/tests/oracle/general.toml"),
        ),
        (
            Box::new(CompiledEvaluator::<
                embed_robot::EmbedRobot,
                { embed_robot::DOF },
                { embed_robot::ACTUATORS },
                { embed_robot::PARAMETERS },
            >::default()),
            spec("examples/embed/robot.toml"),
        ),
    ];
    for (seed, (kernels, mechanism)) in cases.iter().enumerate() {
        let worst = worst_error(kernels.as_ref(), &ranges(mechanism), 0x4e00 + seed as u64);
        eprintln!("{}: worst ‖Y·π − τ‖∞/‖τ‖∞ = {worst:e}", kernels.name());
    }
}

/// The regressor check of the mechanism the registry hands over, on its compiled kernels.
struct RegressorCheck(u64);

impl parakin_kernel::MechanismVisitor for RegressorCheck {
    type Output = f64;

    fn visit<
        M: parakin_kernel::Mechanism<N, A, P>,
        const N: usize,
        const A: usize,
        const P: usize,
        const R: usize,
    >(
        self,
    ) -> f64 {
        worst_error(
            &CompiledEvaluator::<M, N, A, P>::default(),
            &M::RANGES,
            self.0,
        )
    }
}

#[test]
fn every_spec_in_model_specs_has_a_regressor_of_its_inverse_dynamics() {
    for (name, worst) in parakin_tests::for_every_spec(|k| RegressorCheck(0x4f00 + k as u64)) {
        eprintln!("{name}: worst ‖Y·π − τ‖∞/‖τ‖∞ = {worst:e}");
    }
}

#[test]
fn regressor_does_not_read_the_parameters() {
    // The kernel takes no π: a column is ∂τ/∂π_j, which is free of π because τ is linear
    // in it. Checked on the derivation itself: no node of the kernel is a parameter input.
    let interpreted = Interpreted::new(parakin_model::reference());
    let set = interpreted.kernel_set();
    let kernel = set
        .kernel("inverse_dynamics_regressor")
        .expect("the regressor is derived");
    let reads = parakin_codegen::emit::expr::inputs_read(&set.graph, kernel);
    assert!(!reads.contains(&parakin_codegen::symbolic::Input::Param));
}
