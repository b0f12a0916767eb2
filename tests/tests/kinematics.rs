//! Kinematics of the reference robot: the generated L, J_r, J̇_r·q̇ and poses against finite
//! differences and against the formulas of `shared/reference-mechanism.md`, written here by
//! hand.

use nalgebra::{Matrix3, Rotation3, Vector3};
use parakin_generated::Mechanism;
use parakin_tests::{A, Jr, L, N, P, Q, Rng, Robot, body, central, elementwise_error, kernels};

const SAMPLES: usize = 250;

// Dimensions from the reference file (Section "Dimensions"), m.
const A1: f64 = 0.306;
const B1: f64 = 0.598;
const K1: f64 = 0.359;
const A2: f64 = 0.102;
const B2: f64 = 0.255;
const K2: f64 = 0.214;
const L8: f64 = 0.275;

fn lambda(a: f64, b: f64) -> f64 {
    (2.0 * a + b) / (3.0 * (a + b))
}

fn k3() -> f64 {
    K1 * (1.0 + lambda(A1, B1))
}

fn rx(a: f64) -> Matrix3<f64> {
    *Rotation3::from_axis_angle(&Vector3::x_axis(), a).matrix()
}

fn ry(a: f64) -> Matrix3<f64> {
    *Rotation3::from_axis_angle(&Vector3::y_axis(), a).matrix()
}

/// The reference file's pose chain: (R_L, R_B, O_B, R_A, O_A).
#[allow(clippy::type_complexity)]
fn chain(
    q: &Q,
) -> (
    Matrix3<f64>,
    Matrix3<f64>,
    Vector3<f64>,
    Matrix3<f64>,
    Vector3<f64>,
) {
    let (beta, phi, s, psi, theta) = (q[0], q[1], q[2], q[3], q[4]);
    let r_l = ry(beta) * rx(phi);
    let n7 = r_l * Vector3::z();
    let o_b = n7 * s;
    let r_b = r_l * rx(psi);
    let r_a = r_b * ry(theta);
    let o_a = o_b + r_a * Vector3::new(2.0 * k3() / 3.0, 0.0, L8);
    (r_l, r_b, o_b, r_a, o_a)
}

/// The actuator coordinates from the reference file's joint-point table, by hand.
fn hand_coordinates(q: &Q) -> L {
    let (l1, l2) = (lambda(A1, B1), lambda(A2, B2));
    let k3 = k3();
    let a3 = 2.0 * k3 / 3f64.sqrt();
    let d = |x: f64, y: f64| Vector3::new(x, y, 0.0);
    let (_, r_b, o_b, r_a, o_a) = chain(q);
    let on_b = |p: Vector3<f64>| o_b + r_b * p;
    let on_a = |p: Vector3<f64>| o_a + r_a * p;
    let lengths = [
        (on_b(d((1.0 - l2) * K2, A2 / 2.0)) - d(l1 * K1, B1 / 2.0)).norm(),
        (on_b(d((1.0 - l2) * K2, -A2 / 2.0)) - d(l1 * K1, -B1 / 2.0)).norm(),
        (on_b(d(-l2 * K2, B2 / 2.0)) - d(-(1.0 - l1) * K1, A1 / 2.0)).norm(),
        (on_b(d(-l2 * K2, -B2 / 2.0)) - d(-(1.0 - l1) * K1, -A1 / 2.0)).norm(),
        q[4],
        (on_a(d(k3 / 3.0, a3 / 2.0)) - d(k3, A1 / 2.0)).norm(),
        (on_a(d(k3 / 3.0, -a3 / 2.0)) - d(k3, -A1 / 2.0)).norm(),
    ];
    L::from(lengths)
}

