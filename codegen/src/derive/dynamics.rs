//! The dynamics in the tree coordinates, recursively: a Newton–Euler pass over the frame
//! chain of [`Frames`] for c, G and τ, and the composite-rigid-body algorithm for M, with
//! the limbs as forces at their ends ([`LimbFrame`]). Nothing is differentiated
//! symbolically; the operation count is linear in the bodies and limbs (M: quadratic in
//! the coordinates).
//!
//! **Rigid bodies.** Body b has the mass m, the first moment h = m·c and the inertia tensor
//! I about its origin, in its own axes (the parameters π). At the motion (ω, v, α, a) of
//! its frame ([`Frames::forward`]; a the acceleration of the origin) it needs the wrench
//! f = m·a + α × h + ω × (ω × h), n = I·α + ω × (I·ω) + h × a about its origin
//! ([`Inertia::newton_euler`]); gravity enters as the acceleration −g of the base.
//!
//! **Limbs.** A limb is two spin-free axisymmetric links on the unit axis n = d/L,
//! d = b − a, the lower at end a, the upper at end b, with
//! T = ½μ₀ˡ|ȧ|² + μ₁ˡ ȧ·ṅ + ½μ₂ˡ|ṅ|² + ½μ₀ᵘ|ḃ|² − μ₁ᵘ ḃ·ṅ + ½μ₂ᵘ|ṅ|² and
//! V = −g·(μ₀ˡ a + μ₀ᵘ b + (μ₁ˡ − μ₁ᵘ) n) (μ₀ = m, μ₁ = m·d, μ₂ = I⊥ + m·d²; exact because a
//! link's angular velocity is n × ṅ). With ṅ = P·ḋ/L, P = 1 − n·nᵀ, T is the quadratic
//! form of the end velocities with the blocks Λ_aa = μ₀ˡ + κ_a·P, Λ_bb = μ₀ᵘ + κ_b·P,
//! Λ_ab = κ_ab·P, where, with r = 1/L and μ₂ = μ₂ˡ + μ₂ᵘ,
//!
//!   κ_a = μ₂r² − 2μ₁ˡr,   κ_b = μ₂r² − 2μ₁ᵘr,   κ_ab = (μ₁ˡ + μ₁ᵘ)r − μ₂r².
//!
//! Lagrange's equations in the natural coordinates (a, b, n), whose metric is constant, with
//! the closed form n̈ = r·(P·d̈ − 2L̇ṅ) − |ṅ|²·n, L̇ = n·ḋ, give the forces the limb needs at
//! its ends (ä, b̈ the accelerations less g):
//!
//!   F_a = λ_a·ä + κ_ab·b̈ + c_a·ḋ − (κ_a·n·ä + κ_ab·n·b̈ + μ₁ˡ|ṅ|² + c_a·L̇)·n,
//!   F_b = λ_b·b̈ + κ_ab·ä − c_b·ḋ − (κ_b·n·b̈ + κ_ab·n·ä − μ₁ᵘ|ṅ|² − c_b·L̇)·n,
//!
//! λ_a = μ₀ˡ + κ_a, λ_b = μ₀ᵘ + κ_b, c_a = 2(μ₂r² − μ₁ˡr)·r·L̇, c_b = 2(μ₂r² − μ₁ᵘr)·r·L̇,
//! |ṅ|² = r²(|ḋ|² − L̇²), all vectors in the axes of the `to` body. An end on the base
//! contributes nothing; for one fixed on the base (ȧ = 0) the a-terms vanish by folding.
//!
//! **Generalised forces** ([`Frames::backward`]), from the body wrenches and the limb forces:
//!
//! * c(q, q̇) = C·q̇: the pass with q̇ at q̈ = 0, without gravity;
//! * G(q) = ∂V/∂q: the pass at rest, the base accelerated by −g, with the static limb
//!   forces F_a = (μ₀ˡ − γ)·ℓ + γ·(n·ℓ)·n, F_b = (μ₀ᵘ + γ)·ℓ − γ·(n·ℓ)·n, γ = (μ₁ˡ − μ₁ᵘ)/L,
//!   ℓ = −g (the gradients of V in the ends);
//! * τ(q, q̇, q̈) = M·q̈ + c + G: the pass with q̇, q̈ and gravity ([`Dynamics::inverse_dynamics`];
//!   [`Dynamics::inverse_dynamics_from_parts`] forms it from M, c and G instead);
//! * the bias c + G: the same pass at q̈ = 0 ([`Dynamics::bias`]; the inertial limb forces at
//!   rest with the base accelerated by −g are the static ones, so it is c + G exactly, to
//!   rounding), what forward dynamics needs.
//!
//! **Mass matrix** ([`Frames::composite_mass_matrix`]): M_ij = s_i·(I^c_j·s_j), I^c_j the
//! composite inertia of everything coordinate j moves, each limb end x adding a point mass
//! λ_x at its (constant) point in its body's frame; plus the rank-one limb terms
//! −κ_a·j_a·j_aᵀ − κ_b·j_b·j_bᵀ − κ_ab·(j_a·j_bᵀ + j_b·j_aᵀ) and the coupling
//! κ_ab·(J_aᵀ·J_b + J_bᵀ·J_a) of limbs between two moving bodies, J_x the Jacobian of the
//! end x and j_x = J_xᵀ·n ([`LimbFrame::projections`]; j_b − j_a is the limb's row of the
//! actuator Jacobian).
//!
//! All of it is linear in the inertial parameters π, which are kernel inputs: the plant and
//! the controller can run the same kernels with different masses. A parameter that is zero
//! in the spec is not an input but the constant 0 ([`is_free`]).

