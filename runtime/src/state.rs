//! The desired motion of one control period.

/// The state of a trajectory at one instant: coordinates, velocities and accelerations.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct State<const N: usize> {
    /// Generalised coordinates q.
    pub q: [f64; N],
    /// Generalised velocities q̇.
    pub qd: [f64; N],
    /// Generalised accelerations q̈.
    pub qdd: [f64; N],
}

impl<const N: usize> State<N> {
    /// At rest at `q`: q̇ = q̈ = 0.
    pub const fn at_rest(q: [f64; N]) -> Self {
        Self {
            q,
            qd: [0.0; N],
            qdd: [0.0; N],
        }
    }
}