#[test]
fn sampler_stays_inside_the_spec_ranges() {
    // The brief's ranges, written out: β, φ, ψ ±0.2 rad, θ ±0.3 rad, s ∈ [0.26, 0.34] m.
    let expected = [
        [-0.2, 0.2],
        [-0.2, 0.2],
        [0.26, 0.34],
        [-0.2, 0.2],
        [-0.3, 0.3],
    ];
    assert_eq!(<Robot as Mechanism<N, A, P>>::RANGES, expected);
    assert_eq!(
        <Robot as Mechanism<N, A, P>>::COORDINATE_NAMES,
        ["beta", "phi", "s", "psi", "theta"]
    );
    let mut rng = Rng::new(1);
    let mut again = Rng::new(1);
    for _ in 0..1000 {
        let q = rng.q();
        assert_eq!(q, again.q(), "the sampler is deterministic");
        for (i, [lo, hi]) in expected.iter().enumerate() {
            assert!(q[i] >= *lo && q[i] < *hi, "q[{i}] = {} outside", q[i]);
        }
    }
}

#[test]
fn actuator_jacobian_matches_central_differences_of_l() {
    // Step h = 1e-6 (central), tolerance |J − J_fd| ≤ 1e-7·max(1, |J_fd|) per entry. The
    // difference's own error is ≈ ε·|L|/h ≈ 1e-10 (truncation h²/6·L‴ ≈ 1e-13), so 1e-7
    // leaves three orders of margin. At 250 random q; measured worst 1.8e-10.
    let h = 1e-6;
    let mut rng = Rng::new(0x1001);
    for _ in 0..SAMPLES {
        let q = rng.q();
        let j = kernels::jacobian(&q);
        let mut fd = Jr::zeros();
        for k in 0..N {
            let ek = parakin_tests::unit(k);
            fd.set_column(k, &central(|t| kernels::coordinates(&(q + ek * t)), h));
        }
        let err = elementwise_error(&j, &fd, 1.0);
        assert!(
            err <= 1e-7,
            "J_r off by {err:e} at q = {q:?}\nJ = {j}\nJ_fd = {fd}"
        );
    }
}

#[test]
fn jacobian_rate_matches_central_differences_of_j_along_qd() {
    // (J(q + h·q̇) − J(q − h·q̇))/(2h)·q̇ with h = 1e-6 (|q̇| ≤ 0.5), tolerance
    // 1e-7·max(1, |·|) per entry: the difference's error is ≈ ε·|J|·|q̇|/h ≈ 1e-10. At 250
    // random (q, q̇); measured worst 1.8e-10.
    let h = 1e-6;
    let mut rng = Rng::new(0x1002);
    for _ in 0..SAMPLES {
        let q = rng.q();
        let qd = rng.qd(parakin_tests::QD_MAX);
        let rate = kernels::jacobian_rate(&q, &qd);
        let fd = central(|t| kernels::jacobian(&(q + qd * t)), h) * qd;
        let err = elementwise_error(&rate, &fd, 1.0);
        assert!(
            err <= 1e-7,
            "J̇·q̇ off by {err:e} at q = {q:?}, q̇ = {qd:?}\n{rate} vs {fd}"
        );
    }
}

#[test]
fn home_configuration_matches_the_reference_file() {
    // The reference file's home values are rounded to 1e-6; tolerance 1e-6 absolute.
    let q0 = parakin_tests::home();
    assert_eq!(q0, Q::from([0.0, 0.0, 0.3, 0.0, 0.0]));
    let l = kernels::coordinates(&q0);
    let expected = [
        0.391075, 0.391075, 0.319567, 0.319567, 0.0, 0.593430, 0.593430,
    ];
    for (i, e) in expected.iter().enumerate() {
        assert!(
            (l[i] - e).abs() <= 1e-6,
            "actuator #{} at home: {} vs {e}",
            i + 1,
            l[i]
        );
    }
    assert_eq!(
        <Robot as Mechanism<N, A, P>>::ACTUATOR_NAMES,
        ["l3", "l4", "l5", "l6", "theta", "l1", "l2"]
    );
    let (r_b, o_b) = kernels::pose(&q0, body("B"));
    let (r_a, o_a) = kernels::pose(&q0, body("A"));
    assert!(
        (o_b - Vector3::new(0.0, 0.0, 0.3)).amax() <= 1e-6,
        "O_B = {o_b}"
    );
    assert!(
        (o_a - Vector3::new(0.346116, 0.0, 0.575)).amax() <= 1e-6,
        "O_A = {o_a}"
    );
    // Both platforms horizontal.
    assert!((r_b - Matrix3::identity()).amax() <= 1e-15);
    assert!((r_a - Matrix3::identity()).amax() <= 1e-15);
    // Body 0 is the fixed base, and there is nothing past the last body or limb.
    assert_eq!(<Robot as Mechanism<N, A, P>>::BODY_NAMES[0], "D");
    let q0a: [f64; N] = q0.into();
    assert!(Robot::body_pose(&q0a, 5).is_none());
    assert!(Robot::body_jacobian(&q0a, 5).is_none());
    assert!(Robot::limb_pose(&q0a, 6).is_none());
}

