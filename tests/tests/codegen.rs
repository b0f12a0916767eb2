//! The generated crate against the generator: compiled kernels equal the interpreter, the
//! constants equal the model, and generation is deterministic and is what the build script
//! compiled.

use nalgebra::DMatrix;
use parakin_codegen::emit::{generate, spec_hash};
use parakin_generated::{Mechanism, Role};
use parakin_model::{REFERENCE_SPEC, REFERENCE_SPEC_NAME};
use parakin_sim::evaluator::{CompiledEvaluator, Evaluator, Interpreted, Reference};
use parakin_tests::{A, N, P, QD_MAX, QDD_MAX, Rng, Robot, three_platform};
use std::path::{Path, PathBuf};

/// ‖a − b‖∞ / max(1, ‖b‖∞).
fn error(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    assert_eq!(a.shape(), b.shape());
    (a - b).amax() / b.amax().max(1.0)
}

fn column(v: nalgebra::DVector<f64>) -> DMatrix<f64> {
    let n = v.len();
    DMatrix::from_column_slice(n, 1, v.as_slice())
}

/// At 100 random (q, q̇, q̈, π) of `interpreted`'s mechanism — q uniform in the spec's
/// ranges, q̇ in ±QD_MAX, q̈ in ±QDD_MAX — L, J_r, J̇_r·q̇, M, c, G, τ from the compiled
/// kernels and from the interpreted tape of a fresh derivation (and the regressor Y); no step, tolerance
/// ‖compiled − interpreted‖∞ ≤ 1e-12·max(1, ‖interpreted‖∞) per kernel. Half of the
/// samples use π = nominal, half a random positive π (each entry ×U[0.5, 1.5]).
fn assert_compiled_equals_interpreted(
    compiled: &dyn Evaluator,
    interpreted: &Interpreted,
    seed: u64,
) {
    assert_eq!(interpreted.name(), compiled.name());
    assert_eq!(interpreted.dof(), compiled.dof());
    assert_eq!(interpreted.actuator_count(), compiled.actuator_count());
    assert_eq!(interpreted.home(), compiled.home());
    assert_eq!(interpreted.limits(), compiled.limits());
    assert_eq!(interpreted.strokes(), compiled.strokes());
    assert_eq!(interpreted.body_names(), compiled.body_names());
    assert_eq!(interpreted.gravity(), compiled.gravity());
    let bodies = compiled.body_names().len();
    assert!(compiled.body_jacobian(&compiled.home(), bodies).is_none());
    assert!(
        interpreted
            .body_jacobian(&compiled.home(), bodies)
            .is_none()
    );
    assert_eq!(interpreted.force_controlled(), compiled.force_controlled());
    assert_eq!(
        interpreted.nominal_parameters(),
        compiled.nominal_parameters()
    );
    let ranges: Vec<[f64; 2]> = interpreted
        .mechanism()
        .coordinates
        .iter()
        .map(|c| c.range)
        .collect();
    let nominal = compiled.nominal_parameters();
    let mut rng = Rng::new(seed);
    for sample in 0..100 {
        let q: Vec<f64> = ranges.iter().map(|r| rng.uniform(r[0], r[1])).collect();
        let qd: Vec<f64> = ranges
            .iter()
            .map(|_| rng.uniform(-QD_MAX, QD_MAX))
            .collect();
        let qdd: Vec<f64> = ranges
            .iter()
            .map(|_| rng.uniform(-QDD_MAX, QDD_MAX))
            .collect();
        let p: Vec<f64> = if sample % 2 == 0 {
            nominal.clone()
        } else {
            nominal.iter().map(|x| x * rng.uniform(0.5, 1.5)).collect()
        };
        let pairs = [
            (
                "actuator_coordinates",
                column(compiled.actuator_coordinates(&q)),
                column(interpreted.actuator_coordinates(&q)),
            ),
            (
                "actuator_jacobian",
                compiled.actuator_jacobian(&q),
                interpreted.actuator_jacobian(&q),
            ),
            (
                "actuator_jacobian_rate_times_qd",
                column(compiled.actuator_jacobian_rate_times_qd(&q, &qd)),
                column(interpreted.actuator_jacobian_rate_times_qd(&q, &qd)),
            ),
            (
                "mass_matrix",
                compiled.mass_matrix(&q, &p),
                interpreted.mass_matrix(&q, &p),
            ),
            (
                "coriolis_forces",
                column(compiled.coriolis_forces(&q, &qd, &p)),
                column(interpreted.coriolis_forces(&q, &qd, &p)),
            ),
            (
                "gravity_forces",
                column(compiled.gravity_forces(&q, &p)),
                column(interpreted.gravity_forces(&q, &p)),
            ),
            (
                "inverse_dynamics",
                column(compiled.inverse_dynamics(&q, &qd, &qdd, &p)),
                column(interpreted.inverse_dynamics(&q, &qd, &qdd, &p)),
            ),
            (
                "inverse_dynamics_regressor",
                compiled.inverse_dynamics_regressor(&q, &qd, &qdd),
                interpreted.inverse_dynamics_regressor(&q, &qd, &qdd),
            ),
        ];
        // Every body's Jacobian, the base's (zero) included.
        let jacobians = (0..bodies).map(|b| {
            let of = |e: &dyn Evaluator| {
                e.body_jacobian(&q, b)
                    .unwrap_or_else(|| panic!("body {b} has a Jacobian"))
            };
            ("body_jacobian", of(compiled), of(interpreted))
        });
        let pairs: Vec<_> = pairs.into_iter().chain(jacobians).collect();
        for (name, c, i) in &pairs {
            let e = error(c, i);
            assert!(
                e <= 1e-12,
                "{}: {name}: compiled and interpreted differ by {e:e} at q = {q:?}, \
                 q̇ = {qd:?}, q̈ = {qdd:?}\ncompiled {c}\ninterpreted {i}",
                compiled.name()
            );
        }
    }
}

