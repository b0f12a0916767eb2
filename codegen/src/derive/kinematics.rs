//! Forward kinematics of the tree in the base frame, as symbols: body poses, limb ends, the
//! angular-velocity Jacobian and the coordinates' motion axes. (The actuator kernels and the
//! dynamics use the frame chain of [`super::frames`] and [`super::limbs`].)
//!
//! Each joint is a chain of elementary motions (rotations about and translations along
//! constant axes of the current frame). Walking the tree from the base gives every body's
//! rotation `R` and origin `p` in the base frame, and — recursively, without
//! differentiating — the angular-velocity Jacobian: a rotation by qₖ about axis `a` of a
//! frame with rotation `R_cur` adds `R_cur·a` to column k of every body below it.
//!
//! The same walk gives each coordinate's motion axis sₖ = (a, p × a) for a rotation about the
//! unit axis a through the point p, (0, a) for a translation along a (base frame, about the
//! base origin O; see [`Spatial`]), and with it the Jacobian of any point fixed on a body.

use super::spatial::Spatial;
use crate::symbolic::linalg::{
    Mat3, Vec3, mat3_identity, mat3_mul, mat3_vec, rotation_about_axis, vec3_add, vec3_const,
    vec3_cross, vec3_scale, vec3_sub,
};
use crate::symbolic::{Graph, Id, Input};
use parakin_model::{JointKind, Mechanism};

/// One elementary motion of a joint.
#[derive(Debug, Clone, Copy)]
enum Motion {
    Rotate([f64; 3], usize),
    Translate([f64; 3], usize),
}

fn motions(kind: &JointKind) -> Vec<Motion> {
    const X: [f64; 3] = [1.0, 0.0, 0.0];
    const Y: [f64; 3] = [0.0, 1.0, 0.0];
    const Z: [f64; 3] = [0.0, 0.0, 1.0];
    match *kind {
        JointKind::Revolute { axis, coordinate } => vec![Motion::Rotate(axis, coordinate)],
        JointKind::Prismatic { axis, coordinate } => vec![Motion::Translate(axis, coordinate)],
        JointKind::Universal { axes, coordinates } => vec![
            Motion::Rotate(axes[0], coordinates[0]),
            Motion::Rotate(axes[1], coordinates[1]),
        ],
        JointKind::Free { coordinates: c } => vec![
            Motion::Translate(X, c[0]),
            Motion::Translate(Y, c[1]),
            Motion::Translate(Z, c[2]),
            Motion::Rotate(X, c[3]),
            Motion::Rotate(Y, c[4]),
            Motion::Rotate(Z, c[5]),
        ],
    }
}

/// The symbolic kinematics of a mechanism.
#[derive(Debug, Clone)]
pub struct SymbolicKinematics {
    /// q as graph variables.
    pub q: Vec<Id>,
    /// q̇ as graph variables.
    pub qd: Vec<Id>,
    /// Rotation of each body (base frame ← body frame); the base's is the identity.
    pub rotation: Vec<Mat3>,
    /// Origin of each body in the base frame.
    pub origin: Vec<Vec3>,
    /// Angular-velocity Jacobian of each body: `angular_jacobian[b][k]` is the base-frame
    /// angular velocity of body b per unit q̇ₖ.
    pub angular_jacobian: Vec<Vec<Vec3>>,
    /// Each limb's `from` end in the base frame.
    pub limb_from: Vec<Vec3>,
    /// Each limb's `to` end in the base frame.
    pub limb_to: Vec<Vec3>,
    /// Each limb's length ‖to − from‖.
    pub limb_length: Vec<Id>,
    /// Each limb's unit axis n = (to − from)/length.
    pub limb_axis: Vec<Vec3>,
    /// Motion axis sₖ of each coordinate (see the module doc).
    pub motion_axis: Vec<Spatial>,
    /// The coordinates that move each body, from the base outwards.
    pub supporting: Vec<Vec<usize>>,
}

