//! The inertial parameter vector π: what each parameter is, which are kernel inputs (those
//! not zero in the spec), and the parameters of a rigid body, a limb link and a dyad's
//! crank from their mass properties. The dynamics ([`super::dynamics`]) is linear in π.

use parakin_model::{CrankLink, LimbLink, Mechanism, RigidInertia};

/// What an inertial parameter is, for documentation and for scaling at run time.
#[derive(Debug, Clone, PartialEq)]
pub struct Parameter {
    /// Name, e.g. `A.mass`, `A.h_x`, `A.i_xy`, `l3.lower.mu1`.
    pub name: String,
    /// Its value from the spec.
    pub nominal: f64,
}

/// The inertial parameter vector π: the entries of [`all_parameters`] that are not zero in
/// the spec (see [`is_free`]), in the same order.
pub fn parameters(m: &Mechanism) -> Vec<Parameter> {
    all_parameters(m)
        .into_iter()
        .filter(|p| is_free(p.nominal))
        .collect()
}

/// Whether a parameter with this spec value is an input of the kernels. One that is zero in
/// the spec — a first moment of a centre of mass on a body axis, a product of inertia of
/// axes that are principal, the axial inertia of a rod — is structure, not data: the
/// derivation uses the constant 0, and every term it multiplies folds away (for the
/// reference robot 21 of the 40 body parameters, 11 % of the forward-dynamics kernel's
/// operations). Scaling masses and adding point masses at body origins, what the plant's
/// parameter helpers do, keep every such zero. To vary one, give it a non-zero value in the
/// spec.
pub fn is_free(nominal: f64) -> bool {
    nominal != 0.0
}

/// Every inertial parameter of the spec, zero or not: 10 per moving body (m, h = m·c, and
/// the inertia tensor I about the body origin in body axes: xx, yy, zz, xy, xz, yz), 3 per
/// limb link (μ₀, μ₁, μ₂), in body order then limb order (lower link, then upper), then per
/// dyad 2 of its crank (μ₁, μ₂, [`crank_parameters`]) and 3 of its distal link.
pub fn all_parameters(m: &Mechanism) -> Vec<Parameter> {
    let mut out = Vec::new();
    for body in &m.bodies {
        if let Some(inertia) = &body.inertia {
            let names = [
                "mass", "h_x", "h_y", "h_z", "i_xx", "i_yy", "i_zz", "i_xy", "i_xz", "i_yz",
            ];
            for (n, v) in names.iter().zip(body_parameters(inertia)) {
                out.push(Parameter {
                    name: format!("{}.{n}", body.name),
                    nominal: v,
                });
            }
        }
    }
    for limb in &m.limbs {
        for (which, link) in [("lower", &limb.lower_link), ("upper", &limb.upper_link)] {
            for (n, v) in ["mu0", "mu1", "mu2"].iter().zip(link_parameters(link)) {
                out.push(Parameter {
                    name: format!("{}.{which}.{n}", limb.name),
                    nominal: v,
                });
            }
        }
    }
    for dyad in &m.dyads {
        for (n, v) in ["mu1", "mu2"]
            .iter()
            .zip(crank_parameters(&dyad.proximal_link))
        {
            out.push(Parameter {
                name: format!("{}.proximal.{n}", dyad.name),
                nominal: v,
            });
        }
        for (n, v) in ["mu0", "mu1", "mu2"]
            .iter()
            .zip(link_parameters(&dyad.distal_link))
        {
            out.push(Parameter {
                name: format!("{}.distal.{n}", dyad.name),
                nominal: v,
            });
        }
    }
    out
}

/// (μ₁, μ₂) = (m·d, I + m·d²) of a dyad's crank: its first moment and its inertia about the
/// pivot, all the dynamics of a link turning about a fixed axis.
pub fn crank_parameters(c: &CrankLink) -> [f64; 2] {
    [
        c.mass * c.com_distance,
        c.inertia + c.mass * c.com_distance * c.com_distance,
    ]
}

/// (m, h, I) of a rigid body: h = m·c and the inertia tensor about the body origin
/// I = I_c + m·(|c|²·1 − c·cᵀ) (entries of the tensor: i_xy = −∫ρ·x·y dV), in the order
/// m, h_x, h_y, h_z, I_xx, I_yy, I_zz, I_xy, I_xz, I_yz. Linear in the mass at fixed
/// geometry.
pub fn body_parameters(b: &RigidInertia) -> [f64; 10] {
    let c = b.com;
    let i = b.inertia_com;
    let cc = c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
    let inertia = |r: usize, s: usize| {
        let delta = if r == s { cc } else { 0.0 };
        i[r][s] + b.mass * (delta - c[r] * c[s])
    };
    [
        b.mass,
        b.mass * c[0],
        b.mass * c[1],
        b.mass * c[2],
        inertia(0, 0),
        inertia(1, 1),
        inertia(2, 2),
        inertia(0, 1),
        inertia(0, 2),
        inertia(1, 2),
    ]
}

/// (μ₀, μ₁, μ₂) = (m, m·d, I⊥ + m·d²) of a limb link.
pub fn link_parameters(l: &LimbLink) -> [f64; 3] {
    [
        l.mass,
        l.mass * l.com_distance,
        l.inertia_perpendicular + l.mass * l.com_distance * l.com_distance,
    ]
}
