//! A numeric Lagrangian of any generated mechanism, written only for the tests and
//! independent of the generated dynamics: it uses the generated *poses* (`body_pose`,
//! `limb_pose`, which the kinematics tests check against hand-written formulas, and
//! `dyad_pose`, whose crank tip the dyad tests check against the constraint) and the
//! inertial data of the spec's `parakin_model::Mechanism` in their physical form (mass, centre of mass, inertia at the
//! centre of mass; limb link mass, CoM distance, I⊥; a dyad's crank mass, CoM distance
//! and inertia about its axis, its distal link like a limb link) — not the generated π.
//!
//! A dyad's crank turns about its fixed axis n through B: its CoM is B + d·(C − B)/a and its
//! angular velocity per unit q̇ₖ is n·(n·(r × ∂r/∂qₖ))/a², r = C − B; its distal link is a
//! spin-free link from C (CoM at C + d·nₑ, nₑ = (P − C)/|P − C|).
//!
//! Velocities come from finite differences of the poses: for each coordinate k, the CoM
//! velocity per unit q̇ₖ is ∂c/∂qₖ and the angular velocity per unit q̇ₖ is vee(∂R/∂qₖ·Rᵀ)
//! (bodies) or n × ∂n/∂qₖ (spin-free limb links), all by five-point differences. T is
//! quadratic in q̇, T = ½·q̇ᵀ·M_num(q)·q̇ with
//!
//!   M_num = Σ_bodies m·J_cᵀ·J_c + J_ωᵀ·(R·I_c·Rᵀ)·J_ω + Σ_links m·J_cᵀ·J_c + I⊥·J_ωᵀ·J_ω,
//!
//! so ∂L/∂q̇ = M_num·q̇ exactly and Lagrange's equations read
//!
//!   τ = M_num·q̈ + (d/dt M_num)·q̇ − ½·∂(q̇ᵀ·M_num·q̇)/∂q + ∂V/∂q,
//!
//! whose q-derivatives are again five-point differences (of M_num and V).
//!
//! [`NumericLagrangian::kinetic`] does not go through M_num: it sums ½·m·v·v + ½·ωᵀ·I·ω
//! over the elements with their velocities along q̇ itself (one five-point difference of
//! each pose along q(t) = q + t·q̇), so that the generated T can be held against it.

use crate::five_point;
use nalgebra::{Matrix3, SMatrix, SVector, Vector3};
use parakin_kernel::Mechanism as Kernels;
use parakin_model::Mechanism;

/// The unit vector e_k of N coordinates.
fn unit<const N: usize>(k: usize) -> SVector<f64, N> {
    SVector::from_fn(|i, _| if i == k { 1.0 } else { 0.0 })
}

/// Step of the inner differences (velocities from poses), in q units. Five-point: truncation
/// ≈ h⁴/30·|pose⁽⁵⁾| ≈ 3e-14, rounding ≈ 1.5·ε·0.6 m/h ≈ 2e-13.
pub const INNER_STEP: f64 = 1e-3;
/// Step of the outer differences (of M_num and V).
pub const OUTER_STEP: f64 = 1e-3;

enum Element {
    Body {
        index: usize,
        mass: f64,
        com: Vector3<f64>,
        inertia: Matrix3<f64>,
    },
    Link {
        limb: usize,
        /// Lower link (at `from`, CoM at from + d·n) or upper (at `to`, CoM at to − d·n).
        lower: bool,
        mass: f64,
        distance: f64,
        inertia: f64,
    },
    Crank {
        dyad: usize,
        axis: Vector3<f64>,
        length: f64,
        mass: f64,
        distance: f64,
        inertia: f64,
    },
    Distal {
        dyad: usize,
        mass: f64,
        distance: f64,
        inertia: f64,
    },
}

/// The numeric Lagrangian of the generated mechanism `K` (its poses) with the inertial
/// data of its spec.
pub struct NumericLagrangian<K, const N: usize, const A: usize, const P: usize> {
    elements: Vec<Element>,
    gravity: Vector3<f64>,
    kernels: core::marker::PhantomData<K>,
}

