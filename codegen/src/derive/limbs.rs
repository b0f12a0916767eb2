//! The limbs in the frame of their `to` body, for the actuator kernels and the dynamics.
//!
//! A limb runs from the point a (fixed on body X, `from`) to the point b (fixed on body Y,
//! `to`). In Y's axes b is a constant; a is carried down the frame chain from the base
//! ([`Frames::from_base`]) when X is the base, and is a_Y = R_Yᵀ·(a_base − p_Y) otherwise,
//! with R_Y, p_Y the pose of Y, a_base the base-frame position of a and R_XY = R_Yᵀ·R_X the
//! rotation from X's axes to Y's. Hence d = b − a_Y, L = |d|, r = 1/L, n = r·d, all in Y's
//! axes.
//!
//! For d and the Jacobian rows, each end is taken at its *anchor* ([`Frames::anchor`]): the
//! nearest frame above its body's reached by constant translations only (same axes), at the
//! correspondingly shifted point — exact, and it saves carrying the unit force through those
//! translations. Motions and forces stay at the bodies' frames, whose motion the bodies need
//! anyway.
//!
//! The motion of the ends comes from the frame motions of [`Frames::forward`]:
//! ḃ = v + ω × b and b̈ = a + α × b + ω × (ω × b) in Y's frame, and the same in X's frame for
//! a, rotated by R_XY (an end on the base is at rest with the base's acceleration, carried
//! down the chain). A force F (in Y's axes) needed at b is the wrench (b × F, F) on Y's
//! frame; at a, F_X = R_XYᵀ·F is the wrench (a_X × F_X, F_X) on X's frame (nothing for
//! the base).
//!
//! The actuator Jacobian row of the limb is the generalised force of a unit tension:
//! ∂L/∂q = j_b − j_a, j_x the generalised forces ([`Frames::backward`]) of a unit force
//! along n at x — the wrench (b × n, n) on Y and (a_X × n_X, n_X), n_X = R_XYᵀ·n, on X.

use super::frames::{FrameMotion, Frames, Wrench};
use super::kinematics::SymbolicKinematics;
use crate::symbolic::linalg::{
    Mat3, Vec3, mat3_mul, mat3_transpose_vec, mat3_vec, vec3_add, vec3_const, vec3_cross,
    vec3_scale, vec3_sub,
};
use crate::symbolic::{Graph, Id};
use parakin_model::Mechanism;

/// One limb in the frame of its `to` body (see the module doc).
#[derive(Debug, Clone)]
pub struct LimbFrame {
    /// X, the body of `from`.
    pub from_body: usize,
    /// Y, the body of `to`.
    pub to_body: usize,
    /// X's frame.
    pub from_frame: usize,
    /// a in X's frame (constant).
    pub from_point: [f64; 3],
    /// Y's frame; the limb's vectors are in its axes.
    pub to_frame: usize,
    /// b in Y's frame (constant).
    pub to_point: [f64; 3],
    /// The anchors ([`Frames::anchor`]) of a and b: (frame, constant point), same axes as
    /// X's and Y's frames.
    pub anchors: [(usize, [f64; 3]); 2],
    /// R_XY: X's axes → Y's axes; `None` when X is the base (then base-frame quantities
    /// are carried down the frame chain, [`Frames::from_base`]).
    pub relative: Option<Mat3>,
    /// d = b − a in Y's axes.
    pub difference: Vec3,
    /// L = |d|.
    pub length: Id,
    /// r = 1/L.
    pub inverse_length: Id,
    /// n = r·d in Y's axes.
    pub axis: Vec3,
}

/// Velocities and accelerations of a limb's ends, in Y's axes.
#[derive(Debug, Clone, Copy)]
pub struct EndMotion {
    /// ȧ
    pub from_velocity: Vec3,
    /// ä
    pub from_acceleration: Vec3,
    /// ḃ
    pub to_velocity: Vec3,
    /// b̈
    pub to_acceleration: Vec3,
}

fn transpose(r: &Mat3) -> Mat3 {
    [0, 1, 2].map(|i| [r[0][i], r[1][i], r[2][i]])
}

/// ẋ = v + ω × x and ẍ = a + α × x + ω × (ω × x) of the constant point x of a frame.
fn point_motion(g: &mut Graph, m: &FrameMotion, x: [f64; 3]) -> (Vec3, Vec3) {
    let x = vec3_const(g, x);
    let wx = vec3_cross(g, m.angular_velocity, x);
    let xd = vec3_add(g, m.velocity, wx);
    let ax = vec3_cross(g, m.angular_acceleration, x);
    let wwx = vec3_cross(g, m.angular_velocity, wx);
    let xdd = vec3_add(g, m.acceleration, ax);
    (xd, vec3_add(g, xdd, wwx))
}

