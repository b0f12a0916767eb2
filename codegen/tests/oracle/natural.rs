//! The test oracle: parakin's first derivation of the dynamics (kept verbatim but for the
//! imports and its type's name, [`NaturalDynamics`]), independent of the recursive one it
//! checks — Lagrange's equations in natural coordinates, every term by symbolic
//! differentiation.
//!
//! The rigid-body dynamics in the tree coordinates, by Lagrange's equations in natural
//! coordinates.
//!
//! Every inertial element of the mechanism has a kinetic energy that is a *constant*
//! quadratic form in the velocity of some world-frame coordinates y(q):
//!
//! * a rigid body, with y = (p, R) (its origin and the nine entries of its rotation):
//!   T = ½·m·|ṗ|² + ṗᵀ·Ṙ·h + ½·tr(Ṙ·Σ·Ṙᵀ), where h = m·c is the first and
//!   Σ = ∫ρ·x·xᵀ dV the second moment of mass about the body origin, in body axes;
//! * a spin-free axisymmetric limb link attached at point a of a limb with unit axis n,
//!   its centre of mass at distance d along ±n, with y = (a, n):
//!   T = ½·μ₀·|ȧ|² ± μ₁·ȧ·ṅ + ½·μ₂·|ṅ|², μ₀ = m, μ₁ = m·d, μ₂ = I⊥ + m·d²
//!   (exact because the link's angular velocity is n × ṅ, |ω| = |ṅ|).
//!
//! For T = ½·ẏᵀ·Λ·ẏ with constant Λ, Lagrange's equations give the generalised inertial
//! force Jᵀ·Λ·ÿ with J = ∂y/∂q and ÿ = J·q̈ + J̇·q̇ (the ∂T/∂q term cancels against J̇ᵀ·Λ·ẏ
//! by the symmetry of second derivatives). Hence
//!
//!   M = Σ Jᵀ·Λ·J,   c = C(q, q̇)·q̇ = Σ Jᵀ·Λ·(J̇·q̇),   G = ∂V/∂q,
//!
//! with V = −gᵀ·(m·p + R·h) for a body and −gᵀ·(μ₀·a ± μ₁·n) for a link. All of it is linear
//! in the inertial parameters π, which are kernel inputs: the plant and the controller can
//! run the same kernels with different masses.
// Index loops mirror the matrix equations they implement (as in the crate itself).
#![allow(clippy::needless_range_loop)]

use parakin_codegen::derive::SymbolicKinematics;
use parakin_codegen::derive::dyads::DyadFrame;
use parakin_codegen::derive::frames::Frames;
use parakin_codegen::symbolic::linalg::{Vec3, vec3_const};
use parakin_codegen::symbolic::{Differentiator, Graph, Id, Input, Var};
use parakin_model::Mechanism;

/// The symbolic dynamics.
#[derive(Debug, Clone)]
pub struct NaturalDynamics {
    /// M(q, π), row-major n×n.
    pub mass_matrix: Vec<Vec<Id>>,
    /// c(q, q̇, π) = C·q̇.
    pub coriolis: Vec<Id>,
    /// G(q, π).
    pub gravity: Vec<Id>,
    /// τ = M·q̈ + c + G, computed directly from ÿ (cheaper than forming M·q̈).
    pub inverse_dynamics: Vec<Id>,
    /// V(q, π).
    pub potential_energy: Id,
    /// T(q, q̇, π) = ½·q̇ᵀ·M·q̇.
    pub kinetic_energy: Id,
}

/// One inertial element: coordinates y (in groups of three), their Jacobian and bias
/// acceleration, and the constant metric Λ as blocks `lambda[a][b]` between 3-groups
/// a and b, each a symbolic scalar times the 3×3 identity, or a 3×3 symbolic matrix for the
/// rotation columns of a body.
struct Element {
    /// Jacobian of each 3-group, per coordinate: `jac[group][k]`.
    jac: Vec<Vec<Vec3>>,
    /// Bias acceleration J̇·q̇ of each 3-group.
    bias: Vec<Vec3>,
    /// Metric blocks.
    metric: Vec<Vec<Block>>,
}

#[derive(Clone, Copy)]
enum Block {
    Zero,
    /// λ·I₃
    Scalar(Id),
}

/// Jacobian and bias acceleration of a symbolic 3-vector y(q): ∂y/∂qₖ and
/// Σₖ ∂(J·q̇)/∂qₖ·q̇ₖ.
fn jacobian_and_bias(
    g: &mut Graph,
    diffs: &mut [Differentiator],
    qd: &[Id],
    y: Vec3,
) -> (Vec<Vec3>, Vec3) {
    let jac: Vec<Vec3> = diffs
        .iter_mut()
        .map(|d| [0, 1, 2].map(|i| d.derivative(g, y[i])))
        .collect();
    let mut velocity = [g.zero(); 3];
    for (col, &rate) in jac.iter().zip(qd) {
        for i in 0..3 {
            let t = g.mul(col[i], rate);
            velocity[i] = g.add(velocity[i], t);
        }
    }
    let mut bias = [g.zero(); 3];
    for (d, &rate) in diffs.iter_mut().zip(qd) {
        for i in 0..3 {
            let partial = d.derivative(g, velocity[i]);
            let t = g.mul(partial, rate);
            bias[i] = g.add(bias[i], t);
        }
    }
    (jac, bias)
}