use super::dyads::{DyadFrame, DyadMotion};
use super::frames::{FrameMotion, Frames, Inertia, Wrench};
use super::kinematics::SymbolicKinematics;
use super::limbs::{EndMotion, LimbFrame};
pub use super::parameters::{
    Parameter, all_parameters, body_parameters, crank_parameters, is_free, link_parameters,
    parameters,
};
use crate::symbolic::linalg::{Vec3, mat3_vec, vec3_add, vec3_const, vec3_scale, vec3_sub};
use crate::symbolic::{Graph, Id, Input};
use parakin_model::Mechanism;

/// The symbolic dynamics.
#[derive(Debug, Clone)]
pub struct Dynamics {
    /// M(q, π), row-major n×n.
    pub mass_matrix: Vec<Vec<Id>>,
    /// c(q, q̇, π) = C·q̇.
    pub coriolis: Vec<Id>,
    /// G(q, π).
    pub gravity: Vec<Id>,
    /// τ = M·q̈ + c + G by one Newton–Euler pass (the cheapest way to τ alone).
    pub inverse_dynamics: Vec<Id>,
    /// τ = M·q̈ + c + G formed from M, c and G (the cheapest way when those are computed
    /// anyway).
    pub inverse_dynamics_from_parts: Vec<Id>,
    /// c(q, q̇, π) + G(q, π) by one Newton–Euler pass at q̈ = 0 with gravity (the cheapest
    /// way to the bias alone).
    pub bias: Vec<Id>,
    /// V(q, π).
    pub potential_energy: Id,
    /// T(q, q̇, π) = ½·q̇ᵀ·M·q̇.
    pub kinetic_energy: Id,
}

/// A body's parameters as graph inputs: (m, h, I) in its own frame, and its first moment
/// about O in the base frame, h_O = m·p + R·h (for V).
#[derive(Debug, Clone, Copy)]
struct Body {
    body: usize,
    local: Inertia,
    first_moment_world: Vec3,
}

/// A limb's parameters and the scalars of its kinetic energy (see the module doc).
#[derive(Debug, Clone, Copy)]
struct LimbInertia {
    mu0_lower: Id,
    mu1_lower: Id,
    mu0_upper: Id,
    mu1_upper: Id,
    kappa_a: Id,
    kappa_b: Id,
    kappa_ab: Id,
    lambda_a: Id,
    lambda_b: Id,
    /// 2·(μ₂r² − μ₁ˡr)·r
    velocity_a: Id,
    /// 2·(μ₂r² − μ₁ᵘr)·r
    velocity_b: Id,
}

/// A dyad's parameters: its crank's (μ₁, μ₂) and its distal link as a limb without an
/// upper link.
#[derive(Debug, Clone, Copy)]
struct DyadInertia {
    crank_mu1: Id,
    crank_mu2: Id,
    link: LimbInertia,
    link_mu2: Id,
}