impl SymbolicKinematics {
    /// Builds the kinematics of `m` in `g`.
    pub fn new(g: &mut Graph, m: &Mechanism) -> Self {
        let n = m.dof();
        let q: Vec<Id> = (0..n).map(|i| g.var(Input::Q, i)).collect();
        let qd: Vec<Id> = (0..n).map(|i| g.var(Input::Qd, i)).collect();
        let nb = m.bodies.len();
        let zero3 = [g.zero(); 3];
        let mut rotation = vec![mat3_identity(g); nb];
        let mut origin = vec![zero3; nb];
        let mut angular_jacobian = vec![vec![zero3; n]; nb];
        let zero_spatial = Spatial::zero(g);
        let mut motion_axis = vec![zero_spatial; n];
        let mut supporting: Vec<Vec<usize>> = vec![Vec::new(); nb];
        for joint in &m.joints {
            let parent = joint.parent;
            let mut r = rotation[parent];
            let parent_point = vec3_const(g, joint.parent_point);
            let offset = mat3_vec(g, &r, parent_point);
            let mut p = vec3_add(g, origin[parent], offset);
            let mut omega = angular_jacobian[parent].clone();
            let mut support = supporting[parent].clone();
            for motion in motions(&joint.kind) {
                let (s, k) = match motion {
                    Motion::Rotate(axis, k) => {
                        let a = vec3_const(g, axis);
                        let world_axis = mat3_vec(g, &r, a);
                        omega[k] = vec3_add(g, omega[k], world_axis);
                        let step = rotation_about_axis(g, axis, q[k]);
                        r = mat3_mul(g, &r, &step);
                        let moment = vec3_cross(g, p, world_axis);
                        (
                            Spatial {
                                angular: world_axis,
                                linear: moment,
                            },
                            k,
                        )
                    }
                    Motion::Translate(axis, k) => {
                        let a = vec3_const(g, axis);
                        let world_axis = mat3_vec(g, &r, a);
                        let shift = vec3_scale(g, q[k], world_axis);
                        p = vec3_add(g, p, shift);
                        (
                            Spatial {
                                angular: zero3,
                                linear: world_axis,
                            },
                            k,
                        )
                    }
                };
                motion_axis[k] = s;
                support.push(k);
            }
            let child_point = vec3_const(g, joint.child_point);
            let back = mat3_vec(g, &r, child_point);
            p = vec3_sub(g, p, back);
            rotation[joint.child] = r;
            origin[joint.child] = p;
            angular_jacobian[joint.child] = omega;
            supporting[joint.child] = support;
        }

        let point = |g: &mut Graph, body: usize, local: [f64; 3]| {
            let l = vec3_const(g, local);
            let rl = mat3_vec(g, &rotation[body], l);
            vec3_add(g, origin[body], rl)
        };
        let mut limb_from = Vec::new();
        let mut limb_to = Vec::new();
        let mut limb_length = Vec::new();
        let mut limb_axis = Vec::new();
        for limb in &m.limbs {
            let a = point(g, limb.from.body, limb.from.point);
            let b = point(g, limb.to.body, limb.to.point);
            let d = vec3_sub(g, b, a);
            let dd = g.dot(&d, &d);
            let len = g.sqrt(dd);
            let inv = {
                let one = g.one();
                g.div(one, len)
            };
            limb_axis.push(vec3_scale(g, inv, d));
            limb_from.push(a);
            limb_to.push(b);
            limb_length.push(len);
        }
        Self {
            q,
            qd,
            rotation,
            origin,
            angular_jacobian,
            limb_from,
            limb_to,
            limb_length,
            limb_axis,
            motion_axis,
            supporting,
        }
    }
}

impl SymbolicKinematics {
    /// The Jacobian columns ∂x/∂qₖ = wₖ + aₖ × x of the point x fixed on `body`, sₖ = (aₖ, wₖ)
    /// (zero for the coordinates that do not move it).
    pub fn point_jacobian(&self, g: &mut Graph, body: usize, x: Vec3) -> Vec<Vec3> {
        let mut out = vec![[g.zero(); 3]; self.q.len()];
        for &j in &self.supporting[body] {
            out[j] = self.motion_axis[j].point_velocity(g, x);
        }
        out
    }
}