#[test]
fn pose_chain_matches_the_reference_formulas() {
    // R_L = Ry(β)·Rx(φ), O_B = s·R_L·e_z, R_B = R_L·Rx(ψ), R_A = R_B·Ry(θ),
    // O_A = O_B + R_A·(2k3/3, 0, l8), by hand with nalgebra; tolerance 1e-12 absolute
    // (entries are ≤ 1 and lengths ≤ 1 m; both sides round at ≈ 1e-16). No step. At 250
    // random q; measured: bit-identical (0).
    let mut rng = Rng::new(0x1004);
    for _ in 0..SAMPLES {
        let q = rng.q();
        let (r_l, r_b, o_b, r_a, o_a) = chain(&q);
        let expected = [
            ("upr_lower", r_l, Vector3::zeros()),
            ("upr_upper", r_l, o_b),
            ("B", r_b, o_b),
            ("A", r_a, o_a),
        ];
        for (name, r, o) in expected {
            let (gr, go) = kernels::pose(&q, body(name));
            assert!((gr - r).amax() <= 1e-12, "R_{name} at {q:?}: {gr} vs {r}");
            assert!((go - o).amax() <= 1e-12, "O_{name} at {q:?}: {go} vs {o}");
        }
    }
}

#[test]
fn actuator_coordinates_match_the_joint_point_table() {
    // L(q) from the joint-point table of the reference file and the pose chain, by hand;
    // tolerance 1e-12 absolute (m and rad; no step). At 250 random q; measured:
    // bit-identical (0).
    let mut rng = Rng::new(0x1005);
    for _ in 0..SAMPLES {
        let q = rng.q();
        let l = kernels::coordinates(&q);
        let hand = hand_coordinates(&q);
        assert!((l - hand).amax() <= 1e-12, "L at {q:?}: {l} vs hand {hand}");
    }
}

#[test]
fn body_jacobians_match_differences_of_the_poses() {
    // Linear rows against the central difference of the origin, angular rows against
    // vee(Ṙ·Rᵀ) with Ṙ by central differences; step h = 1e-6, tolerance 1e-8 absolute
    // (entries ≤ 1 m or 1; the difference errs by ≈ ε/h ≈ 1e-10). At 50 random q, all four
    // moving bodies; measured worst 7.5e-11.
    let h = 1e-6;
    let mut rng = Rng::new(0x1006);
    for _ in 0..SAMPLES / 5 {
        let q = rng.q();
        for b in 1..<Robot as Mechanism<N, A, P>>::BODY_NAMES.len() {
            let j = kernels::body_jacobian(&q, b);
            let (r, _) = kernels::pose(&q, b);
            for k in 0..N {
                let ek = parakin_tests::unit(k);
                let v = central(|t| kernels::pose(&(q + ek * t), b).1, h);
                let dr = central(|t| kernels::pose(&(q + ek * t), b).0, h);
                let w = parakin_tests::vee(&(dr * r.transpose()));
                for i in 0..3 {
                    assert!((j[(i, k)] - v[i]).abs() <= 1e-8, "body {b} v, q̇{k}");
                    assert!((j[(i + 3, k)] - w[i]).abs() <= 1e-8, "body {b} ω, q̇{k}");
                }
            }
        }
    }
}