impl Dynamics {
    /// Derives the dynamics of `m` from its kinematics `k`, frame chain `frames`, limbs
    /// `limb_frames` and dyads `dyad_frames`.
    pub fn new(
        g: &mut Graph,
        m: &Mechanism,
        k: &SymbolicKinematics,
        frames: &Frames,
        limb_frames: &[LimbFrame],
        dyad_frames: &[DyadFrame],
    ) -> Self {
        let n = m.dof();
        let qdd: Vec<Id> = (0..n).map(|i| g.var(Input::Qdd, i)).collect();
        let gravity = vec3_const(g, m.gravity);
        let minus_g = vec3_const(g, m.gravity.map(|x| -x));
        let model = InertialModel::new(g, m, k, frames, limb_frames, dyad_frames);
        // c: velocities, bias accelerations, no gravity.
        let zero3 = [g.zero(); 3];
        let motion = frames.forward(g, &k.qd, None, zero3);
        let coriolis = model.forces(g, &motion, true);
        // τ: velocities, bias plus q̈ accelerations, the base accelerated by −g.
        let motion = frames.forward(g, &k.qd, Some(&qdd), minus_g);
        let inverse_dynamics = model.forces(g, &motion, true);
        // G: at rest, the base accelerated by −g.
        let rest = vec![g.zero(); n];
        let motion = frames.forward(g, &rest, None, minus_g);
        let gravity_forces = model.forces(g, &motion, false);

        let mass_matrix = model.mass_matrix(g);
        let mut inverse_dynamics_from_parts = Vec::with_capacity(n);
        for i in 0..n {
            let mq = g.dot(&mass_matrix[i], &qdd);
            let cg = g.add(coriolis[i], gravity_forces[i]);
            inverse_dynamics_from_parts.push(g.add(mq, cg));
        }
        let potential = model.potential_energy(g, gravity);
        let kinetic_energy = kinetic_energy(g, &mass_matrix, &k.qd);

        // c + G: velocities, bias accelerations, the base accelerated by −g. Built last, so
        // the nodes of the other kernels (and their emitted names) do not depend on it.
        let motion = frames.forward(g, &k.qd, None, minus_g);
        let bias = model.forces(g, &motion, true);
        Self {
            mass_matrix,
            coriolis,
            gravity: gravity_forces,
            inverse_dynamics,
            inverse_dynamics_from_parts,
            bias,
            potential_energy: potential,
            kinetic_energy,
        }
    }
}

/// The mechanism with its inertial parameters as graph inputs, in the order of
/// [`all_parameters`]: what the generalised forces, M and V are formed from.
struct InertialModel<'a> {
    m: &'a Mechanism,
    k: &'a SymbolicKinematics,
    frames: &'a Frames,
    limb_frames: &'a [LimbFrame],
    dyad_frames: &'a [DyadFrame],
    bodies: Vec<Body>,
    limbs: Vec<LimbInertia>,
    dyads: Vec<DyadInertia>,
}

