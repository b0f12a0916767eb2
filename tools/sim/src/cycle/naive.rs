//! The straightforward baseline of the benchmarks: the kernel cycle of any mechanism with
//! nalgebra's dynamic matrices and finite differences, without the symbolic engine.
//!
//! What it does, for a state (q, q̇, q̈):
//!
//! * **Poses** by the model's forward kinematics of the tree
//!   ([`parakin_model::tree_kinematics`]), each joint
//!   `Trans(parent_point)·Motion(q)·Trans(−child_point)`; the limb ends are the attachment
//!   points mapped by their bodies' poses.
//! * **L(q)**: the limb lengths ‖to − from‖ (or the coordinate of a joint actuator).
//! * **J_r** by central differences of L, step h = 1e-6 (2N evaluations of the kinematics).
//! * **J̇_r·q̇** by the second difference of L along q̇, (L(q + h₂q̇) − 2L(q) + L(q − h₂q̇))/h₂²,
//!   h₂ = 1e-4 (exact for q̈ = 0: d²L/dt² = J_r·q̈ + J̇_r·q̇).
//! * **M, c, G** by Jacobian assembly, with the Jacobians from central differences of the
//!   same kinematics: for every rigid body, the centre-of-mass Jacobian J_c and the angular
//!   Jacobian J_ω,k = vee(∂R/∂q_k·Rᵀ); for every limb link (spin-free, axisymmetric) J_c and
//!   the axis Jacobian J_n = ∂n/∂q. Then M = Σ m·J_cᵀ·J_c + J_ωᵀ·(R·I·Rᵀ)·J_ω + I⊥·J_nᵀ·J_n,
//!   c = Σ m·J_cᵀ·a_c + J_ωᵀ·(I_w·α + ω × I_w·ω) + I⊥·J_nᵀ·n̈ with the bias accelerations
//!   a_c, α = vee(R̈·Rᵀ), n̈ from second differences along q̇ (step h₂), and G = −Σ m·J_cᵀ·g.
//!   One cycle evaluates the kinematics 2N + 3 times (q, q ± h·e_k, q ± h₂·q̇).
//! * **Distribution** with nalgebra's factorisations: f_nr by LU of J_nrᵀ, f_r = J_r·y with
//!   (J_rᵀ·J_r)·y = τ_req by Cholesky, K_c by LU, K_sync by Cholesky — singular systems are
//!   reported when a factorisation fails (no singular-value estimate).
//!
//! It allocates freely (vectors of poses, dynamic matrices): that is the straightforward
//! way, not a deliberately slow one — the finite differences reuse one set of kinematics for
//! all of L, J_r, M, c and G.
//!
//! It does not panic on its inputs: like the interpreter's tape, it reads a coordinate
//! (or velocity, acceleration) past the end of a short slice as NaN, and so does an index
//! of the mechanism that does not fit its lists (a `Mechanism` built by hand, not by the
//! model's validation; joints that are not a tree leave every body without a pose); the
//! outputs are then NaN. [`NaiveModel::kernel_cycle`] refuses
//! short slices with an error.

use nalgebra::{DMatrix, DVector, Matrix3, Matrix3xX, Rotation3, Unit, Vector3};
use parakin_model::tree_kinematics::body_poses;
use parakin_model::{Driven, Mechanism, Role};

/// Step of the central first differences.
pub const STEP: f64 = 1e-6;
/// Step of the second differences along q̇.
pub const SECOND_STEP: f64 = 1e-4;

/// Body poses (rotation, origin) and limb ends (`from`, `to`) in the base frame.
#[derive(Debug, Clone)]
pub struct NaiveKinematics {
    /// Pose of every body; body 0 is the identity.
    pub bodies: Vec<(Matrix3<f64>, Vector3<f64>)>,
    /// Ends of every limb.
    pub limbs: Vec<(Vector3<f64>, Vector3<f64>)>,
    /// Every dyad's crank tip C, far point P and crank angle θ (NaN out of reach).
    pub dyads: Vec<(Vector3<f64>, Vector3<f64>, f64)>,
}

