//! Spatial (6-D) motion vectors in the base frame, about the base origin O.
//!
//! A motion (ω, u) is a rigid velocity field: the velocity of the body-fixed point at x is
//! u + ω × x, so u is the velocity of the point passing through O. A joint coordinate's
//! motion axis is one ([`super::SymbolicKinematics::motion_axis`]).

use crate::symbolic::Graph;
use crate::symbolic::linalg::{Vec3, vec3_add, vec3_cross};

/// A spatial motion vector (ω, u); see the module doc.
#[derive(Debug, Clone, Copy)]
pub struct Spatial {
    /// ω
    pub angular: Vec3,
    /// u, the velocity of the point at O.
    pub linear: Vec3,
}

impl Spatial {
    /// The zero vector.
    pub fn zero(g: &mut Graph) -> Self {
        let z = g.zero();
        Self {
            angular: [z; 3],
            linear: [z; 3],
        }
    }

    /// The velocity u + ω × x of the body-fixed point at x under this motion.
    pub fn point_velocity(&self, g: &mut Graph, x: Vec3) -> Vec3 {
        let r = vec3_cross(g, self.angular, x);
        vec3_add(g, self.linear, r)
    }
}