impl<'a> InertialModel<'a> {
    /// The parameters of the bodies, then the limbs, then the dyads of `m`.
    fn new(
        g: &mut Graph,
        m: &'a Mechanism,
        k: &'a SymbolicKinematics,
        frames: &'a Frames,
        limb_frames: &'a [LimbFrame],
        dyad_frames: &'a [DyadFrame],
    ) -> Self {
        // The next entry of π for a parameter with this spec value, or the constant 0 for
        // one that is not an input ([`is_free`]); in the order of [`all_parameters`].
        let mut param_index = 0usize;
        let mut param = |g: &mut Graph, nominal: f64| {
            if !is_free(nominal) {
                return g.zero();
            }
            let id = g.var(Input::Param, param_index);
            param_index += 1;
            id
        };

        let mut bodies = Vec::new();
        for (b, body) in m.bodies.iter().enumerate() {
            let Some(inertia) = &body.inertia else {
                continue;
            };
            let v = body_parameters(inertia);
            let mass = param(g, v[0]);
            let h: Vec3 = [param(g, v[1]), param(g, v[2]), param(g, v[3])];
            let s: Vec<Id> = v[4..].iter().map(|&x| param(g, x)).collect();
            let inertia = [[s[0], s[3], s[4]], [s[3], s[1], s[5]], [s[4], s[5], s[2]]];
            let rh = mat3_vec(g, &k.rotation[b], h);
            let mp = vec3_scale(g, mass, k.origin[b]);
            bodies.push(Body {
                body: b,
                local: Inertia {
                    mass,
                    first_moment: h,
                    inertia,
                },
                first_moment_world: vec3_add(g, mp, rh),
            });
        }
        let mut limbs = Vec::new();
        for (limb, spec) in limb_frames.iter().zip(&m.limbs) {
            let [lower, upper] = [&spec.lower_link, &spec.upper_link]
                .map(|link| link_parameters(link).map(|x| param(g, x)));
            limbs.push(limb_inertia(g, limb.inverse_length, lower, upper));
        }
        let mut dyads = Vec::new();
        for (dyad, spec) in dyad_frames.iter().zip(&m.dyads) {
            let [crank_mu1, crank_mu2] = crank_parameters(&spec.proximal_link).map(|x| param(g, x));
            let lower = link_parameters(&spec.distal_link).map(|x| param(g, x));
            let r = g.constant(1.0 / dyad.distal);
            let zero = g.zero();
            dyads.push(DyadInertia {
                crank_mu1,
                crank_mu2,
                link: limb_inertia(g, r, lower, [zero; 3]),
                link_mu2: lower[2],
            });
        }
        InertialModel {
            m,
            k,
            frames,
            limb_frames,
            dyad_frames,
            bodies,
            limbs,
            dyads,
        }
    }

    /// The generalised forces of the bodies and limbs at the frame motions `motion`:
    /// inertial forces if `inertial`, else the static gravity forces (at rest, the base
    /// accelerated by −g).
    fn forces(&self, g: &mut Graph, motion: &[FrameMotion], inertial: bool) -> Vec<Id> {
        let frames = self.frames;
        let mut w = vec![Wrench::zero(g); frames.frames.len()];
        for body in &self.bodies {
            let f = frames.body_frame[body.body];
            w[f] = body.local.newton_euler(g, &motion[f]);
        }
        for (limb, p) in self.limb_frames.iter().zip(&self.limbs) {
            let e = limb.end_motion(g, frames, motion);
            let (n, r) = (limb.axis, limb.inverse_length);
            let (fa, fb) = if inertial {
                limb_inertial_forces(g, n, r, p, &e)
            } else {
                limb_gravity_forces(g, n, r, p, &e)
            };
            limb.apply(g, &mut w, Some(fa), Some(fb));
        }
        for (dyad, p) in self.dyad_frames.iter().zip(&self.dyads) {
            let e = dyad.motion(g, self.k, motion, !inertial);
            let force = dyad_force(g, dyad, p, &e, motion[0].acceleration, inertial);
            dyad.apply(g, frames, &mut w, force);
        }
        frames.backward(g, self.m.dof(), w)
    }

    /// M(q, π): the composite-rigid-body algorithm with the limbs and the dyads' far
    /// points, then each dyad's own terms.
    fn mass_matrix(&self, g: &mut Graph) -> Vec<Vec<Id>> {
        let (m, k, frames) = (self.m, self.k, self.frames);
        let (limb_frames, dyad_frames) = (self.limb_frames, self.dyad_frames);
        let (bodies, limbs, dyads) = (&self.bodies, &self.limbs, &self.dyads);
        let point_masses: Vec<_> = dyad_frames
            .iter()
            .zip(dyads)
            .filter(|(d, _)| d.to_body != 0)
            .map(|(d, p)| (d.anchor, dyad_point_mass(g, d, p)))
            .collect();
        let mut mass_matrix =
            mass_matrix(g, m, k, frames, bodies, limb_frames, limbs, &point_masses);
        for (dyad, p) in dyad_frames.iter().zip(dyads) {
            dyad_mass_matrix(g, frames, dyad, p, &mut mass_matrix);
        }
        mass_matrix
    }

