//! The generalised force of an external wrench, J_extᵀ·w, against gravity: the weight of a
//! body is a wrench at its origin (f = m·g, n = (R·c) × m·g), and G restricted to that
//! body's inertial parameters (G is linear in π) must equal −J_extᵀ·w.

use nalgebra::Vector3;
use parakin_generated::Mechanism;
use parakin_tests::{A, N, P, Rng, Robot};

#[test]
fn the_weight_of_each_body_as_a_wrench_reproduces_gravity() {
    let model = parakin_model::reference();
    let names = <Robot as Mechanism<N, A, P>>::PARAMETER_NAMES;
    let nominal = <Robot as Mechanism<N, A, P>>::NOMINAL_PARAMETERS;
    let g = Vector3::from(<Robot as Mechanism<N, A, P>>::GRAVITY);
    let mut rng = Rng::new(41);
    for _ in 0..50 {
        let q: [f64; N] = rng.q().into();
        for (b, body) in model.bodies.iter().enumerate().skip(1) {
            let inertia = body.inertia.expect("moving bodies have inertia");
            // π with only this body's parameters.
            let prefix = format!("{}.", body.name);
            let mut params = [0.0; P];
            for (k, name) in names.iter().enumerate() {
                if name.starts_with(&prefix) {
                    params[k] = nominal[k];
                }
            }
            let mut gravity = [0.0; N];
            <Robot as Mechanism<N, A, P>>::gravity_forces(&q, &params, &mut gravity);
            let (rotation, _) = <Robot as Mechanism<N, A, P>>::body_pose(&q, b).unwrap();
            let r = nalgebra::Matrix3::from_row_slice(rotation.as_flattened());
            let weight = inertia.mass * g;
            let moment = (r * Vector3::from(inertia.com)).cross(&weight);
            let wrench = [weight.x, weight.y, weight.z, moment.x, moment.y, moment.z];
            let q_ext =
                <Robot as Mechanism<N, A, P>>::wrench_generalised_force(&q, b, &wrench).unwrap();
            for i in 0..N {
                // Exact up to rounding: 1e-12 against forces of order 10–100.
                assert!(
                    (gravity[i] + q_ext[i]).abs() < 1e-12 * (1.0 + gravity[i].abs()),
                    "{}: G = {gravity:?}, J_extᵀw = {q_ext:?}",
                    body.name
                );
            }
        }
    }
    assert!(
        <Robot as Mechanism<N, A, P>>::wrench_generalised_force(&[0.0; N], 99, &[0.0; 6]).is_none()
    );
}
