use super::naive::NaiveModel;
use super::*;
use crate::trajectory::State;
use parakin_codegen::derive::kernel_set;
use parakin_generated::three_platform::{self as robot, ThreePlatform};
use parakin_runtime::distribution::DistributionError;

const N: usize = robot::DOF;

fn state() -> State<N> {
    State {
        q: [0.05, -0.1, 0.31, 0.08, 0.12],
        qd: [0.1, -0.2, 0.05, 0.2, -0.1],
        qdd: [0.5, -0.3, 0.2, 0.4, 0.6],
    }
}

/// max |a − b| / max(1, max |b|).
fn error(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    let scale = b.iter().fold(1.0f64, |m, v| m.max(v.abs()));
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
        / scale
}

fn compiled() -> ReferenceCycle {
    let planner = ReferencePlanner::new().unwrap();
    let mut out = ReferenceCycle::zeros();
    kernel_cycle(&planner, &state(), &mut out).unwrap();
    out
}

#[test]
fn the_cycle_agrees_with_the_planner() {
    let out = compiled();
    let s = state();
    let plan = ReferencePlanner::new().unwrap().plan(&s).unwrap();
    assert_eq!(out.l, plan.position);
    // The plan's accelerations are J_r·q̈ + the cycle's J̇_r·q̇, which is the separate
    // kernel's value exactly (the same expressions).
    let mut rate = [0.0; 7];
    <ThreePlatform as parakin_generated::Mechanism<N, 7, { robot::PARAMETERS }>>::actuator_jacobian_rate_times_qd(
        &s.q, &s.qd, &mut rate,
    );
    assert_eq!(out.jdot_qd, rate);
    for ((a, row), bias) in plan.acceleration.iter().zip(&out.jr).zip(&rate) {
        let jr_qdd: f64 = row.iter().zip(&s.qdd).map(|(j, x)| j * x).sum();
        assert_eq!(*a, bias + jr_qdd);
    }
    assert!(error(&out.tau_req, &plan.tau_req) < 1e-12);
    assert!(error(&out.f_nr, &plan.non_redundant) < 1e-11);
    assert!(error(out.kc.as_flattened(), plan.kc.as_flattened()) < 1e-14);
    assert!(error(out.ksync.as_flattened(), plan.ksync.as_flattened()) < 1e-14);
    // The plan clips f_r; at this state nothing is near a limit.
    assert!(error(&out.f_r, &plan.forces) < 1e-11);
    let mut id = [0.0; N];
    <ThreePlatform as parakin_generated::Mechanism<N, 7, { robot::PARAMETERS }>>::inverse_dynamics(
        &s.q,
        &s.qd,
        &s.qdd,
        &robot::NOMINAL_PARAMETERS,
        &mut id,
    );
    assert!(error(&out.tau_req, &id) < 1e-12);
}

#[test]
fn the_interpreted_cycle_computes_the_same_set() {
    let m = parakin_model::reference();
    let set = kernel_set(&m);
    let mut cycle = InterpretedCycle::new(&m, &set);
    let s = state();
    cycle.run(&s.q, &s.qd, &s.qdd).unwrap();
    let out = compiled();
    let pairs: [(&[f64], &[f64]); 11] = [
        (cycle.l(), &out.l),
        (cycle.jr(), out.jr.as_flattened()),
        (cycle.jdot_qd(), &out.jdot_qd),
        (cycle.m(), out.m.as_flattened()),
        (cycle.c(), &out.c),
        (cycle.g(), &out.g),
        (cycle.tau_req(), &out.tau_req),
        (cycle.f_nr(), &out.f_nr),
        (cycle.f_r(), &out.f_r),
        (cycle.kc(), out.kc.as_flattened()),
        (cycle.ksync(), out.ksync.as_flattened()),
    ];
    for (k, (a, b)) in pairs.iter().enumerate() {
        assert!(error(a, b) < 1e-12, "output {k}: {a:?} vs {b:?}");
    }
}