    /// V(q, π) in the field of gravity `gravity`.
    fn potential_energy(&self, g: &mut Graph, gravity: Vec3) -> Id {
        let (m, k, dyad_frames) = (self.m, self.k, self.dyad_frames);
        let (bodies, limbs, dyads) = (&self.bodies, &self.limbs, &self.dyads);
        // V = −g·(Σ h_O + Σ_limbs (μ₀ˡ a + μ₀ᵘ b + (μ₁ˡ − μ₁ᵘ) n)), base frame.
        let mut weighted = [g.zero(); 3];
        for body in bodies {
            weighted = vec3_add(g, weighted, body.first_moment_world);
        }
        for (l, limb) in limbs.iter().enumerate() {
            let wa = vec3_scale(g, limb.mu0_lower, k.limb_from[l]);
            let wb = vec3_scale(g, limb.mu0_upper, k.limb_to[l]);
            let dmu = g.sub(limb.mu1_lower, limb.mu1_upper);
            let wn = vec3_scale(g, dmu, k.limb_axis[l]);
            let sum = vec3_add(g, wa, wb);
            let sum = vec3_add(g, sum, wn);
            weighted = vec3_add(g, weighted, sum);
        }
        // Dyads: (μ₁ᶜ/a)·r + m_c·B for the crank (its mass is not a parameter: B is fixed),
        // μ₀·C + μ₁·nₑ for the distal link.
        for (dyad, (p, spec)) in dyad_frames.iter().zip(dyads.iter().zip(&m.dyads)) {
            let scale = g.constant(1.0 / dyad.proximal);
            let c1 = g.mul(p.crank_mu1, scale);
            let crank = vec3_scale(g, c1, dyad.crank);
            let pivot = spec.from.point.map(|x| x * spec.proximal_link.mass);
            let pivot = vec3_const(g, pivot);
            let tip = dyad.tip(g);
            let wc = vec3_scale(g, p.link.mu0_lower, tip);
            let wn = vec3_scale(g, p.link.mu1_lower, dyad.link_axis);
            for v in [crank, pivot, wc, wn] {
                weighted = vec3_add(g, weighted, v);
            }
        }
        let gv = g.dot(&gravity, &weighted);
        g.neg(gv)
    }
}

/// T = ½·q̇ᵀ·M·q̇ of the mass matrix `mass_matrix` at the velocities `qd`.
fn kinetic_energy(g: &mut Graph, mass_matrix: &[Vec<Id>], qd: &[Id]) -> Id {
    let n = qd.len();
    let mut kinetic = g.zero();
    for i in 0..n {
        let row = g.dot(&mass_matrix[i], qd);
        let t = g.mul(qd[i], row);
        kinetic = g.add(kinetic, t);
    }
    let half = g.constant(0.5);
    g.mul(half, kinetic)
}

fn limb_inertia(g: &mut Graph, r: Id, lower: [Id; 3], upper: [Id; 3]) -> LimbInertia {
    let [mu0l, mu1l, mu2l] = lower;
    let [mu0u, mu1u, mu2u] = upper;
    let mu2 = g.add(mu2l, mu2u);
    let r2 = g.mul(r, r);
    let m2 = g.mul(mu2, r2);
    let tl = g.mul(mu1l, r);
    let tu = g.mul(mu1u, r);
    let rho_a = g.sub(m2, tl);
    let rho_b = g.sub(m2, tu);
    let kappa_a = g.sub(rho_a, tl);
    let kappa_b = g.sub(rho_b, tu);
    let kappa_ab = g.sub(tu, rho_a);
    let lambda_a = g.add(mu0l, kappa_a);
    let lambda_b = g.add(mu0u, kappa_b);
    let two_r = g.scale(2.0, r);
    let velocity_a = g.mul(rho_a, two_r);
    let velocity_b = g.mul(rho_b, two_r);
    LimbInertia {
        mu0_lower: mu0l,
        mu1_lower: mu1l,
        mu0_upper: mu0u,
        mu1_upper: mu1u,
        kappa_a,
        kappa_b,
        kappa_ab,
        lambda_a,
        lambda_b,
        velocity_a,
        velocity_b,
    }
}

