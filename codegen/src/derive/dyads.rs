//! The dyad limbs: a crank driven about a fixed axis at B on the base, and a distal link from
//! the crank tip C to the point P of a moving body Y. All vectors here are in the base frame.
//!
//! **The crank angle in closed form.** With d = P − B, the unit axis n, the zero direction z
//! and w = n × z (constants of the spec), the crank is r = a·u, u = cos θ·z + sin θ·w, and
//! |P − (B + r)|² = b² reads (d·z)·cos θ + (d·w)·sin θ = k, k = (|d|² + a² − b²)/(2a). With
//! ρ² = (d·z)² + (d·w)² and s = √(ρ² − k²), the two solutions are
//!
//!   u = (k·d⊥ − σ·s·(n × d⊥))/ρ²,  d⊥ = (d·z)·z + (d·w)·w,  n × d⊥ = (d·z)·w − (d·w)·z,
//!
//! σ = +1 for `branch = "positive"` (then n·(r × e) = σ·a·s > 0, e = P − C = d − r) and −1
//! for `"negative"`. So u needs a square root and no trigonometry, and
//! θ = atan2(u·w, u·z) ∈ (−π, π]. ρ² − k² < 0 is out of reach; s = 0 is the fold, where the
//! distal link lies in the plane of the crank and the axis. The reach margin
//! (ρ² − k²)/b² is a kernel output of its own.
//!
//! **Rates.** With the crank tip's tangent t = n × r, differentiating |e|² = b² gives
//! e·(Ṗ − θ̇·t) = 0, so θ̇ = f·Ṗ with f = e/(e·t) = σ·e/(a·s): the row of J_r is the
//! generalised force of the force f at P ([`Frames::backward`]), as a limb's row is that
//! of its unit axis. Once more, with ė = Ṗ − θ̇·t and ṫ = −θ̇·r:
//! θ̈ = f·P̈ + σ·(θ̇²·e·r + |ė|²)/(a·s), P̈ relative to the base.
//!
//! **Dynamics.** The crank turns about a fixed axis: its only parameters are μ₁ = m·d
//! (gravity) and μ₂ = I + m·d² (inertia about the pivot), and it needs the torque
//! τ_c = μ₂·θ̈ + (μ₁/a)·t·ℓ about n (ℓ the base's acceleration: −g for gravity). The distal
//! link is a limb's lower link between C and P ([`super::dynamics`]: spin-free,
//! axisymmetric, L = b): it needs F_C at C and F_P at P. Since δC = t·δθ and δθ = f·δP,
//! the whole dyad needs the single force F_P + (τ_c + t·F_C)·f at P on Y — its generalised
//! force is then one more force in the Newton–Euler pass, exact through θ(q), θ̇ and θ̈.
//!
//! Its share of M, from T = ½μ₂θ̇² + T_link(Ċ, Ṗ) with Ċ = t·J_θ·q̇ (κ as for a limb with
//! no upper link, r = 1/b, nₑ = e/b, P⊥ = 1 − nₑ·nₑᵀ), is
//!
//!   μ₂r²·J_Pᵀ·J_P − μ₂r²·j_n·j_nᵀ + c_θθ·J_θ·J_θᵀ + κ_ab·(J_θ·j_tᵀ + j_t·J_θᵀ),
//!
//! the first term a point mass at P (composite-rigid-body), j_v the generalised force of
//! the force v at P, j_n = j_{nₑ}, j_t = j_{P⊥·t}, c_θθ = μ₂ᶜ + μ₀a² + κ_a·(a² − (nₑ·t)²).

use super::frames::{FrameMotion, Frames, Wrench};
use super::kinematics::SymbolicKinematics;
use crate::symbolic::linalg::{
    Vec3, mat3_vec, vec3_add, vec3_const, vec3_cross, vec3_scale, vec3_sub,
};
use crate::symbolic::{Graph, Id};
use parakin_model::{Dyad, Mechanism};