impl<K: Kernels<N, A, P>, const N: usize, const A: usize, const P: usize>
    NumericLagrangian<K, N, A, P>
{
    /// From the inertial data of `m` (the spec `K` was generated from); bodies and limbs
    /// are matched to the generated ones by name.
    pub fn new(m: &Mechanism) -> Self {
        let body_index = |name: &str| {
            K::BODY_NAMES
                .iter()
                .position(|b| *b == name)
                .unwrap_or_else(|| panic!("no body `{name}` in {}", K::NAME))
        };
        let limb_index = |name: &str| {
            K::LIMB_NAMES
                .iter()
                .position(|l| *l == name)
                .unwrap_or_else(|| panic!("no limb `{name}` in {}", K::NAME))
        };
        let mut elements = Vec::new();
        for body in &m.bodies {
            if let Some(i) = &body.inertia {
                elements.push(Element::Body {
                    index: body_index(&body.name),
                    mass: i.mass,
                    com: Vector3::from(i.com),
                    inertia: Matrix3::from_fn(|r, c| i.inertia_com[r][c]),
                });
            }
        }
        for limb in &m.limbs {
            for (lower, link) in [(true, &limb.lower_link), (false, &limb.upper_link)] {
                elements.push(Element::Link {
                    limb: limb_index(&limb.name),
                    lower,
                    mass: link.mass,
                    distance: link.com_distance,
                    inertia: link.inertia_perpendicular,
                });
            }
        }
        let dyad_index = |name: &str| {
            K::DYAD_NAMES
                .iter()
                .position(|l| *l == name)
                .unwrap_or_else(|| panic!("no dyad `{name}` in {}", K::NAME))
        };
        for dyad in &m.dyads {
            let index = dyad_index(&dyad.name);
            elements.push(Element::Crank {
                dyad: index,
                axis: Vector3::from(dyad.axis),
                length: dyad.proximal,
                mass: dyad.proximal_link.mass,
                distance: dyad.proximal_link.com_distance,
                inertia: dyad.proximal_link.inertia,
            });
            elements.push(Element::Distal {
                dyad: index,
                mass: dyad.distal_link.mass,
                distance: dyad.distal_link.com_distance,
                inertia: dyad.distal_link.inertia_perpendicular,
            });
        }
        Self {
            elements,
            gravity: Vector3::from(m.gravity),
            kernels: core::marker::PhantomData,
        }
    }

    /// Rotation and origin of body `index` at q.
    fn pose(q: &SVector<f64, N>, index: usize) -> (Matrix3<f64>, Vector3<f64>) {
        let q: [f64; N] = (*q).into();
        let (r, p) = K::body_pose(&q, index).unwrap_or_else(|| panic!("body index {index}"));
        (Matrix3::from_fn(|i, j| r[i][j]), Vector3::from(p))
    }

    /// Ends and unit axis of limb `index` at q.
    fn limb(q: &SVector<f64, N>, index: usize) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        let q: [f64; N] = (*q).into();
        let (ends, axis) = K::limb_pose(&q, index).unwrap_or_else(|| panic!("limb index {index}"));
        (
            Vector3::from(ends[0]),
            Vector3::from(ends[1]),
            Vector3::from(axis),
        )
    }

    /// B, C and P of dyad `index` at q.
    fn dyad(q: &SVector<f64, N>, index: usize) -> [Vector3<f64>; 3] {
        let q: [f64; N] = (*q).into();
        let (points, _) = K::dyad_pose(&q, index).unwrap_or_else(|| panic!("dyad index {index}"));
        points.map(Vector3::from)
    }

    /// The unit axis of a dyad's distal link, from C to P.
    fn distal_axis(q: &SVector<f64, N>, index: usize) -> Vector3<f64> {
        let [_, c, p] = Self::dyad(q, index);
        (p - c).normalize()
    }

    /// World CoM of an element.
    fn com(e: &Element, q: &SVector<f64, N>) -> Vector3<f64> {
        match *e {
            Element::Body { index, ref com, .. } => {
                let (r, p) = Self::pose(q, index);
                p + r * com
            }
            Element::Link {
                limb,
                lower,
                distance,
                ..
            } => {
                let (from, to, n) = Self::limb(q, limb);
                if lower {
                    from + n * distance
                } else {
                    to - n * distance
                }
            }
            Element::Crank {
                dyad,
                length,
                distance,
                ..
            } => {
                let [b, c, _] = Self::dyad(q, dyad);
                b + (c - b) * (distance / length)
            }
            Element::Distal { dyad, distance, .. } => {
                let [_, c, _] = Self::dyad(q, dyad);
                c + Self::distal_axis(q, dyad) * distance
            }
        }
    }

    /// The CoM velocity v and the angular velocity ω of an element along q(t) = q + t·q̇ at
    /// t = 0, by five-point differences of its pose, step [`INNER_STEP`] in t (with q̇ = e_k:
    /// the k-th columns of J_c and J_ω).
    fn velocity(
        e: &Element,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> (Vector3<f64>, Vector3<f64>) {
        let h = INNER_STEP;
        let path = |t: f64| q + qd * t;
        let v = five_point(|t| Self::com(e, &path(t)), h);
        let w = match *e {
            Element::Body { index, .. } => {
                let (r, _) = Self::pose(q, index);
                let dr = five_point(|t| Self::pose(&path(t), index).0, h);
                crate::vee(&(dr * r.transpose()))
            }
            Element::Link { limb, .. } => {
                let (_, _, n) = Self::limb(q, limb);
                let dn = five_point(|t| Self::limb(&path(t), limb).2, h);
                n.cross(&dn)
            }
            Element::Crank {
                dyad, axis, length, ..
            } => {
                let [b, c, _] = Self::dyad(q, dyad);
                let r = c - b;
                let dr = five_point(|t| Self::dyad(&path(t), dyad)[1], h);
                axis * (axis.dot(&r.cross(&dr)) / (length * length))
            }
            Element::Distal { dyad, .. } => {
                let n = Self::distal_axis(q, dyad);
                let dn = five_point(|t| Self::distal_axis(&path(t), dyad), h);
                n.cross(&dn)
            }
        };
        (v, w)
    }

    /// An element's mass and its inertia about its CoM in world axes at q (a spin-free link
    /// or a dyad's link: I⊥ or I about the crank's axis times the identity, which acts on
    /// its ω, perpendicular to the link or along the axis, as that scalar).
    fn inertia(e: &Element, q: &SVector<f64, N>) -> (f64, Matrix3<f64>) {
        match *e {
            Element::Body {
                index,
                mass,
                ref inertia,
                ..
            } => {
                let (r, _) = Self::pose(q, index);
                (mass, r * inertia * r.transpose())
            }
            Element::Link { mass, inertia, .. }
            | Element::Crank { mass, inertia, .. }
            | Element::Distal { mass, inertia, .. } => (mass, Matrix3::identity() * inertia),
        }
    }

    /// M_num(q).
    pub fn mass_matrix(&self, q: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        let mut m = SMatrix::<f64, N, N>::zeros();
        for e in &self.elements {
            let mut jc = SMatrix::<f64, 3, N>::zeros();
            let mut jw = SMatrix::<f64, 3, N>::zeros();
            for k in 0..N {
                let (v, w) = Self::velocity(e, q, &unit::<N>(k));
                jc.set_column(k, &v);
                jw.set_column(k, &w);
            }
            let (mass, inertia) = Self::inertia(e, q);
            m += jc.transpose() * jc * mass + jw.transpose() * inertia * jw;
        }
        m
    }

    /// V(q) = −Σ m·gᵀ·c.
    pub fn potential(&self, q: &SVector<f64, N>) -> f64 {
        self.elements
            .iter()
            .map(|e| {
                let mass = match *e {
                    Element::Body { mass, .. }
                    | Element::Link { mass, .. }
                    | Element::Crank { mass, .. }
                    | Element::Distal { mass, .. } => mass,
                };
                -mass * self.gravity.dot(&Self::com(e, q))
            })
            .sum()
    }

    /// T(q, q̇) = Σ ½·m·v·v + ½·ωᵀ·I·ω over the elements, from their velocities along q̇
    /// (`velocity`: one directional difference of each pose, not through M_num).
    pub fn kinetic(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> f64 {
        self.elements
            .iter()
            .map(|e| {
                let (v, w) = Self::velocity(e, q, qd);
                let (mass, inertia) = Self::inertia(e, q);
                0.5 * mass * v.dot(&v) + 0.5 * w.dot(&(inertia * w))
            })
            .sum()
    }

    /// ∂V/∂q by five-point differences.
    pub fn gravity_forces(&self, q: &SVector<f64, N>) -> SVector<f64, N> {
        SVector::<f64, N>::from_fn(|k, _| {
            let ek = unit::<N>(k);
            five_point(
                |t| SMatrix::<f64, 1, 1>::new(self.potential(&(q + ek * t))),
                OUTER_STEP,
            )[0]
        })
    }

    /// c_num = (d/dt M_num)·q̇ − ½·∂(q̇ᵀ·M_num·q̇)/∂q.
    pub fn coriolis_forces(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SVector<f64, N> {
        let h = OUTER_STEP;
        let mdot = five_point(|t| self.mass_matrix(&(q + qd * t)), h);
        let grad = SVector::<f64, N>::from_fn(|k, _| {
            let ek = unit::<N>(k);
            five_point(
                |t| SMatrix::<f64, 1, 1>::new(qd.dot(&(self.mass_matrix(&(q + ek * t)) * qd))),
                h,
            )[0]
        });
        mdot * qd - grad * 0.5
    }

    /// τ = M_num·q̈ + c_num + G_num.
    pub fn inverse_dynamics(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        qdd: &SVector<f64, N>,
    ) -> SVector<f64, N> {
        self.mass_matrix(q) * qdd + self.coriolis_forces(q, qd) + self.gravity_forces(q)
    }
}