/// The inertial forces (F_a, F_b) the limb with the unit axis `n` and the inverse length
/// `r` needs at its ends moving with `e` (see the module doc), in the axes of `n` and `e`.
fn limb_inertial_forces(
    g: &mut Graph,
    n: Vec3,
    r: Id,
    p: &LimbInertia,
    e: &EndMotion,
) -> (Vec3, Vec3) {
    let (add, bdd) = (e.from_acceleration, e.to_acceleration);
    let dd = vec3_sub(g, e.to_velocity, e.from_velocity);
    let ldot = g.dot(&n, &dd);
    let dd2 = g.dot(&dd, &dd);
    let ldot2 = g.mul(ldot, ldot);
    let spin = {
        let r2 = g.mul(r, r);
        let diff = g.sub(dd2, ldot2);
        g.mul(r2, diff)
    };
    let na = g.dot(&n, &add);
    let nb = g.dot(&n, &bdd);
    let ca = g.mul(p.velocity_a, ldot);
    let cb = g.mul(p.velocity_b, ldot);
    let cross_a = g.mul(p.kappa_ab, na);
    let cross_b = g.mul(p.kappa_ab, nb);
    // F_a = λ_a·ä + κ_ab·b̈ + c_a·ḋ − (κ_a·n·ä + κ_ab·n·b̈ + μ₁ˡ|ṅ|² + c_a·L̇)·n
    let fa = {
        let t1 = g.mul(p.kappa_a, na);
        let t2 = g.mul(p.mu1_lower, spin);
        let t3 = g.mul(ca, ldot);
        let s = g.add(t1, cross_b);
        let s = g.add(s, t2);
        let sigma = g.add(s, t3);
        let f1 = vec3_scale(g, p.lambda_a, add);
        let f2 = vec3_scale(g, p.kappa_ab, bdd);
        let f3 = vec3_scale(g, ca, dd);
        let f4 = vec3_scale(g, sigma, n);
        let f = vec3_add(g, f1, f2);
        let f = vec3_add(g, f, f3);
        vec3_sub(g, f, f4)
    };
    // F_b = λ_b·b̈ + κ_ab·ä − c_b·ḋ − (κ_b·n·b̈ + κ_ab·n·ä − μ₁ᵘ|ṅ|² − c_b·L̇)·n
    let fb = {
        let t1 = g.mul(p.kappa_b, nb);
        let t2 = g.mul(p.mu1_upper, spin);
        let t3 = g.mul(cb, ldot);
        let s = g.add(t1, cross_a);
        let s = g.sub(s, t2);
        let sigma = g.sub(s, t3);
        let f1 = vec3_scale(g, p.lambda_b, bdd);
        let f2 = vec3_scale(g, p.kappa_ab, add);
        let f3 = vec3_scale(g, cb, dd);
        let f4 = vec3_scale(g, sigma, n);
        let f = vec3_add(g, f1, f2);
        let f = vec3_sub(g, f, f3);
        vec3_sub(g, f, f4)
    };
    (fa, fb)
}

/// The static gravity forces (F_a, F_b) of a limb, from the gradients of V in its ends: with
/// γ = (μ₁ˡ − μ₁ᵘ)/L and ℓ = −g (the ends' accelerations at rest with the base accelerated
/// by −g, in the `to` body's axes), F_a = (μ₀ˡ − γ)·ℓ + γ·(n·ℓ)·n and
/// F_b = (μ₀ᵘ + γ)·ℓ − γ·(n·ℓ)·n.
fn limb_gravity_forces(
    g: &mut Graph,
    n: Vec3,
    r: Id,
    p: &LimbInertia,
    e: &EndMotion,
) -> (Vec3, Vec3) {
    let dmu = g.sub(p.mu1_lower, p.mu1_upper);
    let gamma = g.mul(dmu, r);
    let mut end_force = |lift: Vec3, mu0: Id, lower: bool| {
        let nl = g.dot(&n, &lift);
        let along = g.mul(gamma, nl);
        let gn = vec3_scale(g, along, n);
        if lower {
            let c = g.sub(mu0, gamma);
            let cl = vec3_scale(g, c, lift);
            vec3_add(g, cl, gn)
        } else {
            let c = g.add(mu0, gamma);
            let cl = vec3_scale(g, c, lift);
            vec3_sub(g, cl, gn)
        }
    };
    let fa = end_force(e.from_acceleration, p.mu0_lower, true);
    let fb = end_force(e.to_acceleration, p.mu0_upper, false);
    (fa, fb)
}