/// What a rigid element turns with: a body of the tree, or a dyad's crank (rotation by θ
/// about its axis, its origin at the pivot).
#[derive(Debug, Clone, Copy)]
enum Carrier {
    Body(usize),
    Crank(usize),
}

/// Which spin-free link: a limb's (lower or upper), or a dyad's distal link (from C to P).
#[derive(Debug, Clone, Copy)]
enum Segment {
    Limb { limb: usize, lower: bool },
    Distal(usize),
}

#[derive(Debug, Clone, Copy)]
enum Element {
    Body {
        index: Carrier,
        mass: f64,
        com: Vector3<f64>,
        inertia: Matrix3<f64>,
    },
    Link {
        segment: Segment,
        mass: f64,
        distance: f64,
        inertia: f64,
    },
}

/// What one element contributes at one configuration: its centre of mass and its
/// orientation (a rotation, or a limb link's unit axis).
#[derive(Debug, Clone, Copy)]
enum Placement {
    Body(Vector3<f64>, Matrix3<f64>),
    Link(Vector3<f64>, Vector3<f64>),
}

impl Placement {
    fn com(&self) -> Vector3<f64> {
        match self {
            Placement::Body(c, _) | Placement::Link(c, _) => *c,
        }
    }
}

/// L, J_r, J̇_r·q̇, M, c, G and τ_req of [`NaiveModel::dynamics`].
#[derive(Debug, Clone)]
pub struct NaiveDynamics {
    /// L(q).
    pub l: DVector<f64>,
    /// J_r (actuators × dof).
    pub jr: DMatrix<f64>,
    /// J̇_r·q̇.
    pub jdot_qd: DVector<f64>,
    /// M.
    pub m: DMatrix<f64>,
    /// c.
    pub c: DVector<f64>,
    /// G.
    pub g: DVector<f64>,
    /// τ_req = M·q̈ + c + G.
    pub tau_req: DVector<f64>,
}

/// Everything the naive kernel cycle computes.
#[derive(Debug, Clone)]
pub struct NaiveCycle {
    /// L, J_r, J̇_r·q̇, M, c, G and τ_req.
    pub dynamics: NaiveDynamics,
    /// f_nr.
    pub f_nr: DVector<f64>,
    /// f_r (minimum norm).
    pub f_r: DVector<f64>,
    /// K_c (dof × redundant).
    pub kc: DMatrix<f64>,
    /// K_sync (redundant × dof).
    pub ksync: DMatrix<f64>,
}

/// A mechanism's naive model: its tree, limbs and inertial data, as the spec gives them.
#[derive(Debug, Clone)]
pub struct NaiveModel {
    mechanism: Mechanism,
    elements: Vec<Element>,
    gravity: Vector3<f64>,
    position: Vec<usize>,
    force: Vec<usize>,
}

/// v_i, NaN past the end of v.
fn at(v: &[f64], i: usize) -> f64 {
    v.get(i).copied().unwrap_or(f64::NAN)
}

/// The pose of body b, NaN past the end of `bodies`.
fn pose_of(bodies: &[(Matrix3<f64>, Vector3<f64>)], b: usize) -> (Matrix3<f64>, Vector3<f64>) {
    bodies
        .get(b)
        .copied()
        .unwrap_or((Matrix3::repeat(f64::NAN), Vector3::repeat(f64::NAN)))
}

/// v_i ← value (nothing past the end of v).
fn set_at(v: &mut [f64], i: usize, value: f64) {
    if let Some(vi) = v.get_mut(i) {
        *vi = value;
    }
}

/// The point that stands for one past the end of a list of points.
fn nan_point() -> Vector3<f64> {
    Vector3::repeat(f64::NAN)
}

fn unit_axis(a: [f64; 3]) -> Unit<Vector3<f64>> {
    Unit::new_normalize(Vector3::from(a))
}

fn vee(s: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(
        0.5 * (s[(2, 1)] - s[(1, 2)]),
        0.5 * (s[(0, 2)] - s[(2, 0)]),
        0.5 * (s[(1, 0)] - s[(0, 1)]),
    )
}

