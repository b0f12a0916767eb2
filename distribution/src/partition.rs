//! [`Partition`]: which actuators are position and which force controlled, on fixed-size
//! arrays.

use crate::error::DistributionError;

/// Which actuators are position-controlled (the N rows of J_d = J_nr) and which are
/// force-controlled (the R rows of J_R), in actuator order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Partition<const N: usize, const R: usize> {
    /// Indices of the position actuators.
    pub position: [usize; N],
    /// Indices of the force actuators.
    pub force: [usize; R],
}

impl<const N: usize, const R: usize> Partition<N, R> {
    /// The partition given by `force_controlled[i]` for each actuator.
    // `p` counts the position actuators (exactly N, checked) and `r` the force ones
    // (exactly N + R − N = R): each index is below its array's length.
    #[allow(clippy::indexing_slicing)]
    pub fn from_roles(force_controlled: &[bool]) -> Result<Self, DistributionError> {
        let position_count = force_controlled.iter().filter(|f| !**f).count();
        if position_count != N || force_controlled.len() != N + R {
            return Err(DistributionError::Partition {
                position: position_count,
                dof: N,
            });
        }
        let mut position = [0; N];
        let mut force = [0; R];
        let (mut p, mut r) = (0, 0);
        for (i, &is_force) in force_controlled.iter().enumerate() {
            if is_force {
                force[r] = i;
                r += 1;
            } else {
                position[p] = i;
                p += 1;
            }
        }
        Ok(Self { position, force })
    }
}