/// The mass matrix: the composite-rigid-body algorithm over the frames, each limb end x
/// adding a point mass λ_x at its constant point in its body's frame (and each of
/// `point_masses`, ((frame, point), mass), its own), plus the limb terms
/// −κ_a·j_a·j_aᵀ − κ_b·j_b·j_bᵀ − κ_ab·(j_a·j_bᵀ + j_b·j_aᵀ) + κ_ab·(J_aᵀ·J_b + J_bᵀ·J_a).
#[allow(clippy::too_many_arguments)]
fn mass_matrix(
    g: &mut Graph,
    m: &Mechanism,
    k: &SymbolicKinematics,
    frames: &Frames,
    bodies: &[Body],
    limb_frames: &[LimbFrame],
    limbs: &[LimbInertia],
    point_masses: &[((usize, [f64; 3]), Id)],
) -> Vec<Vec<Id>> {
    let n = m.dof();
    let zero = g.zero();
    let mut inertia = vec![Inertia::zero(g); frames.frames.len()];
    for body in bodies {
        let f = frames.body_frame[body.body];
        inertia[f] = Inertia::add(g, &inertia[f], &body.local);
    }
    for (l, limb) in limbs.iter().enumerate() {
        let (from, to) = (&m.limbs[l].from, &m.limbs[l].to);
        for (end, lambda) in [(from, limb.lambda_a), (to, limb.lambda_b)] {
            if end.body == 0 {
                continue;
            }
            let f = frames.body_frame[end.body];
            let point = Inertia::point(g, lambda, end.point);
            inertia[f] = Inertia::add(g, &inertia[f], &point);
        }
    }
    for &((f, point), lambda) in point_masses {
        let point = Inertia::point(g, lambda, point);
        inertia[f] = Inertia::add(g, &inertia[f], &point);
    }
    let mut mm = frames.composite_mass_matrix(g, n, inertia);

    for (l, (lf, limb)) in limb_frames.iter().zip(limbs).enumerate() {
        let (ja, jb) = lf.projections(g, frames, n);
        let wb: Vec<Id> = jb.iter().map(|&x| g.mul(limb.kappa_b, x)).collect();
        let mut update: Vec<Vec<Id>> = vec![vec![zero; n]; n];
        for i in 0..n {
            for c in 0..=i {
                let t = g.mul(jb[i], wb[c]);
                update[i][c] = g.neg(t);
            }
        }
        if lf.relative.is_some() {
            let wa: Vec<Id> = ja.iter().map(|&x| g.mul(limb.kappa_a, x)).collect();
            let xa: Vec<Id> = ja.iter().map(|&x| g.mul(limb.kappa_ab, x)).collect();
            let va = k.point_jacobian(g, lf.from_body, k.limb_from[l]);
            let vb = k.point_jacobian(g, lf.to_body, k.limb_to[l]);
            for i in 0..n {
                for c in 0..=i {
                    // −κ_a·j_a·j_aᵀ − κ_ab·(j_a·j_bᵀ + j_b·j_aᵀ) + κ_ab·(J_aᵀJ_b + J_bᵀJ_a)
                    let t1 = g.mul(ja[i], wa[c]);
                    let t2 = g.mul(xa[i], jb[c]);
                    let t3 = g.mul(jb[i], xa[c]);
                    let ab = g.dot(&va[i], &vb[c]);
                    let ba = g.dot(&vb[i], &va[c]);
                    let cross = g.add(ab, ba);
                    let t4 = g.mul(limb.kappa_ab, cross);
                    let s = g.add(t1, t2);
                    let s = g.add(s, t3);
                    let s = g.sub(t4, s);
                    update[i][c] = g.add(update[i][c], s);
                }
            }
        }
        for i in 0..n {
            for c in 0..=i {
                mm[i][c] = g.add(mm[i][c], update[i][c]);
            }
        }
    }
    for i in 0..n {
        for c in (i + 1)..n {
            mm[i][c] = mm[c][i];
        }
    }
    mm
}