/// One dyad's geometry at q (see the module doc), base frame.
#[derive(Debug, Clone)]
pub struct DyadFrame {
    /// Y, the body of P.
    pub to_body: usize,
    /// Y's frame.
    pub to_frame: usize,
    /// P in Y's frame (constant).
    pub to_point: [f64; 3],
    /// The anchor of P ([`Frames::anchor`]).
    pub anchor: (usize, [f64; 3]),
    /// a
    pub proximal: f64,
    /// b
    pub distal: f64,
    /// B
    pub pivot: [f64; 3],
    /// P in the base frame.
    pub far: Vec3,
    /// r = C − B, the crank.
    pub crank: Vec3,
    /// t = n × r.
    pub tangent: Vec3,
    /// e = P − C, the distal link.
    pub link: Vec3,
    /// nₑ = e/b.
    pub link_axis: Vec3,
    /// θ
    pub angle: Id,
    /// 1/(e·t) = σ/(a·s).
    pub inverse_lever: Id,
    /// f = e/(e·t): θ̇ = f·Ṗ.
    pub rate_force: Vec3,
    /// (ρ² − k²)/b².
    pub margin: Id,
}

/// The motion of a dyad: θ̇, θ̈ and the velocities and accelerations of C and P (base
/// frame; the accelerations include the base's).
#[derive(Debug, Clone, Copy)]
pub struct DyadMotion {
    /// θ̇
    pub rate: Id,
    /// θ̈
    pub acceleration: Id,
    /// Ċ
    pub tip_velocity: Vec3,
    /// C̈
    pub tip_acceleration: Vec3,
    /// Ṗ
    pub far_velocity: Vec3,
    /// P̈
    pub far_acceleration: Vec3,
}

impl DyadFrame {
    /// The dyads of `m`.
    pub fn all(g: &mut Graph, m: &Mechanism, k: &SymbolicKinematics, frames: &Frames) -> Vec<Self> {
        m.dyads
            .iter()
            .map(|dy| Self::new(g, dy, k, frames))
            .collect()
    }

    fn new(g: &mut Graph, dy: &Dyad, k: &SymbolicKinematics, frames: &Frames) -> Self {
        let y = dy.to.body;
        let to_frame = frames.body_frame[y];
        let anchor = frames.anchor(g, to_frame, dy.to.point);
        let n = dy.axis;
        let z = dy.zero;
        let w = [
            n[1] * z[2] - n[2] * z[1],
            n[2] * z[0] - n[0] * z[2],
            n[0] * z[1] - n[1] * z[0],
        ];
        let (a, b) = (dy.proximal, dy.distal);
        let sigma = dy.branch.sign();
        let local = vec3_const(g, dy.to.point);
        let turned = mat3_vec(g, &k.rotation[y], local);
        let far = vec3_add(g, k.origin[y], turned);
        let pivot = vec3_const(g, dy.from.point);
        let d = vec3_sub(g, far, pivot);
        let (zc, wc) = (vec3_const(g, z), vec3_const(g, w));
        let dz = g.dot(&d, &zc);
        let dw = g.dot(&d, &wc);
        let dd = g.dot(&d, &d);
        let dz2 = g.mul(dz, dz);
        let dw2 = g.mul(dw, dw);
        let rho2 = g.add(dz2, dw2);
        let shifted = g.constant(a * a - b * b);
        let kk = g.add(dd, shifted);
        let kk = g.scale(1.0 / (2.0 * a), kk);
        let k2 = g.mul(kk, kk);
        let disc = g.sub(rho2, k2);
        let margin = g.scale(1.0 / (b * b), disc);
        let s = g.sqrt(disc);
        let ss = g.scale(sigma, s);
        // u·z and u·w, times ρ².
        let kdz = g.mul(kk, dz);
        let sdw = g.mul(ss, dw);
        let kdw = g.mul(kk, dw);
        let sdz = g.mul(ss, dz);
        let uz = g.add(kdz, sdw);
        let uw = g.sub(kdw, sdz);
        let angle = g.atan2(uw, uz);
        let one = g.one();
        let inv_rho2 = g.div(one, rho2);
        let uz = g.mul(uz, inv_rho2);
        let uw = g.mul(uw, inv_rho2);
        let az = g.scale(a, uz);
        let aw = g.scale(a, uw);
        let rz = vec3_scale(g, az, zc);
        let rw = vec3_scale(g, aw, wc);
        let crank = vec3_add(g, rz, rw);
        // t = n × r = a·(u·z)·w − a·(u·w)·z.
        let tw = vec3_scale(g, az, wc);
        let tz = vec3_scale(g, aw, zc);
        let tangent = vec3_sub(g, tw, tz);
        let link = vec3_sub(g, d, crank);
        let inv_b = g.constant(1.0 / b);
        let link_axis = vec3_scale(g, inv_b, link);
        let a_s = g.scale(sigma * a, s);
        let inverse_lever = g.div(one, a_s);
        let rate_force = vec3_scale(g, inverse_lever, link);
        Self {
            to_body: y,
            to_frame,
            to_point: dy.to.point,
            anchor,
            proximal: a,
            distal: b,
            pivot: dy.from.point,
            far,
            crank,
            tangent,
            link,
            link_axis,
            angle,
            inverse_lever,
            rate_force,
            margin,
        }
    }