#[test]
fn compiled_kernels_agree_with_the_interpreter() {
    // Measured: the two agree bit for bit (error 0).
    let interpreted = Interpreted::new(parakin_model::reference());
    assert_compiled_equals_interpreted(&Reference::default(), &interpreted, 0x3001);
}

/// The compiled-against-interpreted check of the mechanism the registry hands over, the
/// interpreted side derived afresh from its spec file.
struct AgainstInterpreter(u64);

impl parakin_kernel::MechanismVisitor for AgainstInterpreter {
    type Output = ();

    fn visit<
        M: parakin_kernel::Mechanism<N, A, P>,
        const N: usize,
        const A: usize,
        const P: usize,
        const R: usize,
    >(
        self,
    ) {
        let interpreted = Interpreted::new(spec(M::SPEC_FILE));
        assert_compiled_equals_interpreted(
            &CompiledEvaluator::<M, N, A, P>::default(),
            &interpreted,
            self.0,
        );
    }
}

#[test]
fn every_spec_in_model_specs_agrees_with_the_interpreter() {
    parakin_tests::for_every_spec(|k| AgainstInterpreter(0x3100 + k as u64));
}

fn spec(relative: &str) -> parakin_model::Mechanism {
    parakin_model::load(&workspace().join(relative)).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn specs_compiled_by_another_crate_agree_with_the_interpreter() {
    // The modules this crate's build script compiled through the build API, outside
    // parakin-generated; the same check as for the reference robot.
    use parakin_generated::hexapod;
    use parakin_tests::test_mechanisms::{embed_robot, oracle_general, tutorial_pan_tilt};
    let hexapod_kernels = CompiledEvaluator::<
        hexapod::Hexapod,
        { hexapod::DOF },
        { hexapod::ACTUATORS },
        { hexapod::PARAMETERS },
    >::default();
    assert_compiled_equals_interpreted(
        &hexapod_kernels,
        &Interpreted::new(spec("model/specs/hexapod.toml")),
        0x3002,
    );
    let general = CompiledEvaluator::<
        oracle_general::OracleGeneral,
        { oracle_general::DOF },
        { oracle_general::ACTUATORS },
        { oracle_general::PARAMETERS },
    >::default();
    assert_compiled_equals_interpreted(
        &general,
        &Interpreted::new(spec("codegen/tests/oracle/general.toml")),
        0x3003,
    );
    let robot = CompiledEvaluator::<
        embed_robot::EmbedRobot,
        { embed_robot::DOF },
        { embed_robot::ACTUATORS },
        { embed_robot::PARAMETERS },
    >::default();
    assert_compiled_equals_interpreted(
        &robot,
        &Interpreted::new(spec("examples/embed/robot.toml")),
        0x3004,
    );
    let pan_tilt = CompiledEvaluator::<
        tutorial_pan_tilt::TutorialPanTilt,
        { tutorial_pan_tilt::DOF },
        { tutorial_pan_tilt::ACTUATORS },
        { tutorial_pan_tilt::PARAMETERS },
    >::default();
    assert_compiled_equals_interpreted(
        &pan_tilt,
        &Interpreted::new(spec("docs/tutorial/pan_tilt.toml")),
        0x3005,
    );
    // A renamed module keeps the spec's mechanism name and file.
    assert_eq!(embed_robot::EmbedRobot::NAME, "planar_4rpr");
    assert_eq!(
        embed_robot::EmbedRobot::SPEC_FILE,
        "examples/embed/robot.toml"
    );
}

#[test]
fn generated_constants_match_the_model() {
    // Exact equality, no tolerance: the constants are copied, not computed at run time.
    let m = parakin_model::reference();
    let params = parakin_codegen::derive::dynamics::parameters(&m);
    assert_eq!(<Robot as Mechanism<N, A, P>>::NAME, m.name);
    assert_eq!(N, m.dof());
    assert_eq!(A, m.actuators.len());
    assert_eq!(P, params.len());
    let names: Vec<&str> = params.iter().map(|p| p.name.as_str()).collect();
    let values: Vec<f64> = params.iter().map(|p| p.nominal).collect();
    // π leaves out exactly the parameters that are zero in the spec (21 of the 40 body
    // parameters of the reference robot), in the order of the full list.
    let all = parakin_codegen::derive::dynamics::all_parameters(&m);
    let kept: Vec<&str> = all
        .iter()
        .filter(|p| p.nominal != 0.0)
        .map(|p| p.name.as_str())
        .collect();
    assert_eq!(kept, names);
    assert_eq!(all.len() - P, 21);
    assert_eq!(
        <Robot as Mechanism<N, A, P>>::PARAMETER_NAMES.to_vec(),
        names
    );
    assert_eq!(
        <Robot as Mechanism<N, A, P>>::NOMINAL_PARAMETERS.to_vec(),
        values
    );
    assert_eq!(<Robot as Mechanism<N, A, P>>::HOME.to_vec(), m.home());
    assert_eq!(<Robot as Mechanism<N, A, P>>::GRAVITY, m.gravity);
    let bodies: Vec<&str> = m.bodies.iter().map(|b| b.name.as_str()).collect();
    assert_eq!(<Robot as Mechanism<N, A, P>>::BODY_NAMES.to_vec(), bodies);
    let limbs: Vec<&str> = m.limbs.iter().map(|l| l.name.as_str()).collect();
    assert_eq!(<Robot as Mechanism<N, A, P>>::LIMB_NAMES.to_vec(), limbs);
    for (i, a) in m.actuators.iter().enumerate() {
        assert_eq!(<Robot as Mechanism<N, A, P>>::ROLES[i], a.role);
        assert_eq!(<Robot as Mechanism<N, A, P>>::LIMITS[i], a.limit);
        assert_eq!(
            <Robot as Mechanism<N, A, P>>::STROKES[i],
            a.stroke_or_unbounded()
        );
        assert_eq!(<Robot as Mechanism<N, A, P>>::DRIVES[i], a.drive);
    }
    // The paper's roles: #1–5 position, #6–7 force.
    use Role::{Force, Position};
    assert_eq!(
        <Robot as Mechanism<N, A, P>>::ROLES,
        [
            Position, Position, Position, Position, Position, Force, Force
        ]
    );
}

/// The workspace root (`tests/` is one of its members).
fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("tests/ lives in the workspace")
        .to_path_buf()
}