impl NaiveModel {
    /// The model of `mechanism` (its physical inertial data: the spec's nominal ones).
    pub fn new(mechanism: &Mechanism) -> Self {
        let mut elements = Vec::new();
        for (index, body) in mechanism.bodies.iter().enumerate() {
            if let Some(i) = &body.inertia {
                elements.push(Element::Body {
                    index: Carrier::Body(index),
                    mass: i.mass,
                    com: Vector3::from(i.com),
                    inertia: Matrix3::from(i.inertia_com).transpose(),
                });
            }
        }
        for (limb, l) in mechanism.limbs.iter().enumerate() {
            for (lower, link) in [(true, &l.lower_link), (false, &l.upper_link)] {
                elements.push(Element::Link {
                    segment: Segment::Limb { limb, lower },
                    mass: link.mass,
                    distance: link.com_distance,
                    inertia: link.inertia_perpendicular,
                });
            }
        }
        for (d, dyad) in mechanism.dyads.iter().enumerate() {
            // The crank in its own frame (Rot(n, θ) from the base's, origin at B): mass on
            // the zero direction, the spec's inertia about the axis through the centre of
            // mass (the others do not enter: it turns about n only).
            let (n, z) = (Vector3::from(dyad.axis), Vector3::from(dyad.zero));
            let link = dyad.proximal_link;
            elements.push(Element::Body {
                index: Carrier::Crank(d),
                mass: link.mass,
                com: z * link.com_distance,
                inertia: n * n.transpose() * link.inertia,
            });
            elements.push(Element::Link {
                segment: Segment::Distal(d),
                mass: dyad.distal_link.mass,
                distance: dyad.distal_link.com_distance,
                inertia: dyad.distal_link.inertia_perpendicular,
            });
        }
        let roles = |role| {
            mechanism
                .actuators
                .iter()
                .enumerate()
                .filter_map(|(i, a)| (a.role == role).then_some(i))
                .collect()
        };
        Self {
            elements,
            gravity: Vector3::from(mechanism.gravity),
            position: roles(Role::Position),
            force: roles(Role::Force),
            mechanism: mechanism.clone(),
        }
    }

    /// Number of coordinates.
    pub fn dof(&self) -> usize {
        self.mechanism.dof()
    }

    /// v as a vector of dof values, NaN past the end of v.
    fn padded(&self, v: &[f64]) -> DVector<f64> {
        DVector::from_fn(self.dof(), |i, _| at(v, i))
    }

    /// q + s·q̇ (dof values, read as [`at`] reads them).
    fn shifted(&self, q: &[f64], qd: &[f64], s: f64) -> Vec<f64> {
        (0..self.dof()).map(|k| at(q, k) + s * at(qd, k)).collect()
    }

    /// Calls `eval` at q + STEP·e_k and q − STEP·e_k for every coordinate k < dof in
    /// turn, and `each` with the two results; one buffer serves every displacement (q
    /// read as [`at`] reads it).
    fn central<T>(&self, q: &[f64], mut eval: impl FnMut(&[f64]) -> T, mut each: impl FnMut(T, T)) {
        let centre: Vec<f64> = (0..self.dof()).map(|k| at(q, k)).collect();
        let mut x = centre.clone();
        for (k, qk) in centre.iter().enumerate() {
            set_at(&mut x, k, qk + STEP);
            let plus = eval(&x);
            set_at(&mut x, k, qk - STEP);
            let minus = eval(&x);
            set_at(&mut x, k, *qk);
            each(plus, minus);
        }
    }