#[test]
fn the_naive_baseline_computes_the_same_set() {
    let model = NaiveModel::new(&parakin_model::reference());
    let s = state();
    let naive = model.kernel_cycle(&s.q, &s.qd, &s.qdd).unwrap();
    let out = compiled();
    let row_major = |m: &nalgebra::DMatrix<f64>| -> Vec<f64> { m.transpose().as_slice().to_vec() };
    // Central differences of step 1e-6 (≈1e-10) and second differences of step 1e-4
    // (≈1e-8 relative): the forces agree to 1e-6 of their scale.
    let pairs: [(&str, Vec<f64>, &[f64], f64); 11] = [
        ("L", naive.dynamics.l.as_slice().to_vec(), &out.l, 1e-14),
        (
            "J_r",
            row_major(&naive.dynamics.jr),
            out.jr.as_flattened(),
            1e-8,
        ),
        (
            "J̇_r·q̇",
            naive.dynamics.jdot_qd.as_slice().to_vec(),
            &out.jdot_qd,
            1e-6,
        ),
        (
            "M",
            row_major(&naive.dynamics.m),
            out.m.as_flattened(),
            1e-8,
        ),
        ("c", naive.dynamics.c.as_slice().to_vec(), &out.c, 1e-6),
        ("G", naive.dynamics.g.as_slice().to_vec(), &out.g, 1e-8),
        (
            "tau_req",
            naive.dynamics.tau_req.as_slice().to_vec(),
            &out.tau_req,
            1e-6,
        ),
        ("f_nr", naive.f_nr.as_slice().to_vec(), &out.f_nr, 1e-6),
        ("f_r", naive.f_r.as_slice().to_vec(), &out.f_r, 1e-6),
        ("Kc", row_major(&naive.kc), out.kc.as_flattened(), 1e-7),
        (
            "Ksync",
            row_major(&naive.ksync),
            out.ksync.as_flattened(),
            1e-7,
        ),
    ];
    for (name, a, b, tol) in &pairs {
        let e = error(a, b);
        assert!(e < *tol, "{name}: error {e:e}\n{a:?}\n{b:?}");
    }
    // The single kernels agree with the cycle.
    assert_eq!(model.actuator_coordinates(&s.q), naive.dynamics.l);
    assert!(
        error(
            model.actuator_jacobian(&s.q).as_slice(),
            naive.dynamics.jr.as_slice()
        ) < 1e-14
    );
    assert!(
        error(
            model.mass_matrix(&s.q).as_slice(),
            naive.dynamics.m.as_slice()
        ) < 1e-14
    );
    assert!(
        error(
            model.coriolis_forces(&s.q, &s.qd).as_slice(),
            naive.dynamics.c.as_slice()
        ) < 1e-14
    );
    assert!(
        error(
            model.gravity_forces(&s.q).as_slice(),
            naive.dynamics.g.as_slice()
        ) < 1e-14
    );
    let id = model.inverse_dynamics(&s.q, &s.qd, &s.qdd);
    assert!(error(id.as_slice(), naive.dynamics.tau_req.as_slice()) < 1e-12);
    let mut rate = [0.0; 7];
    <ThreePlatform as parakin_generated::Mechanism<N, 7, { robot::PARAMETERS }>>::actuator_jacobian_rate_times_qd(
        &s.q, &s.qd, &mut rate,
    );
    let naive_rate = model.actuator_jacobian_rate_times_qd(&s.q, &s.qd);
    assert!(
        error(naive_rate.as_slice(), &rate) < 1e-6,
        "{naive_rate:?} vs {rate:?}"
    );
    assert_eq!(naive_rate, naive.dynamics.jdot_qd);
}

#[test]
fn the_naive_poses_are_the_kernels_poses() {
    use parakin_generated::Mechanism as _;
    let model = NaiveModel::new(&parakin_model::reference());
    let s = state();
    let k = model.kinematics(&s.q);
    for (b, (r, o)) in k.bodies.iter().enumerate() {
        let (rg, og) = ThreePlatform::body_pose(&s.q, b).unwrap();
        for i in 0..3 {
            assert!((o[i] - og[i]).abs() < 1e-14);
            for j in 0..3 {
                assert!((r[(i, j)] - rg[i][j]).abs() < 1e-14);
            }
        }
    }
    for (l, (from, to)) in k.limbs.iter().enumerate() {
        let (ends, _) = ThreePlatform::limb_pose(&s.q, l).unwrap();
        for i in 0..3 {
            assert!((from[i] - ends[0][i]).abs() < 1e-14 && (to[i] - ends[1][i]).abs() < 1e-14);
        }
    }
}

#[test]
fn short_inputs_are_errors_not_panics() {
    let m = parakin_model::reference();
    let set = kernel_set(&m);
    let mut cycle = InterpretedCycle::new(&m, &set);
    let s = state();
    let short = &s.qd[..N - 1];
    assert_eq!(
        cycle.run(&s.q, short, &s.qdd),
        Err(DistributionError::Length {
            what: "qd",
            needed: N,
            len: N - 1
        })
    );
    let model = NaiveModel::new(&m);
    assert!(model.kernel_cycle(&s.q, &s.qd, &s.qdd[..1]).is_err());
    // The value-returning kernels read past the end as NaN, as the tape does.
    let short_q = &s.q[..N - 1];
    assert!(
        model
            .actuator_coordinates(short_q)
            .iter()
            .any(|v| v.is_nan())
    );
    assert!(
        model
            .dynamics(short_q, &s.qd, &s.qdd)
            .tau_req
            .iter()
            .any(|v| v.is_nan())
    );
    assert!(
        model
            .inverse_dynamics(&s.q, &s.qd, &[])
            .iter()
            .any(|v| v.is_nan())
    );
}

#[test]
fn a_kernel_set_of_another_mechanism_is_an_error() {
    let m = parakin_model::reference();
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../model/specs/planar_3rpr.toml"
    );
    let other = parakin_model::load(std::path::Path::new(path)).unwrap();
    let mut cycle = InterpretedCycle::new(&m, &kernel_set(&other));
    let s = state();
    match cycle.run(&s.q, &s.qd, &s.qdd) {
        Err(DistributionError::Length { what, needed, len }) => {
            assert_eq!(what, "dynamics_cycle");
            assert!(len != needed, "{len} outputs found, {needed} needed");
        }
        other => panic!("expected a length error, got {other:?}"),
    }
    assert!(cycle.l().is_empty() && cycle.tau_req().is_empty());
}