    /// C = B + r.
    pub fn tip(&self, g: &mut Graph) -> Vec3 {
        let b = vec3_const(g, self.pivot);
        vec3_add(g, b, self.crank)
    }

    /// The generalised force of the force `v` (base frame) at P: J_Pᵀ·v.
    pub fn project(&self, g: &mut Graph, frames: &Frames, n: usize, v: Vec3) -> Vec<Id> {
        let mut wrench = vec![Wrench::zero(g); frames.frames.len()];
        let (frame, point) = self.anchor;
        let local = frames.from_base(g, frame, v, false);
        let x = vec3_const(g, point);
        wrench[frame] = Wrench {
            moment: vec3_cross(g, x, local),
            force: local,
        };
        frames.backward(g, n, wrench)
    }

    /// Adds the force `force` (base frame) at P to the per-frame wrenches.
    pub fn apply(&self, g: &mut Graph, frames: &Frames, wrench: &mut [Wrench], force: Vec3) {
        let (frame, point) = self.anchor;
        if self.to_body == 0 {
            return;
        }
        let local = frames.from_base(g, frame, force, false);
        let x = vec3_const(g, point);
        let w = Wrench {
            moment: vec3_cross(g, x, local),
            force: local,
        };
        wrench[frame] = Wrench::add(g, &wrench[frame], &w);
    }

    /// The dyad's motion at the frame motions `motion` (whose base accelerates with
    /// `motion[0].acceleration`, in the base frame); θ̈ = 0 if `at_rest`.
    pub fn motion(
        &self,
        g: &mut Graph,
        k: &SymbolicKinematics,
        motion: &[FrameMotion],
        at_rest: bool,
    ) -> DyadMotion {
        let m = &motion[self.to_frame];
        let x = vec3_const(g, self.to_point);
        let wx = vec3_cross(g, m.angular_velocity, x);
        let v = vec3_add(g, m.velocity, wx);
        let ax = vec3_cross(g, m.angular_acceleration, x);
        let wwx = vec3_cross(g, m.angular_velocity, wx);
        let acc = vec3_add(g, m.acceleration, ax);
        let acc = vec3_add(g, acc, wwx);
        let rotation = &k.rotation[self.to_body];
        let far_velocity = mat3_vec(g, rotation, v);
        let far_acceleration = mat3_vec(g, rotation, acc);
        let base = motion[0].acceleration;
        let rate = g.dot(&self.rate_force, &far_velocity);
        let acceleration = if at_rest {
            g.zero()
        } else {
            let relative = vec3_sub(g, far_acceleration, base);
            let direct = g.dot(&self.rate_force, &relative);
            let tv = vec3_scale(g, rate, self.tangent);
            let ed = vec3_sub(g, far_velocity, tv);
            let ed2 = g.dot(&ed, &ed);
            let er = g.dot(&self.link, &self.crank);
            let rate2 = g.mul(rate, rate);
            let centripetal = g.mul(rate2, er);
            let sum = g.add(centripetal, ed2);
            let lever = g.mul(sum, self.inverse_lever);
            g.add(direct, lever)
        };
        let tip_velocity = vec3_scale(g, rate, self.tangent);
        let ta = vec3_scale(g, acceleration, self.tangent);
        let rate2 = g.mul(rate, rate);
        let rr = vec3_scale(g, rate2, self.crank);
        let tip = vec3_sub(g, ta, rr);
        let tip_acceleration = vec3_add(g, tip, base);
        DyadMotion {
            rate,
            acceleration,
            tip_velocity,
            tip_acceleration,
            far_velocity,
            far_acceleration,
        }
    }

    /// J̇_θ·q̇ from the motion at q̈ = 0 without gravity: the θ̈ of that motion.
    pub fn rate_bias(
        &self,
        g: &mut Graph,
        k: &SymbolicKinematics,
        bias_motion: &[FrameMotion],
    ) -> Id {
        self.motion(g, k, bias_motion, false).acceleration
    }
}