#[test]
fn generation_is_deterministic_and_names_its_spec() {
    // Byte equality over 10 runs, no tolerance.
    let m = parakin_model::reference();
    let first = generate(&m, REFERENCE_SPEC, REFERENCE_SPEC_NAME).expect("generates");
    for run in 1..10 {
        let again = generate(&m, REFERENCE_SPEC, REFERENCE_SPEC_NAME).expect("generates");
        assert!(
            again.source == first.source,
            "run {run} differs from run 0 (first difference at byte {:?})",
            first
                .source
                .bytes()
                .zip(again.source.bytes())
                .position(|(a, b)| a != b)
        );
        assert_eq!(again.operation_counts, first.operation_counts);
    }
    // A fresh parse of the same text generates the same bytes too.
    let reparsed = parakin_model::parse(REFERENCE_SPEC, REFERENCE_SPEC_NAME).expect("parses");
    let from_reparsed = generate(&reparsed, REFERENCE_SPEC, REFERENCE_SPEC_NAME).expect("ok");
    assert!(from_reparsed.source == first.source);

    let hash = spec_hash(REFERENCE_SPEC);
    let mut lines = first.source.lines();
    let header = lines.next().expect("a header line");
    assert!(
        header.starts_with("// @generated by parakin-codegen "),
        "header: {header}"
    );
    assert_eq!(
        lines.next(),
        Some(format!("// Spec: {REFERENCE_SPEC_NAME} (FNV-1a 64: {hash:#018x})").as_str())
    );
    assert_eq!(
        lines.next(),
        Some(format!("// Mechanism: {} — {}", m.name, m.description).as_str())
    );
    assert!(
        first
            .source
            .contains(&format!("pub const SPEC_HASH: u64 = {hash}u64;")),
        "the source defines SPEC_HASH = {hash}"
    );

    // The compiled module was generated from this very spec text.
    assert_eq!(three_platform::SPEC_HASH, hash);
    assert_eq!(<Robot as Mechanism<N, A, P>>::SPEC_HASH, hash);
    assert_eq!(
        <Robot as Mechanism<N, A, P>>::SPEC_FILE,
        REFERENCE_SPEC_NAME
    );
    // FNV-1a 64 of the empty string is the offset basis; of "a" the published value.
    assert_eq!(spec_hash(""), 0xcbf2_9ce4_8422_2325);
    assert_eq!(spec_hash("a"), 0xaf63_dc4c_8601_ec8c);
}