    /// Body poses and limb ends at `q`.
    pub fn kinematics(&self, q: &[f64]) -> NaiveKinematics {
        let m = &self.mechanism;
        // q as [`at`] reads it: NaN past its end.
        let padded: Vec<f64>;
        let q = if q.len() == self.dof() {
            q
        } else {
            padded = (0..self.dof()).map(|k| at(q, k)).collect();
            &padded
        };
        let bodies = match body_poses(m, q) {
            // nalgebra reads nested arrays as columns: the transpose of the rows.
            Ok(poses) => poses
                .iter()
                .map(|p| {
                    (
                        Matrix3::from(p.rotation).transpose(),
                        Vector3::from(p.translation),
                    )
                })
                .collect(),
            // A mechanism built by hand whose joints are not a tree: no body has a pose.
            Err(_) => vec![pose_of(&[], 0); m.bodies.len()],
        };
        let place = |b: usize, p: [f64; 3]| {
            let (r, o) = pose_of(&bodies, b);
            r * Vector3::from(p) + o
        };
        let limbs = m
            .limbs
            .iter()
            .map(|l| {
                (
                    place(l.from.body, l.from.point),
                    place(l.to.body, l.to.point),
                )
            })
            .collect();
        let dyads = m
            .dyads
            .iter()
            .map(|d| {
                let p = place(d.to.body, d.to.point);
                let (n, z) = (Vector3::from(d.axis), Vector3::from(d.zero));
                let w = n.cross(&z);
                let dv = p - Vector3::from(d.from.point);
                let (a, b) = (d.proximal, d.distal);
                let (dz, dw) = (dv.dot(&z), dv.dot(&w));
                let k = (dv.norm_squared() + a * a - b * b) / (2.0 * a);
                let s = d.branch.sign() * (dz * dz + dw * dw - k * k).sqrt();
                // (cos θ, sin θ)·ρ² = (k·dz + σs·dw, k·dw − σs·dz), σs = σ·√(ρ² − k²).
                let theta = (k * dw - s * dz).atan2(k * dz + s * dw);
                let tip = Vector3::from(d.from.point) + (z * theta.cos() + w * theta.sin()) * a;
                (tip, p, theta)
            })
            .collect();
        NaiveKinematics {
            bodies,
            limbs,
            dyads,
        }
    }

    /// L from kinematics at `q`.
    fn coordinates_of(&self, k: &NaiveKinematics, q: &[f64]) -> DVector<f64> {
        DVector::from_iterator(
            self.mechanism.actuators.len(),
            self.mechanism.actuators.iter().map(|a| match a.driven {
                Driven::Limb(l) => k
                    .limbs
                    .get(l)
                    .map_or(f64::NAN, |(from, to)| (to - from).norm()),
                Driven::Dyad(d) => k.dyads.get(d).map_or(f64::NAN, |dyad| dyad.2),
                Driven::Coordinate(c) => at(q, c),
            }),
        )
    }

    fn placements(&self, k: &NaiveKinematics) -> Vec<Placement> {
        self.elements
            .iter()
            .map(|e| match *e {
                Element::Body { index, com, .. } => {
                    let (r, o) = match index {
                        Carrier::Body(b) => pose_of(&k.bodies, b),
                        Carrier::Crank(d) => match (self.mechanism.dyads.get(d), k.dyads.get(d)) {
                            (Some(dyad), Some((_, _, theta))) => {
                                let r = Rotation3::from_axis_angle(&unit_axis(dyad.axis), *theta);
                                (r.into_inner(), Vector3::from(dyad.from.point))
                            }
                            _ => pose_of(&[], 0),
                        },
                    };
                    Placement::Body(o + r * com, r)
                }
                Element::Link {
                    segment, distance, ..
                } => {
                    let ((from, to), lower) = match segment {
                        Segment::Limb { limb, lower } => (
                            k.limbs
                                .get(limb)
                                .copied()
                                .unwrap_or((nan_point(), nan_point())),
                            lower,
                        ),
                        Segment::Distal(d) => (
                            k.dyads
                                .get(d)
                                .map_or((nan_point(), nan_point()), |(tip, p, _)| (*tip, *p)),
                            true,
                        ),
                    };
                    let n = (to - from).normalize();
                    let c = if lower {
                        from + n * distance
                    } else {
                        to - n * distance
                    };
                    Placement::Link(c, n)
                }
            })
            .collect()
    }