impl NaturalDynamics {
    /// Derives the dynamics of `m` from its kinematics `k`.
    pub fn new(g: &mut Graph, m: &Mechanism, k: &SymbolicKinematics) -> Self {
        let n = m.dof();
        let mut diffs: Vec<Differentiator> = (0..n)
            .map(|i| {
                Differentiator::new(Var {
                    input: Input::Q,
                    index: i as u16,
                })
            })
            .collect();
        let qdd: Vec<Id> = (0..n).map(|i| g.var(Input::Qdd, i)).collect();
        let gravity = vec3_const(g, m.gravity);
        let mut param_index = 0usize;
        let mut next_param = |g: &mut Graph| {
            let id = g.var(Input::Param, param_index);
            param_index += 1;
            id
        };

        let mut elements = Vec::new();
        let mut potential = g.zero();

        for (b, body) in m.bodies.iter().enumerate() {
            if body.inertia.is_none() {
                continue;
            }
            let mass = next_param(g);
            let h: Vec3 = [next_param(g), next_param(g), next_param(g)];
            let s: Vec<Id> = (0..6).map(|_| next_param(g)).collect();
            let sigma = [[s[0], s[3], s[4]], [s[3], s[1], s[5]], [s[4], s[5], s[2]]];
            // y = (p, R·e_x, R·e_y, R·e_z): the origin and the three columns of R.
            let r = k.rotation[b];
            let mut groups = vec![k.origin[b]];
            for col in 0..3 {
                groups.push([r[0][col], r[1][col], r[2][col]]);
            }
            let mut jac = Vec::new();
            let mut bias = Vec::new();
            for y in &groups {
                let (j, a) = jacobian_and_bias(g, &mut diffs, &k.qd, *y);
                jac.push(j);
                bias.push(a);
            }
            // T = ½m|ṗ|² + ṗ·Σ_c h_c·ṙ_c + ½ Σ_cd Σ_cd ṙ_c·ṙ_d, with ṙ_c the rate of column c.
            let mut metric = vec![vec![Block::Zero; 4]; 4];
            metric[0][0] = Block::Scalar(mass);
            for c in 0..3 {
                metric[0][c + 1] = Block::Scalar(h[c]);
                metric[c + 1][0] = Block::Scalar(h[c]);
                for d in 0..3 {
                    metric[c + 1][d + 1] = Block::Scalar(sigma[c][d]);
                }
            }
            elements.push(Element { jac, bias, metric });
            // V = −g·(m·p + R·h)
            let mut weighted = [g.zero(); 3];
            for i in 0..3 {
                weighted[i] = g.mul(mass, k.origin[b][i]);
                for c in 0..3 {
                    let t = g.mul(r[i][c], h[c]);
                    weighted[i] = g.add(weighted[i], t);
                }
            }
            let gv = g.dot(&gravity, &weighted);
            potential = g.sub(potential, gv);
        }

        for (l, _) in m.limbs.iter().enumerate() {
            let axis = k.limb_axis[l];
            let (jn, an) = jacobian_and_bias(g, &mut diffs, &k.qd, axis);
            for (end, sign) in [(k.limb_from[l], 1.0), (k.limb_to[l], -1.0)] {
                let mu0 = next_param(g);
                let mu1 = next_param(g);
                let mu2 = next_param(g);
                let (je, ae) = jacobian_and_bias(g, &mut diffs, &k.qd, end);
                let cross = if sign > 0.0 { mu1 } else { g.neg(mu1) };
                let metric = vec![
                    vec![Block::Scalar(mu0), Block::Scalar(cross)],
                    vec![Block::Scalar(cross), Block::Scalar(mu2)],
                ];
                elements.push(Element {
                    jac: vec![je, jn.clone()],
                    bias: vec![ae, an],
                    metric,
                });
                // V = −g·(μ₀·a ± μ₁·n)
                let mut weighted = [g.zero(); 3];
                for i in 0..3 {
                    let a = g.mul(mu0, end[i]);
                    let b = g.mul(cross, axis[i]);
                    weighted[i] = g.add(a, b);
                }
                let gv = g.dot(&gravity, &weighted);
                potential = g.sub(potential, gv);
            }
        }

        // Dyads (an addition to the first derivation): the crank with y = r, the crank
        // vector, T = ½·(μ₂/a²)·|ṙ|² (|ṙ| = a·|θ̇|), V = −g·((μ₁/a)·r + m·B); the distal link as
        // a lower limb link with y = (C, nₑ), C = B + r, nₑ = (P − C)/b. r(q) is the closed
        // form of the crank angle; everything else is differentiated here.
        let frames = Frames::new(g, m, &k.q);
        for (dyad, spec) in DyadFrame::all(g, m, k, &frames).iter().zip(&m.dyads) {
            let a = spec.proximal;
            let mu1 = next_param(g);
            let mu2 = next_param(g);
            let (jr, ar) = jacobian_and_bias(g, &mut diffs, &k.qd, dyad.crank);
            let spin = g.scale(1.0 / (a * a), mu2);
            elements.push(Element {
                jac: vec![jr],
                bias: vec![ar],
                metric: vec![vec![Block::Scalar(spin)]],
            });
            let first = g.scale(1.0 / a, mu1);
            let pivot = vec3_const(g, spec.from.point.map(|x| x * spec.proximal_link.mass));
            let mut weighted = pivot;
            for i in 0..3 {
                let t = g.mul(first, dyad.crank[i]);
                weighted[i] = g.add(weighted[i], t);
            }
            let gv = g.dot(&gravity, &weighted);
            potential = g.sub(potential, gv);

            let mu0 = next_param(g);
            let mu1 = next_param(g);
            let mu2 = next_param(g);
            let tip = dyad.tip(g);
            let (jc, ac) = jacobian_and_bias(g, &mut diffs, &k.qd, tip);
            let (jn, an) = jacobian_and_bias(g, &mut diffs, &k.qd, dyad.link_axis);
            elements.push(Element {
                jac: vec![jc, jn],
                bias: vec![ac, an],
                metric: vec![
                    vec![Block::Scalar(mu0), Block::Scalar(mu1)],
                    vec![Block::Scalar(mu1), Block::Scalar(mu2)],
                ],
            });
            let mut weighted = [g.zero(); 3];
            for i in 0..3 {
                let x = g.mul(mu0, tip[i]);
                let y = g.mul(mu1, dyad.link_axis[i]);
                weighted[i] = g.add(x, y);
            }
            let gv = g.dot(&gravity, &weighted);
            potential = g.sub(potential, gv);
        }

        let mut mass_matrix = vec![vec![g.zero(); n]; n];
        let mut coriolis = vec![g.zero(); n];
        let mut inverse_dynamics = vec![g.zero(); n];
        for e in &elements {
            let groups = e.jac.len();
            // Λ·J per coordinate j and group a: Σ_b Λ_ab·J_b,j ; Λ·bias; Λ·ÿ.
            let apply = |g: &mut Graph, vectors: &[Vec3]| -> Vec<Vec3> {
                (0..groups)
                    .map(|a| {
                        let mut acc = [g.zero(); 3];
                        for (bgrp, v) in vectors.iter().enumerate() {
                            if let Block::Scalar(lambda) = e.metric[a][bgrp] {
                                for i in 0..3 {
                                    let t = g.mul(lambda, v[i]);
                                    acc[i] = g.add(acc[i], t);
                                }
                            }
                        }
                        acc
                    })
                    .collect()
            };
            let lambda_bias = apply(g, &e.bias);
            // ÿ = J·q̈ + bias
            let accel: Vec<Vec3> = (0..groups)
                .map(|a| {
                    let mut acc = e.bias[a];
                    for (j, &rate) in qdd.iter().enumerate() {
                        for i in 0..3 {
                            let t = g.mul(e.jac[a][j][i], rate);
                            acc[i] = g.add(acc[i], t);
                        }
                    }
                    acc
                })
                .collect();
            let lambda_accel = apply(g, &accel);
            for j in 0..n {
                let column: Vec<Vec3> = (0..groups).map(|a| e.jac[a][j]).collect();
                let lambda_col = apply(g, &column);
                for i in j..n {
                    let mut acc = g.zero();
                    for a in 0..groups {
                        let d = g.dot(&e.jac[a][i], &lambda_col[a]);
                        acc = g.add(acc, d);
                    }
                    mass_matrix[i][j] = g.add(mass_matrix[i][j], acc);
                }
            }
            for i in 0..n {
                for a in 0..groups {
                    let d = g.dot(&e.jac[a][i], &lambda_bias[a]);
                    coriolis[i] = g.add(coriolis[i], d);
                    let t = g.dot(&e.jac[a][i], &lambda_accel[a]);
                    inverse_dynamics[i] = g.add(inverse_dynamics[i], t);
                }
            }
        }
        for i in 0..n {
            for j in (i + 1)..n {
                mass_matrix[i][j] = mass_matrix[j][i];
            }
        }
        let gravity_forces: Vec<Id> = diffs
            .iter_mut()
            .map(|d| d.derivative(g, potential))
            .collect();
        for i in 0..n {
            inverse_dynamics[i] = g.add(inverse_dynamics[i], gravity_forces[i]);
        }
        let mut kinetic = g.zero();
        for i in 0..n {
            let row = g.dot(&mass_matrix[i], &k.qd);
            let t = g.mul(k.qd[i], row);
            kinetic = g.add(kinetic, t);
        }
        let half = g.constant(0.5);
        let kinetic_energy = g.mul(half, kinetic);
        Self {
            mass_matrix,
            coriolis,
            gravity: gravity_forces,
            inverse_dynamics,
            potential_energy: potential,
            kinetic_energy,
        }
    }
}