impl LimbFrame {
    /// The limbs of `m`.
    pub fn all(g: &mut Graph, m: &Mechanism, k: &SymbolicKinematics, frames: &Frames) -> Vec<Self> {
        m.limbs
            .iter()
            .enumerate()
            .map(|(l, limb)| {
                let (x, y) = (limb.from.body, limb.to.body);
                let (from_frame, to_frame) = (frames.body_frame[x], frames.body_frame[y]);
                let anchors = [
                    frames.anchor(g, from_frame, limb.from.point),
                    frames.anchor(g, to_frame, limb.to.point),
                ];
                // d = b − a from the anchor of b (the same vector, fewer steps).
                let (to_anchor, b) = anchors[1];
                let (relative, a) = if x == 0 {
                    let base = vec3_const(g, limb.from.point);
                    (None, frames.from_base(g, to_anchor, base, true))
                } else {
                    // a_Y = R_Yᵀ·(a_base − p_Y), then shifted like b to its anchor.
                    let ry_t = transpose(&k.rotation[y]);
                    let relative = mat3_mul(g, &ry_t, &k.rotation[x]);
                    let rel_base = vec3_sub(g, k.limb_from[l], k.origin[y]);
                    let a_y = mat3_vec(g, &ry_t, rel_base);
                    let shift: [f64; 3] = std::array::from_fn(|i| b[i] - limb.to.point[i]);
                    let shift = vec3_const(g, shift);
                    (Some(relative), vec3_add(g, a_y, shift))
                };
                let b = vec3_const(g, b);
                let difference = vec3_sub(g, b, a);
                let dd = g.dot(&difference, &difference);
                let length = g.sqrt(dd);
                let one = g.one();
                let inverse_length = g.div(one, length);
                let axis = vec3_scale(g, inverse_length, difference);
                Self {
                    from_body: x,
                    to_body: y,
                    from_frame,
                    from_point: limb.from.point,
                    to_frame,
                    to_point: limb.to.point,
                    anchors,
                    relative,
                    difference,
                    length,
                    inverse_length,
                    axis,
                }
            })
            .collect()
    }

    /// The motion of the ends at the frame motions `motion`.
    pub fn end_motion(&self, g: &mut Graph, frames: &Frames, motion: &[FrameMotion]) -> EndMotion {
        let my = &motion[self.to_frame];
        let (to_velocity, to_acceleration) = point_motion(g, my, self.to_point);
        let (from_velocity, from_acceleration) = match &self.relative {
            // The base is at rest with the acceleration of frame 0.
            None => {
                let a = frames.from_base(g, self.to_frame, motion[0].acceleration, false);
                ([g.zero(); 3], a)
            }
            Some(relative) => {
                let mx = &motion[self.from_frame];
                let (av, aa) = point_motion(g, mx, self.from_point);
                (mat3_vec(g, relative, av), mat3_vec(g, relative, aa))
            }
        };
        EndMotion {
            from_velocity,
            from_acceleration,
            to_velocity,
            to_acceleration,
        }
    }

    /// Adds the forces `from_force` at a and `to_force` at b (both in Y's axes) to the
    /// per-frame wrenches.
    pub fn apply(
        &self,
        g: &mut Graph,
        wrench: &mut [Wrench],
        from_force: Option<Vec3>,
        to_force: Option<Vec3>,
    ) {
        if let Some(f) = to_force
            && self.to_body != 0
        {
            let b = vec3_const(g, self.to_point);
            let w = Wrench {
                moment: vec3_cross(g, b, f),
                force: f,
            };
            let at = self.to_frame;
            wrench[at] = Wrench::add(g, &wrench[at], &w);
        }
        if let (Some(f), Some(relative)) = (from_force, &self.relative) {
            let fx = mat3_transpose_vec(g, relative, f);
            let a = vec3_const(g, self.from_point);
            let w = Wrench {
                moment: vec3_cross(g, a, fx),
                force: fx,
            };
            let at = self.from_frame;
            wrench[at] = Wrench::add(g, &wrench[at], &w);
        }
    }

    /// (j_a, j_b): the generalised forces of a unit force along n at a and at b (zero for
    /// an end on the base); the limb's actuator Jacobian row is j_b − j_a.
    pub fn projections(&self, g: &mut Graph, frames: &Frames, n: usize) -> (Vec<Id>, Vec<Id>) {
        let single = |g: &mut Graph, frame: usize, point: [f64; 3], axis: Vec3| {
            let mut wrench = vec![Wrench::zero(g); frames.frames.len()];
            let x = vec3_const(g, point);
            wrench[frame] = Wrench {
                moment: vec3_cross(g, x, axis),
                force: axis,
            };
            frames.backward(g, n, wrench)
        };
        let [(from_anchor, from_point), (to_anchor, to_point)] = self.anchors;
        let jb = single(g, to_anchor, to_point, self.axis);
        let ja = match &self.relative {
            None => vec![g.zero(); n],
            Some(relative) => {
                let nx = mat3_transpose_vec(g, relative, self.axis);
                single(g, from_anchor, from_point, nx)
            }
        };
        (ja, jb)
    }

    /// L̈ at q̈ = 0 from the bias motion of the ends: n·d̈ + r·(|ḋ|² − L̇²), L̇ = n·ḋ.
    pub fn length_bias_acceleration(&self, g: &mut Graph, e: &EndMotion) -> Id {
        let dd = vec3_sub(g, e.to_velocity, e.from_velocity);
        let ddd = vec3_sub(g, e.to_acceleration, e.from_acceleration);
        let along = g.dot(&self.axis, &ddd);
        let ldot = g.dot(&self.axis, &dd);
        let dd2 = g.dot(&dd, &dd);
        let ldot2 = g.mul(ldot, ldot);
        let perp = g.sub(dd2, ldot2);
        let centripetal = g.mul(perp, self.inverse_length);
        g.add(along, centripetal)
    }
}