    /// L(q).
    pub fn actuator_coordinates(&self, q: &[f64]) -> DVector<f64> {
        self.coordinates_of(&self.kinematics(q), q)
    }

    /// J_r by central differences of L.
    pub fn actuator_jacobian(&self, q: &[f64]) -> DMatrix<f64> {
        let mut j = DMatrix::zeros(self.mechanism.actuators.len(), self.dof());
        let mut columns = j.column_iter_mut();
        self.central(
            q,
            |x| self.actuator_coordinates(x),
            |plus, minus| {
                if let Some(column) = columns.next() {
                    let derivative = (plus - minus) / (2.0 * STEP);
                    for (c, v) in column.into_iter().zip(derivative.iter()) {
                        *c = *v;
                    }
                }
            },
        );
        j
    }

    /// J̇_r·q̇ by the second difference of L along q̇.
    pub fn actuator_jacobian_rate_times_qd(&self, q: &[f64], qd: &[f64]) -> DVector<f64> {
        self.second_difference_along(q, qd, &self.actuator_coordinates(q))
    }

    /// (L(q + h·q̇) + L(q − h·q̇) − 2·L(q))/h², h = [`SECOND_STEP`], with L(q) = `centre`.
    fn second_difference_along(
        &self,
        q: &[f64],
        qd: &[f64],
        centre: &DVector<f64>,
    ) -> DVector<f64> {
        let plus = self.actuator_coordinates(&self.shifted(q, qd, SECOND_STEP));
        let minus = self.actuator_coordinates(&self.shifted(q, qd, -SECOND_STEP));
        (plus + minus - centre * 2.0) / (SECOND_STEP * SECOND_STEP)
    }

    /// The element placements at q ± h·e_k, k = 0..N: (plus, minus) per coordinate.
    fn displaced(&self, q: &[f64]) -> Vec<(Vec<Placement>, Vec<Placement>)> {
        let mut displaced = Vec::with_capacity(self.dof());
        self.central(
            q,
            |x| self.placements(&self.kinematics(x)),
            |plus, minus| displaced.push((plus, minus)),
        );
        displaced
    }

    /// Per element: J_c (3×N) and J_ω or J_n (3×N), from the displaced placements.
    fn jacobians(
        &self,
        centre: &[Placement],
        displaced: &[(Vec<Placement>, Vec<Placement>)],
    ) -> Vec<(Matrix3xX<f64>, Matrix3xX<f64>)> {
        let n = self.dof();
        centre
            .iter()
            .enumerate()
            .map(|(e, placement)| {
                let mut jc = Matrix3xX::zeros(n);
                let mut jo = Matrix3xX::zeros(n);
                let columns = jc.column_iter_mut().zip(jo.column_iter_mut());
                for ((mut jc_k, mut jo_k), (plus, minus)) in columns.zip(displaced) {
                    // `placements` gives every displacement the elements' kinds in order, so
                    // the NaN arm is never taken.
                    let (com, orientation) = match (placement, plus.get(e), minus.get(e)) {
                        (
                            Placement::Body(_, r),
                            Some(Placement::Body(cp, rp)),
                            Some(Placement::Body(cm, rm)),
                        ) => (cp - cm, vee(&((rp - rm) / (2.0 * STEP) * r.transpose()))),
                        (
                            Placement::Link(..),
                            Some(Placement::Link(cp, np)),
                            Some(Placement::Link(cm, nm)),
                        ) => (cp - cm, (np - nm) / (2.0 * STEP)),
                        _ => (nan_point(), nan_point()),
                    };
                    jc_k.copy_from(&(com / (2.0 * STEP)));
                    jo_k.copy_from(&orientation);
                }
                (jc, jo)
            })
            .collect()
    }