/// The force a dyad needs at P (base frame, see [`super::dyads`]): F_P + (τ_c + t·F_C)·f,
/// with the distal link's inertial (or, if not `inertial`, static) forces F_C, F_P and the
/// crank's torque τ_c = μ₂·θ̈ + (μ₁/a)·t·ℓ, ℓ the base's acceleration `base`.
fn dyad_force(
    g: &mut Graph,
    dyad: &DyadFrame,
    p: &DyadInertia,
    e: &DyadMotion,
    base: Vec3,
    inertial: bool,
) -> Vec3 {
    let ends = EndMotion {
        from_velocity: e.tip_velocity,
        from_acceleration: e.tip_acceleration,
        to_velocity: e.far_velocity,
        to_acceleration: e.far_acceleration,
    };
    let r = g.constant(1.0 / dyad.distal);
    let (fc, fp) = if inertial {
        limb_inertial_forces(g, dyad.link_axis, r, &p.link, &ends)
    } else {
        limb_gravity_forces(g, dyad.link_axis, r, &p.link, &ends)
    };
    let spin = g.mul(p.crank_mu2, e.acceleration);
    let lift = g.dot(&dyad.tangent, &base);
    let scale = g.constant(1.0 / dyad.proximal);
    let c1 = g.mul(p.crank_mu1, scale);
    let weight = g.mul(c1, lift);
    let tip = g.dot(&dyad.tangent, &fc);
    let torque = g.add(spin, weight);
    let torque = g.add(torque, tip);
    let along = vec3_scale(g, torque, dyad.rate_force);
    vec3_add(g, fp, along)
}

/// κ_b = μ₂r² of a dyad's distal link: the point mass at P in M.
fn dyad_point_mass(g: &mut Graph, dyad: &DyadFrame, p: &DyadInertia) -> Id {
    let r2 = g.constant(1.0 / (dyad.distal * dyad.distal));
    g.mul(p.link_mu2, r2)
}

/// Adds a dyad's rank-one share of M (see [`super::dyads`]) to `mm` (full, symmetric): the
/// terms of J_θ, j_n and j_t (its point mass at P is in the composite-rigid-body pass).
fn dyad_mass_matrix(
    g: &mut Graph,
    frames: &Frames,
    dyad: &DyadFrame,
    p: &DyadInertia,
    mm: &mut [Vec<Id>],
) {
    let n = mm.len();
    let a = dyad.proximal;
    let kappa_b = dyad_point_mass(g, dyad, p);
    let jtheta = dyad.project(g, frames, n, dyad.rate_force);
    let jn = dyad.project(g, frames, n, dyad.link_axis);
    let nt = g.dot(&dyad.link_axis, &dyad.tangent);
    let along = vec3_scale(g, nt, dyad.link_axis);
    let perp = vec3_sub(g, dyad.tangent, along);
    let jt = dyad.project(g, frames, n, perp);
    // c_θθ = μ₂ᶜ + μ₀a² + κ_a·(a² − (nₑ·t)²)
    let c_tt = {
        let m0 = g.scale(a * a, p.link.mu0_lower);
        let nt2 = g.mul(nt, nt);
        let a2 = g.constant(a * a);
        let off = g.sub(a2, nt2);
        let ka = g.mul(p.link.kappa_a, off);
        let s = g.add(p.crank_mu2, m0);
        g.add(s, ka)
    };
    let wt: Vec<Id> = jtheta.iter().map(|&x| g.mul(c_tt, x)).collect();
    let wn: Vec<Id> = jn.iter().map(|&x| g.mul(kappa_b, x)).collect();
    let xt: Vec<Id> = jtheta.iter().map(|&x| g.mul(p.link.kappa_ab, x)).collect();
    for i in 0..n {
        for c in 0..=i {
            let t1 = g.mul(jtheta[i], wt[c]);
            let t2 = g.mul(jn[i], wn[c]);
            let t3 = g.mul(xt[i], jt[c]);
            let t4 = g.mul(jt[i], xt[c]);
            let s = g.sub(t1, t2);
            let s = g.add(s, t3);
            let s = g.add(s, t4);
            mm[i][c] = g.add(mm[i][c], s);
            if c != i {
                mm[c][i] = mm[i][c];
            }
        }
    }
}