#[test]
fn generated_source_is_what_the_build_script_compiled() {
    // Byte equality, no tolerance. The build script reads the spec from disk
    // (`model/specs/three_platform.toml`) and writes `OUT_DIR/three_platform.rs` of
    // parakin-generated; regenerate from the same file and compare.
    let spec_path = workspace().join(REFERENCE_SPEC_NAME);
    let on_disk = std::fs::read_to_string(&spec_path).expect("the reference spec is readable");
    assert!(
        on_disk == REFERENCE_SPEC,
        "{} differs from the spec embedded in parakin-model",
        spec_path.display()
    );
    assert_eq!(three_platform::SPEC_HASH, spec_hash(&on_disk));
    let m = parakin_model::parse(&on_disk, REFERENCE_SPEC_NAME).expect("parses");
    let source = generate(&m, &on_disk, REFERENCE_SPEC_NAME)
        .expect("generates")
        .source;

    // The build directories of parakin-generated next to this test binary
    // (target/<profile>/deps/<test> → target/<profile>/build/parakin-generated-*/out).
    // Several may exist (other feature sets or older builds); the one this binary links was
    // written by the current generator, so at least one must match byte for byte.
    let exe = std::env::current_exe().expect("the test binary has a path");
    let profile_dir = exe
        .parent()
        .and_then(Path::parent)
        .expect("target/<profile>/deps/<test>");
    let candidates: Vec<PathBuf> = std::fs::read_dir(profile_dir.join("build"))
        .expect("target/<profile>/build exists")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("parakin-generated-"))
        })
        .map(|p| p.join("out").join("three_platform.rs"))
        .filter(|p| p.is_file())
        .collect();
    assert!(
        !candidates.is_empty(),
        "no build output of parakin-generated under {}",
        profile_dir.display()
    );
    let matching = candidates
        .iter()
        .filter(|p| std::fs::read_to_string(p).is_ok_and(|s| s == source))
        .count();
    assert!(
        matching >= 1,
        "none of the build script's outputs equals a fresh generation: {candidates:?}"
    );
}