    fn assemble_mass(
        &self,
        centre: &[Placement],
        jacobians: &[(Matrix3xX<f64>, Matrix3xX<f64>)],
    ) -> DMatrix<f64> {
        let n = self.dof();
        let mut m = DMatrix::zeros(n, n);
        for ((e, p), (jc, jo)) in self.elements.iter().zip(centre).zip(jacobians) {
            match (e, p) {
                (Element::Body { mass, inertia, .. }, Placement::Body(_, r)) => {
                    let world = r * inertia * r.transpose();
                    m += jc.transpose() * jc * *mass + jo.transpose() * world * jo;
                }
                (Element::Link { mass, inertia, .. }, _) => {
                    m += jc.transpose() * jc * *mass + jo.transpose() * jo * *inertia;
                }
                // Never taken: `placements` gives every element a placement of its kind.
                (Element::Body { .. }, Placement::Link(..)) => m.fill(f64::NAN),
            }
        }
        m
    }

    fn assemble_gravity(&self, jacobians: &[(Matrix3xX<f64>, Matrix3xX<f64>)]) -> DVector<f64> {
        let mut g = DVector::zeros(self.dof());
        for (e, (jc, _)) in self.elements.iter().zip(jacobians) {
            let mass = match e {
                Element::Body { mass, .. } | Element::Link { mass, .. } => *mass,
            };
            g -= jc.transpose() * self.gravity * mass;
        }
        g
    }

    /// c from the bias accelerations (second differences along q̇).
    fn assemble_coriolis(
        &self,
        q: &[f64],
        qd: &[f64],
        centre: &[Placement],
        jacobians: &[(Matrix3xX<f64>, Matrix3xX<f64>)],
    ) -> DVector<f64> {
        let plus = self.placements(&self.kinematics(&self.shifted(q, qd, SECOND_STEP)));
        let minus = self.placements(&self.kinematics(&self.shifted(q, qd, -SECOND_STEP)));
        let h2 = SECOND_STEP * SECOND_STEP;
        let qd = self.padded(qd);
        let mut c = DVector::zeros(self.dof());
        let displaced = plus.iter().zip(&minus);
        for (((element, (jc, jo)), centre), (plus, minus)) in self
            .elements
            .iter()
            .zip(jacobians)
            .zip(centre)
            .zip(displaced)
        {
            let ac = (plus.com() + minus.com() - centre.com() * 2.0) / h2;
            match (element, centre, plus, minus) {
                (
                    Element::Body { mass, inertia, .. },
                    Placement::Body(_, r),
                    Placement::Body(_, rp),
                    Placement::Body(_, rm),
                ) => {
                    let world = r * inertia * r.transpose();
                    let omega = jo * &qd;
                    let alpha = vee(&((rp + rm - r * 2.0) / h2 * r.transpose()));
                    let moment = world * alpha + omega.cross(&(world * omega));
                    c += jc.transpose() * ac * *mass + jo.transpose() * moment;
                }
                (
                    Element::Link { mass, inertia, .. },
                    Placement::Link(_, n),
                    Placement::Link(_, np),
                    Placement::Link(_, nm),
                ) => {
                    let an = (np + nm - n * 2.0) / h2;
                    c += jc.transpose() * ac * *mass + jo.transpose() * an * *inertia;
                }
                // Never taken: `placements` gives every element a placement of its kind.
                _ => c.fill(f64::NAN),
            }
        }
        c
    }

    /// M(q).
    pub fn mass_matrix(&self, q: &[f64]) -> DMatrix<f64> {
        let centre = self.placements(&self.kinematics(q));
        let jacobians = self.jacobians(&centre, &self.displaced(q));
        self.assemble_mass(&centre, &jacobians)
    }

    /// c(q, q̇).
    pub fn coriolis_forces(&self, q: &[f64], qd: &[f64]) -> DVector<f64> {
        let centre = self.placements(&self.kinematics(q));
        let jacobians = self.jacobians(&centre, &self.displaced(q));
        self.assemble_coriolis(q, qd, &centre, &jacobians)
    }

    /// G(q).
    pub fn gravity_forces(&self, q: &[f64]) -> DVector<f64> {
        let centre = self.placements(&self.kinematics(q));
        let jacobians = self.jacobians(&centre, &self.displaced(q));
        self.assemble_gravity(&jacobians)
    }

