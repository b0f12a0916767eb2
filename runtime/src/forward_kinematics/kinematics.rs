//! [`Kinematics`]: the actuator kinematics the solver needs, with run-time sizes.

/// The actuator kinematics FK needs, with run-time sizes.
pub trait Kinematics {
    /// N, the number of generalised coordinates.
    fn dof(&self) -> usize;
    /// A, the number of actuators.
    fn actuator_count(&self) -> usize;
    /// L(q) (A) into `coordinates`.
    fn actuator_coordinates(&self, q: &[f64], coordinates: &mut [f64]);
    /// J_r(q) = ∂L/∂q (A×N, row-major) into `jacobian`.
    fn actuator_jacobian(&self, q: &[f64], jacobian: &mut [f64]);
    /// Whether actuator coordinate `i` is an angle in (−π, π] (a dyad's crank), whose
    /// residual is taken modulo 2π.
    fn wrapped(&self, i: usize) -> bool {
        let _ = i;
        false
    }
}