    /// M·q̈ + c + G.
    pub fn inverse_dynamics(&self, q: &[f64], qd: &[f64], qdd: &[f64]) -> DVector<f64> {
        let centre = self.placements(&self.kinematics(q));
        let jacobians = self.jacobians(&centre, &self.displaced(q));
        self.assemble_mass(&centre, &jacobians) * self.padded(qdd)
            + self.assemble_coriolis(q, qd, &centre, &jacobians)
            + self.assemble_gravity(&jacobians)
    }

    /// L, J_r, J̇_r·q̇, M, c, G and τ_req = M·q̈ + c + G, the kinematics evaluated 2N + 3
    /// times and shared by all of them, J̇_r·q̇ by two more along q̇ (the naive counterpart
    /// of `dynamics_cycle`).
    pub fn dynamics(&self, q: &[f64], qd: &[f64], qdd: &[f64]) -> NaiveDynamics {
        let n = self.dof();
        let a = self.mechanism.actuators.len();
        let kinematics = self.kinematics(q);
        let l = self.coordinates_of(&kinematics, q);
        let centre = self.placements(&kinematics);
        // The displaced kinematics serve both J_r and the element Jacobians.
        let mut jr = DMatrix::zeros(a, n);
        let mut columns = jr.column_iter_mut();
        let mut displaced = Vec::with_capacity(n);
        self.central(
            q,
            |x| {
                let k = self.kinematics(x);
                (self.coordinates_of(&k, x), self.placements(&k))
            },
            |(lp, pp), (lm, pm)| {
                if let Some(column) = columns.next() {
                    let derivative = (lp - lm) / (2.0 * STEP);
                    for (c, v) in column.into_iter().zip(derivative.iter()) {
                        *c = *v;
                    }
                }
                displaced.push((pp, pm));
            },
        );
        let jacobians = self.jacobians(&centre, &displaced);
        let m = self.assemble_mass(&centre, &jacobians);
        let c = self.assemble_coriolis(q, qd, &centre, &jacobians);
        let g = self.assemble_gravity(&jacobians);
        let tau_req = &m * self.padded(qdd) + &c + &g;
        let jdot_qd = self.second_difference_along(q, qd, &l);
        NaiveDynamics {
            l,
            jr,
            jdot_qd,
            m,
            c,
            g,
            tau_req,
        }
    }

    /// The kernel cycle: [`NaiveModel::dynamics`], then f_nr, f_r, K_c, K_sync (We = I,
    /// Wu = 1e-3·I).
    pub fn kernel_cycle(
        &self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
    ) -> Result<NaiveCycle, &'static str> {
        let n = self.dof();
        if [q, qd, qdd].iter().any(|v| v.len() < n) {
            return Err("q, q̇ or q̈ has fewer values than the mechanism has coordinates");
        }
        if self.position.len() != n {
            return Err("the position actuators are not one per coordinate");
        }
        let dynamics = self.dynamics(q, qd, qdd);
        let (jr, tau_req) = (&dynamics.jr, &dynamics.tau_req);
        let jd = jr.select_rows(&self.position);
        let jrr = jr.select_rows(&self.force);
        let lu = jd.transpose().lu();
        let f_nr = lu.solve(tau_req).ok_or("J_nr is singular")?;
        let kc = lu.solve(&jrr.transpose()).ok_or("J_nr is singular")?;
        let gram = (jr.transpose() * jr)
            .cholesky()
            .ok_or("J_r has lost rank")?;
        let f_r = jr * gram.solve(tau_req);
        let r = self.force.len();
        let we = DMatrix::<f64>::identity(n, n);
        let wu = DMatrix::<f64>::identity(r, r) * 1e-3;
        let kt_we = kc.transpose() * we;
        let ksync = (&kt_we * &kc + wu)
            .cholesky()
            .ok_or("K_cᵀ·We·K_c + Wu is not positive definite")?
            .solve(&kt_we);
        Ok(NaiveCycle {
            dynamics,
            f_nr,
            f_r,
            kc,
            ksync,
        })
    }
}
