//! A MuJoCo MJCF model of any [`Mechanism`], for verification against MuJoCo.
//!
//! # How each element maps
//!
//! - **Bodies.** The fixed body 0 is `<worldbody>`; every other body becomes a `<body>` named
//!   as in the spec, nested under its tree parent. Its `pos`/`quat` are the pose relative to
//!   the parent at the **home configuration**, so that every body frame of the MJCF model is
//!   exactly the model's body frame. Inertial data become `<inertial>` with `mass`, `pos`
//!   (the centre of mass) and `diaginertia` when the tensor is diagonal, `fullinertia`
//!   otherwise. A zero principal inertia (the axisymmetric links' axial one) is raised to
//!   [`MjcfOptions::min_inertia`] (1e-8 kg·m², which the reference file allows). Geoms are
//!   visual only (`inertiafromgeom="false"`, contacts disabled).
//! - **Tree joints.** Every coordinate becomes one scalar MuJoCo joint named after the
//!   coordinate, with `ref` = its home value, so that **MuJoCo's qpos of that joint is the
//!   coordinate itself** and its qvel the coordinate's rate: revolute → `hinge`, prismatic →
//!   `slide`, universal → two `hinge`s in the same body (MuJoCo composes the joints of a body
//!   in order, each about its axis in the frame left by the previous ones, exactly as
//!   `Rot(a0, q0)·Rot(a1, q1)`), free → three `slide`s and three `hinge`s in one body
//!   (translation along the parent axes, then `Rx·Ry·Rz`). A MuJoCo `freejoint` would
//!   store a quaternion and a body-frame angular velocity, which is not the model's q; the
//!   six scalar joints are the model's coordinates one to one. Because the body is written
//!   at the home pose, the axes are given in that pose's child frame: joint k's axis is
//!   `(R_{k+1}(h)…R_K(h))ᵀ·a_k`, the rotations after it at their home values undone.
//!   Every joint's `pos` is the joint centre in the child frame.
//! - **Limbs.** A limb `l` from body F (point `from`) to body T (point `to`) becomes a body
//!   `l.lower` nested in F at `from`, its z axis along the limb at home, with a `ball` joint
//!   `l.ball` at its origin and the lower link's mass at `(0, 0, com_distance)`; inside it a
//!   body `l.upper` at `(0, 0, L0)` with a `slide` joint `l.slide` along z (`ref` = L0, so
//!   **qpos of `l.slide` is the limb length**) and the upper link's mass at
//!   `(0, 0, −com_distance)`. Both links have inertia `diag(I⊥, I⊥, min_inertia)`. Site
//!   `l.end` is the upper link's end, site `l.to` the point `to` on T and site `l.from` the
//!   point `from` on F; the equality `<connect name="l" site1="l.end" site2="l.to"/>` closes
//!   the loop. The ball joint has a spin degree of freedom the model does not have; with the
//!   links axisymmetric it carries (almost) no inertia and no coupling.
//! - **Dyads.** A dyad `d` becomes a body `d.crank` in the world at its pivot B, its x axis
//!   along the crank and z along the driven axis at home, on a `hinge` `d.crank` about z
//!   (`ref` = θ at home, so **qpos of `d.crank` is the crank angle θ**), its mass at
//!   `(com, 0, 0)` and inertia `diag(floor, I, I)`; in it a body `d.distal` at the crank
//!   tip `(a, 0, 0)`, its z axis along the distal link at home, on a `ball` joint `d.ball`
//!   (also for an RRR dyad: a hinge would make the connect's rows dependent),
//!   with the link's mass at `(0, 0, com)`, inertia `diag(I⊥, I⊥, floor)` and the site
//!   `d.end` at `(0, 0, b)`; the site `d.to` is P on its body, and `<connect name="d">`
//!   closes the loop. A dyad actuator is a `<motor>` on `d.crank` (ctrl the torque).
//!   `<custom>` holds `parakin:dyad:i` and `parakin:dyad_geometry:i` = (a, b, σ, zero).
//! - **Actuators.** In numbering order (so `ctrl[i]` is actuator #i+1): a limb actuator is a
//!   `<motor>` on `l.slide` with gear 1, so ctrl is the axial force, positive pushing the
//!   ends apart; a coordinate actuator is a `<motor>` on that coordinate's joint (torque or
//!   force of the joint, acting on the child, reaction on the parent). No control limits.
//! - **Options.** Gravity from the spec; a small time step; the `implicitfast` integrator;
//!   the Newton solver with a tight tolerance; contacts disabled; the connect equalities as
//!   stiff as MuJoCo allows (`solimp` 0.9999, `solref` timeconst twice the step).
//! - **Metadata.** `<custom>` texts `parakin:coordinate:i` (coordinate names in the order
//!   of q), `parakin:limb:i` and `parakin:actuator:i`, and numerics `parakin:range:i` (the
//!   coordinates' workspace ranges), so that a script can map parakin's vectors onto
//!   MuJoCo's and sample states without knowing the spec.

use super::{ExportError, XmlWriter, number, numbers};
use nalgebra::{Matrix3, Rotation3, SymmetricEigen, UnitQuaternion, Vector3};
use parakin_model::tree_kinematics::{Pose, body_poses, joint_motions, joint_pose};
use parakin_model::{Driven, Joint, Mechanism, Motion, RigidInertia};
use std::collections::HashSet;

/// Settings of the exported model. The defaults make the loop closures as stiff and exact
/// as MuJoCo's soft-constraint model allows.
#[derive(Debug, Clone, PartialEq)]
pub struct MjcfOptions {
    /// Integration time step, s.
    pub timestep: f64,
    /// MuJoCo integrator (`implicitfast`, `RK4`, `Euler`, `implicit`).
    pub integrator: Integrator,
    /// `solref` of the connect equalities: (time constant, damping ratio). MuJoCo raises
    /// a time constant below twice the time step to that value.
    pub solref: [f64; 2],
    /// `solimp` of the connect equalities: (dmin, dmax, width, midpoint, power). MuJoCo
    /// caps the impedance at 0.9999: its constraints always keep a relative softness of
    /// about (1 − d)/d ≈ 1e-4.
    pub solimp: [f64; 5],
    /// Floor of every principal inertia, kg·m² (MuJoCo refuses zero inertia).
    pub min_inertia: f64,
    /// Radius of the visual capsules of the limbs, m (no effect on the dynamics).
    pub limb_radius: f64,
}

/// A MuJoCo integrator.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Integrator {
    /// Semi-implicit Euler.
    Euler,
    /// Fourth-order Runge–Kutta.
    Rk4,
    /// Implicit in velocity.
    Implicit,
    /// Implicit in velocity, without the Coriolis derivatives.
    ImplicitFast,
}

impl Integrator {
    /// The MJCF attribute value.
    pub fn mjcf_name(self) -> &'static str {
        match self {
            Integrator::Euler => "Euler",
            Integrator::Rk4 => "RK4",
            Integrator::Implicit => "implicit",
            Integrator::ImplicitFast => "implicitfast",
        }
    }
}

impl Default for MjcfOptions {
    fn default() -> Self {
        Self {
            timestep: 1e-4,
            integrator: Integrator::ImplicitFast,
            solref: [2e-4, 1.0],
            solimp: [0.9999, 0.9999, 0.001, 0.5, 2.0],
            min_inertia: 1e-8,
            limb_radius: 0.012,
        }
    }
}

/// The elementary motions of `joint`, in the order MuJoCo applies its scalar joints, each
/// with its coordinate's home value.
fn elements(m: &Mechanism, joint: &Joint) -> Result<Vec<(Motion, f64)>, ExportError> {
    // joint_motions checked every coordinate against the mechanism's.
    let home = |c: usize| m.coordinates.get(c).map_or(f64::NAN, |c| c.home);
    Ok(joint_motions(joint, m.dof())?
        .into_iter()
        .map(|e| (e, home(e.coordinate)))
        .collect())
}

/// The rotation of a body pose as nalgebra's.
fn rotation(pose: &Pose) -> Rotation3<f64> {
    // nalgebra reads nested arrays as columns: the transpose of the rows.
    Rotation3::from_matrix_unchecked(Matrix3::from(pose.rotation).transpose())
}

fn quaternion(r: &Rotation3<f64>) -> String {
    let q = UnitQuaternion::from_rotation_matrix(r);
    numbers(&[q.w, q.i, q.j, q.k])
}

/// The crank angle θ of `dyad` with its far point at `p` (base frame), by the closed form
/// of docs/spec.md; `None` out of reach.
fn dyad_angle(dyad: &parakin_model::Dyad, p: &Vector3<f64>) -> Option<f64> {
    let (n, z) = (Vector3::from(dyad.axis), Vector3::from(dyad.zero));
    let w = n.cross(&z);
    let d = p - Vector3::from(dyad.from.point);
    let (a, b) = (dyad.proximal, dyad.distal);
    let (dz, dw) = (d.dot(&z), d.dot(&w));
    let k = (d.norm_squared() + a * a - b * b) / (2.0 * a);
    let disc = dz * dz + dw * dw - k * k;
    (disc >= 0.0).then(|| {
        let s = dyad.branch.sign() * disc.sqrt();
        (k * dw - s * dz).atan2(k * dz + s * dw)
    })
}

/// The rotation taking e_z onto the unit vector `n` by the shortest arc.
fn z_onto(n: &Vector3<f64>) -> Rotation3<f64> {
    Rotation3::rotation_between(&Vector3::z(), n).unwrap_or_else(|| {
        // `n` is −e_z: half a turn about x.
        Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
    })
}

/// The `<inertial>` attributes of a rigid body, principal inertias floored at `floor`.
fn inertial(
    ri: &RigidInertia,
    floor: f64,
    what: &str,
) -> Result<Vec<(&'static str, String)>, ExportError> {
    // The rows of `inertia_com` are the columns of its transpose.
    let i = Matrix3::from(ri.inertia_com).transpose();
    if !i.iter().all(|x| x.is_finite()) || (i - i.transpose()).abs().max() > 1e-12 {
        return Err(ExportError::Invalid(format!(
            "{what}: inertia is not a finite symmetric tensor"
        )));
    }
    if !(ri.mass.is_finite() && ri.mass >= 0.0) {
        return Err(ExportError::Invalid(format!(
            "{what}: mass {} is not finite and ≥ 0",
            ri.mass
        )));
    }
    // MuJoCo needs a positive mass on a moving body: a massless one (a carriage) gets the
    // inertia floor as its mass, in kg, as zero principal inertias get it in kg·m².
    let mass = ri.mass.max(floor);
    let scale = i.abs().max().max(floor);
    let mut attrs = vec![("pos", numbers(&ri.com)), ("mass", number(mass))];
    let diagonal = i.m12 == 0.0 && i.m13 == 0.0 && i.m23 == 0.0;
    if diagonal {
        let mut d = [i.m11, i.m22, i.m33];
        for x in &mut d {
            if *x < -1e-12 * scale {
                return Err(ExportError::Invalid(format!(
                    "{what}: negative inertia {x}"
                )));
            }
            *x = x.max(floor);
        }
        attrs.push(("diaginertia", numbers(&d)));
    } else {
        let smallest = SymmetricEigen::new(i).eigenvalues.min();
        if smallest < -1e-12 * scale {
            return Err(ExportError::Invalid(format!(
                "{what}: inertia tensor not positive semi-definite (eigenvalue {smallest})"
            )));
        }
        let j = if smallest < floor {
            i + Matrix3::identity() * (floor - smallest)
        } else {
            i
        };
        attrs.push((
            "fullinertia",
            numbers(&[j.m11, j.m22, j.m33, j.m12, j.m13, j.m23]),
        ));
    }
    Ok(attrs)
}

/// Names per MuJoCo namespace, to refuse clashes instead of writing an invalid model.
#[derive(Default)]
struct Names {
    seen: HashSet<(&'static str, String)>,
}

impl Names {
    fn add(&mut self, kind: &'static str, name: &str) -> Result<(), ExportError> {
        if name.is_empty() {
            return Err(ExportError::Invalid(format!("a {kind} has an empty name")));
        }
        if !self.seen.insert((kind, name.to_string())) {
            return Err(ExportError::Invalid(format!(
                "two MuJoCo {kind}s would be named `{name}` (limb elements are named \
                 `<limb>.lower`, `<limb>.upper`, `<limb>.ball`, `<limb>.slide`, \
                 `<limb>.from`, `<limb>.to`, `<limb>.end`)"
            )));
        }
        Ok(())
    }
}

/// Everything the writer needs, computed and checked before the first byte is written.
struct Plan<'a> {
    m: &'a Mechanism,
    options: &'a MjcfOptions,
    /// Home pose of each body relative to its tree parent (index 0 unused).
    local: Vec<Pose>,
    /// Per limb: the home axis in the `from` body's frame and the home length.
    limb_axis: Vec<(Vector3<f64>, f64)>,
    /// Per dyad: θ at home and the crank's home frame (x along the crank, z along the
    /// axis; base frame), and the distal link's home direction in that frame.
    dyad_home: Vec<(f64, Rotation3<f64>, Vector3<f64>)>,
}

impl<'a> Plan<'a> {
    fn new(m: &'a Mechanism, options: &'a MjcfOptions) -> Result<Self, ExportError> {
        let home = m.home();
        let world = body_poses(m, &home)?;
        // body_poses checked every joint's child.
        let mut local = vec![Pose::IDENTITY; m.bodies.len()];
        for joint in &m.joints {
            let pose = joint_pose(joint, &home)?;
            if let Some(slot) = local.get_mut(joint.child) {
                *slot = pose;
            }
        }
        // joint_motions checked every coordinate index.
        let mut uses = vec![0usize; m.coordinates.len()];
        for joint in &m.joints {
            for el in joint_motions(joint, m.dof())? {
                if let Some(n) = uses.get_mut(el.coordinate) {
                    *n += 1;
                }
            }
        }
        if let Some((c, n)) = m.coordinates.iter().zip(&uses).find(|&(_, &n)| n != 1) {
            return Err(ExportError::Invalid(format!(
                "coordinate `{}` is used by {n} tree joints (needs exactly one)",
                c.name
            )));
        }
        let mut limb_axis = Vec::with_capacity(m.limbs.len());
        for limb in &m.limbs {
            let bad = |what: String| ExportError::Invalid(format!("limb `{}`: {what}", limb.name));
            let pose_of = |b: usize| {
                world
                    .get(b)
                    .ok_or_else(|| bad(format!("body {b} does not exist")))
            };
            let (from_pose, to_pose) = (pose_of(limb.from.body)?, pose_of(limb.to.body)?);
            if limb.from.body == limb.to.body {
                return Err(bad("both ends on the same body".into()));
            }
            let from = Vector3::from(from_pose.apply(limb.from.point));
            let to = Vector3::from(to_pose.apply(limb.to.point));
            let length = (to - from).norm();
            if !(length.is_finite() && length > 1e-9) {
                return Err(bad(format!("length {length} m at home")));
            }
            let n_local = from_pose.unrotate(((to - from) / length).into());
            limb_axis.push((Vector3::from(n_local), length));
        }
        let mut dyad_home = Vec::with_capacity(m.dyads.len());
        for dyad in &m.dyads {
            let bad = |what: String| ExportError::Invalid(format!("dyad `{}`: {what}", dyad.name));
            let far = world.get(dyad.to.body).filter(|_| dyad.from.body == 0);
            let Some(far) = far else {
                return Err(bad(
                    "its pivot is not on the base or its far point on no body".into(),
                ));
            };
            let p = Vector3::from(far.apply(dyad.to.point));
            let theta = dyad_angle(dyad, &p)
                .ok_or_else(|| bad("its far point is out of reach at home".into()))?;
            let (n, z) = (Vector3::from(dyad.axis), Vector3::from(dyad.zero));
            let u = z * theta.cos() + n.cross(&z) * theta.sin();
            let frame =
                Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[u, n.cross(&u), n]));
            let tip = Vector3::from(dyad.from.point) + u * dyad.proximal;
            let link = (p - tip) / dyad.distal;
            dyad_home.push((theta, frame, frame.inverse() * link));
        }
        for (i, a) in m.actuators.iter().enumerate() {
            let ok = match a.driven {
                Driven::Limb(l) => l < m.limbs.len(),
                Driven::Dyad(d) => d < m.dyads.len(),
                Driven::Coordinate(c) => c < m.coordinates.len(),
            };
            if !ok {
                return Err(ExportError::Invalid(format!(
                    "actuator #{} (`{}`, position {i}) drives nothing that exists",
                    a.number, a.name
                )));
            }
        }
        Ok(Self {
            m,
            options,
            local,
            limb_axis,
            dyad_home,
        })
    }

    fn check_names(&self) -> Result<(), ExportError> {
        let m = self.m;
        let mut names = Names::default();
        // MuJoCo names the world body `world`.
        names.add("body", "world")?;
        for b in m.bodies.iter().skip(1) {
            names.add("body", &b.name)?;
        }
        for c in &m.coordinates {
            names.add("joint", &c.name)?;
        }
        for l in &m.limbs {
            names.add("body", &format!("{}.lower", l.name))?;
            names.add("body", &format!("{}.upper", l.name))?;
            names.add("joint", &format!("{}.ball", l.name))?;
            names.add("joint", &format!("{}.slide", l.name))?;
            for s in ["from", "to", "end"] {
                names.add("site", &format!("{}.{s}", l.name))?;
            }
            names.add("equality", &l.name)?;
        }
        for d in &m.dyads {
            names.add("body", &format!("{}.crank", d.name))?;
            names.add("body", &format!("{}.distal", d.name))?;
            names.add("joint", &format!("{}.crank", d.name))?;
            names.add("joint", &format!("{}.ball", d.name))?;
            for s in ["to", "end"] {
                names.add("site", &format!("{}.{s}", d.name))?;
            }
            names.add("equality", &d.name)?;
        }
        for a in &m.actuators {
            names.add("actuator", &a.name)?;
        }
        Ok(())
    }

    /// Sites of the limb ends (and the dyads' far points) that lie on body `b`.
    fn sites(&self, w: &mut XmlWriter, b: usize) {
        for d in &self.m.dyads {
            if d.to.body == b {
                w.empty(
                    "site",
                    &[
                        ("name", format!("{}.to", d.name)),
                        ("pos", numbers(&d.to.point)),
                    ],
                );
            }
        }
        for l in &self.m.limbs {
            if l.from.body == b {
                w.empty(
                    "site",
                    &[
                        ("name", format!("{}.from", l.name)),
                        ("pos", numbers(&l.from.point)),
                    ],
                );
            }
            if l.to.body == b {
                w.empty(
                    "site",
                    &[
                        ("name", format!("{}.to", l.name)),
                        ("pos", numbers(&l.to.point)),
                    ],
                );
            }
        }
    }

    /// The tree bodies and limbs hanging off body `b`.
    fn children(&self, w: &mut XmlWriter, b: usize) -> Result<(), ExportError> {
        for joint in &self.m.joints {
            if joint.parent == b {
                self.tree_body(w, joint)?;
            }
        }
        // Plan::new made one limb_axis per limb and one dyad_home per dyad.
        for (limb, axis) in self.m.limbs.iter().zip(&self.limb_axis) {
            if limb.from.body == b {
                self.limb(w, limb, *axis);
            }
        }
        for (dyad, home) in self.m.dyads.iter().zip(&self.dyad_home) {
            if dyad.from.body == b {
                self.dyad(w, dyad, home);
            }
        }
        Ok(())
    }

    /// A dyad: the crank body on a hinge at its pivot, written at its home angle (`ref` =
    /// θ at home, so qpos of `d.crank` is θ), its x axis along the crank and z along the
    /// driven axis; in it the distal link on a ball joint at the crank tip, its z axis
    /// along the link at home, site `d.end` at its far end.
    fn dyad(
        &self,
        w: &mut XmlWriter,
        dyad: &parakin_model::Dyad,
        (theta, frame, link): &(f64, Rotation3<f64>, Vector3<f64>),
    ) {
        let floor = self.options.min_inertia;
        let crank = dyad.proximal_link;
        let radius = number(self.options.limb_radius);
        w.start(
            "body",
            &[
                ("name", format!("{}.crank", dyad.name)),
                ("pos", numbers(&dyad.from.point)),
                ("quat", quaternion(frame)),
            ],
        );
        w.empty(
            "inertial",
            &[
                ("pos", numbers(&[crank.com_distance, 0.0, 0.0])),
                ("mass", number(crank.mass.max(floor))),
                (
                    "diaginertia",
                    numbers(&[floor, crank.inertia.max(floor), crank.inertia.max(floor)]),
                ),
            ],
        );
        w.empty(
            "joint",
            &[
                ("name", format!("{}.crank", dyad.name)),
                ("type", "hinge".to_string()),
                ("pos", "0 0 0".to_string()),
                ("axis", "0 0 1".to_string()),
                ("ref", number(*theta)),
            ],
        );
        w.empty(
            "geom",
            &[
                ("type", "capsule".to_string()),
                ("fromto", numbers(&[0.0, 0.0, 0.0, dyad.proximal, 0.0, 0.0])),
                ("size", radius.clone()),
            ],
        );
        let link_inertia = dyad.distal_link.inertia_perpendicular.max(floor);
        w.start(
            "body",
            &[
                ("name", format!("{}.distal", dyad.name)),
                ("pos", numbers(&[dyad.proximal, 0.0, 0.0])),
                ("quat", quaternion(&z_onto(link))),
            ],
        );
        w.empty(
            "inertial",
            &[
                ("pos", numbers(&[0.0, 0.0, dyad.distal_link.com_distance])),
                ("mass", number(dyad.distal_link.mass.max(floor))),
                ("diaginertia", numbers(&[link_inertia, link_inertia, floor])),
            ],
        );
        w.empty(
            "joint",
            &[
                ("name", format!("{}.ball", dyad.name)),
                ("type", "ball".to_string()),
                ("pos", "0 0 0".to_string()),
            ],
        );
        w.empty(
            "geom",
            &[
                ("type", "capsule".to_string()),
                ("fromto", numbers(&[0.0, 0.0, 0.0, 0.0, 0.0, dyad.distal])),
                ("size", number(0.7 * self.options.limb_radius)),
            ],
        );
        w.empty(
            "site",
            &[
                ("name", format!("{}.end", dyad.name)),
                ("pos", numbers(&[0.0, 0.0, dyad.distal])),
            ],
        );
        w.end();
        w.end();
    }

    fn tree_body(&self, w: &mut XmlWriter, joint: &Joint) -> Result<(), ExportError> {
        let m = self.m;
        let child = joint.child;
        let (Some(body), Some(pose)) = (m.bodies.get(child), self.local.get(child)) else {
            return Err(ExportError::Invalid(format!(
                "joint `{}`: child is not a moving body",
                joint.name
            )));
        };
        w.start(
            "body",
            &[
                ("name", body.name.clone()),
                ("pos", numbers(&pose.translation)),
                ("quat", quaternion(&rotation(pose))),
            ],
        );
        let ri = body.inertia.as_ref().ok_or_else(|| {
            ExportError::Unsupported(format!("moving body `{}` has no inertia", body.name))
        })?;
        w.empty(
            "inertial",
            &inertial(
                ri,
                self.options.min_inertia,
                &format!("body `{}`", body.name),
            )?,
        );
        let els = elements(m, joint)?;
        for (k, (el, home)) in els.iter().enumerate() {
            let after = els
                .iter()
                .skip(k + 1)
                .fold(Pose::IDENTITY, |r, (e, h)| r.then(&e.pose(*h)));
            let axis = after.unrotate(el.axis);
            let coordinate = m.coordinates.get(el.coordinate).ok_or_else(|| {
                ExportError::Invalid(format!(
                    "joint `{}` uses coordinate {} of {}",
                    joint.name,
                    el.coordinate,
                    m.coordinates.len()
                ))
            })?;
            w.empty(
                "joint",
                &[
                    ("name", coordinate.name.clone()),
                    (
                        "type",
                        if el.rotation { "hinge" } else { "slide" }.to_string(),
                    ),
                    ("pos", numbers(&joint.child_point)),
                    ("axis", numbers(&axis)),
                    ("ref", number(*home)),
                ],
            );
        }
        w.empty(
            "geom",
            &[
                ("type", "sphere".to_string()),
                ("pos", numbers(&ri.com)),
                ("size", number(2.0 * self.options.limb_radius)),
            ],
        );
        self.sites(w, child);
        self.children(w, child)?;
        w.end();
        Ok(())
    }

    fn limb(
        &self,
        w: &mut XmlWriter,
        limb: &parakin_model::Limb,
        (axis, length): (Vector3<f64>, f64),
    ) {
        let floor = self.options.min_inertia;
        let link_inertia = |i: f64| numbers(&[i.max(floor), i.max(floor), floor]);
        let radius = number(self.options.limb_radius);
        w.start(
            "body",
            &[
                ("name", format!("{}.lower", limb.name)),
                ("pos", numbers(&limb.from.point)),
                ("quat", quaternion(&z_onto(&axis))),
            ],
        );
        w.empty(
            "inertial",
            &[
                ("pos", numbers(&[0.0, 0.0, limb.lower_link.com_distance])),
                ("mass", number(limb.lower_link.mass)),
                (
                    "diaginertia",
                    link_inertia(limb.lower_link.inertia_perpendicular),
                ),
            ],
        );
        w.empty(
            "joint",
            &[
                ("name", format!("{}.ball", limb.name)),
                ("type", "ball".to_string()),
                ("pos", "0 0 0".to_string()),
            ],
        );
        w.empty(
            "geom",
            &[
                ("type", "capsule".to_string()),
                ("fromto", numbers(&[0.0, 0.0, 0.0, 0.0, 0.0, 0.55 * length])),
                ("size", radius.clone()),
            ],
        );
        w.start(
            "body",
            &[
                ("name", format!("{}.upper", limb.name)),
                ("pos", numbers(&[0.0, 0.0, length])),
            ],
        );
        w.empty(
            "inertial",
            &[
                ("pos", numbers(&[0.0, 0.0, -limb.upper_link.com_distance])),
                ("mass", number(limb.upper_link.mass)),
                (
                    "diaginertia",
                    link_inertia(limb.upper_link.inertia_perpendicular),
                ),
            ],
        );
        w.empty(
            "joint",
            &[
                ("name", format!("{}.slide", limb.name)),
                ("type", "slide".to_string()),
                ("pos", "0 0 0".to_string()),
                ("axis", "0 0 1".to_string()),
                ("ref", number(length)),
            ],
        );
        w.empty(
            "geom",
            &[
                ("type", "capsule".to_string()),
                ("fromto", numbers(&[0.0, 0.0, 0.0, 0.0, 0.0, -0.5 * length])),
                ("size", number(0.7 * self.options.limb_radius)),
            ],
        );
        w.empty(
            "site",
            &[
                ("name", format!("{}.end", limb.name)),
                ("pos", "0 0 0".to_string()),
            ],
        );
        w.end();
        w.end();
    }

    fn write(&self) -> Result<String, ExportError> {
        let m = self.m;
        let o = self.options;
        let mut w = XmlWriter::new();
        w.comment(&format!(
            "{}: {} (exported by parakin; body frames are the model's, tree joint qpos = q, \
             limb slide qpos = limb length)",
            m.name, m.description
        ));
        w.start("mujoco", &[("model", m.name.clone())]);
        w.empty(
            "compiler",
            &[
                ("angle", "radian".to_string()),
                ("inertiafromgeom", "false".to_string()),
                ("autolimits", "true".to_string()),
            ],
        );
        w.start(
            "option",
            &[
                ("timestep", number(o.timestep)),
                ("gravity", numbers(&m.gravity)),
                ("integrator", o.integrator.mjcf_name().to_string()),
                ("solver", "Newton".to_string()),
                ("iterations", "100".to_string()),
                ("tolerance", "1e-12".to_string()),
                ("jacobian", "dense".to_string()),
            ],
        );
        w.empty("flag", &[("contact", "disable".to_string())]);
        w.end();
        w.start("default", &[]);
        w.empty(
            "geom",
            &[
                ("contype", "0".to_string()),
                ("conaffinity", "0".to_string()),
                ("rgba", "0.6 0.65 0.75 1".to_string()),
            ],
        );
        w.empty("site", &[("size", number(0.8 * o.limb_radius))]);
        w.end();
        w.start("custom", &[]);
        w.empty(
            "text",
            &[
                ("name", "parakin:mechanism".to_string()),
                ("data", m.name.clone()),
            ],
        );
        for (i, c) in m.coordinates.iter().enumerate() {
            w.empty(
                "text",
                &[
                    ("name", format!("parakin:coordinate:{i}")),
                    ("data", c.name.clone()),
                ],
            );
        }
        for (i, c) in m.coordinates.iter().enumerate() {
            w.empty(
                "numeric",
                &[
                    ("name", format!("parakin:range:{i}")),
                    ("size", "2".to_string()),
                    ("data", numbers(&c.range)),
                ],
            );
        }
        for (i, l) in m.limbs.iter().enumerate() {
            w.empty(
                "text",
                &[
                    ("name", format!("parakin:limb:{i}")),
                    ("data", l.name.clone()),
                ],
            );
        }
        for (i, d) in m.dyads.iter().enumerate() {
            w.empty(
                "text",
                &[
                    ("name", format!("parakin:dyad:{i}")),
                    ("data", d.name.clone()),
                ],
            );
            let z = d.zero;
            w.empty(
                "numeric",
                &[
                    ("name", format!("parakin:dyad_geometry:{i}")),
                    ("size", "6".to_string()),
                    (
                        "data",
                        numbers(&[d.proximal, d.distal, d.branch.sign(), z[0], z[1], z[2]]),
                    ),
                ],
            );
        }
        for (i, a) in m.actuators.iter().enumerate() {
            w.empty(
                "text",
                &[
                    ("name", format!("parakin:actuator:{i}")),
                    ("data", a.name.clone()),
                ],
            );
        }
        w.end();
        w.start("worldbody", &[]);
        self.sites(&mut w, 0);
        self.children(&mut w, 0)?;
        w.end();
        w.start("equality", &[]);
        for l in &m.limbs {
            w.empty(
                "connect",
                &[
                    ("name", l.name.clone()),
                    ("site1", format!("{}.end", l.name)),
                    ("site2", format!("{}.to", l.name)),
                    ("solref", numbers(&o.solref)),
                    ("solimp", numbers(&o.solimp)),
                ],
            );
        }
        for d in &m.dyads {
            w.empty(
                "connect",
                &[
                    ("name", d.name.clone()),
                    ("site1", format!("{}.end", d.name)),
                    ("site2", format!("{}.to", d.name)),
                    ("solref", numbers(&o.solref)),
                    ("solimp", numbers(&o.solimp)),
                ],
            );
        }
        w.end();
        w.start("actuator", &[]);
        for a in &m.actuators {
            // Plan::new checked what each actuator drives.
            let joint = match a.driven {
                Driven::Limb(l) => m.limbs.get(l).map(|l| format!("{}.slide", l.name)),
                Driven::Dyad(d) => m.dyads.get(d).map(|d| format!("{}.crank", d.name)),
                Driven::Coordinate(c) => m.coordinates.get(c).map(|c| c.name.clone()),
            }
            .ok_or_else(|| {
                ExportError::Invalid(format!(
                    "actuator #{} (`{}`) drives nothing that exists",
                    a.number, a.name
                ))
            })?;
            w.empty(
                "motor",
                &[
                    ("name", a.name.clone()),
                    ("joint", joint),
                    ("gear", "1".to_string()),
                ],
            );
        }
        w.end();
        w.end();
        w.finish()
    }
}

/// The MJCF model of `mechanism` (see the module documentation for the mapping).
pub fn mjcf(mechanism: &Mechanism, options: &MjcfOptions) -> Result<String, ExportError> {
    if !(options.timestep > 0.0 && options.min_inertia > 0.0) {
        return Err(ExportError::Invalid(
            "time step and inertia floor must be positive".into(),
        ));
    }
    if !mechanism.gravity.iter().all(|g| g.is_finite()) {
        return Err(ExportError::Invalid("gravity is not finite".into()));
    }
    let plan = Plan::new(mechanism, options)?;
    plan.check_names()?;
    plan.write()
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Isometry3, Point3, Quaternion, Translation3, Unit};
    use parakin_sim::evaluator::{Evaluator, Reference};

    /// An element of a parsed document.
    #[derive(Debug)]
    struct Node {
        name: String,
        attributes: Vec<(String, String)>,
        children: Vec<Node>,
    }

    impl Node {
        fn attr(&self, key: &str) -> Option<&str> {
            self.attributes
                .iter()
                .find(|(k, _)| k == key)
                .map(|(_, v)| v.as_str())
        }

        fn numbers(&self, key: &str) -> Vec<f64> {
            self.attr(key)
                .unwrap_or_else(|| panic!("<{}> has no `{key}`", self.name))
                .split_whitespace()
                .map(|x| x.parse().expect("a number"))
                .collect()
        }

        /// Every descendant named `name`, in document order.
        fn all<'a>(&'a self, name: &str, out: &mut Vec<&'a Node>) {
            for c in &self.children {
                if c.name == name {
                    out.push(c);
                }
                c.all(name, out);
            }
        }

        fn count(&self, name: &str) -> usize {
            let mut v = Vec::new();
            self.all(name, &mut v);
            v.len()
        }

        fn find(&self, name: &str, key: &str, value: &str) -> &Node {
            let mut v = Vec::new();
            self.all(name, &mut v);
            let hits: Vec<&Node> = v
                .into_iter()
                .filter(|n| n.attr(key) == Some(value))
                .collect();
            assert_eq!(hits.len(), 1, "<{name} {key}=\"{value}\">");
            hits[0]
        }
    }

    fn unescape(s: &str) -> Result<String, String> {
        let mut out = String::new();
        let mut rest = s;
        while let Some(i) = rest.find(['&', '<']) {
            out.push_str(&rest[..i]);
            if rest[i..].starts_with('<') {
                return Err(format!("raw `<` in `{s}`"));
            }
            let end = rest[i..].find(';').ok_or(format!("bare `&` in `{s}`"))? + i;
            let entity = &rest[i + 1..end];
            out.push(match entity {
                "amp" => '&',
                "lt" => '<',
                "gt" => '>',
                "quot" => '"',
                "apos" => '\'',
                e if e.starts_with('#') => e[1..]
                    .parse::<u32>()
                    .ok()
                    .and_then(char::from_u32)
                    .ok_or(format!("bad character reference &{e};"))?,
                e => return Err(format!("unknown entity &{e};")),
            });
            rest = &rest[end + 1..];
        }
        out.push_str(rest);
        Ok(out)
    }

    /// A minimal, strict XML parser for the writer's output: elements, attributes in
    /// double quotes, comments, whitespace between elements (no text content).
    fn parse(xml: &str) -> Result<Node, String> {
        let name_end = |s: &str| {
            s.find(|c: char| c.is_whitespace() || c == '>' || c == '/' || c == '=')
                .unwrap_or(s.len())
        };
        let mut stack = vec![Node {
            name: "#document".into(),
            attributes: vec![],
            children: vec![],
        }];
        let mut rest = xml.trim_start();
        while !rest.is_empty() {
            if let Some(r) = rest.strip_prefix("<!--") {
                let end = r.find("-->").ok_or("unterminated comment")?;
                if r[..end].contains("--") {
                    return Err("`--` inside a comment".into());
                }
                rest = &r[end + 3..];
            } else if let Some(r) = rest.strip_prefix("</") {
                let n = name_end(r);
                let name = &r[..n];
                let r = r[n..].trim_start();
                rest = r.strip_prefix('>').ok_or("bad end tag")?;
                let node = stack.pop().ok_or("unbalanced")?;
                if node.name != name {
                    return Err(format!("</{name}> closes <{}>", node.name));
                }
                stack.last_mut().ok_or("unbalanced")?.children.push(node);
            } else if let Some(r) = rest.strip_prefix('<') {
                let n = name_end(r);
                let mut node = Node {
                    name: r[..n].to_string(),
                    attributes: vec![],
                    children: vec![],
                };
                if node.name.is_empty() {
                    return Err("empty element name".into());
                }
                let mut r = &r[n..];
                loop {
                    r = r.trim_start();
                    if let Some(after) = r.strip_prefix("/>") {
                        stack.last_mut().ok_or("unbalanced")?.children.push(node);
                        rest = after;
                        break;
                    }
                    if let Some(after) = r.strip_prefix('>') {
                        stack.push(node);
                        rest = after;
                        break;
                    }
                    let k = name_end(r);
                    let key = r[..k].to_string();
                    let after = r[k..]
                        .strip_prefix("=\"")
                        .ok_or(format!("attribute `{key}` is not `key=\"value\"`"))?;
                    let end = after.find('"').ok_or("unterminated attribute")?;
                    if key.is_empty() || node.attributes.iter().any(|(x, _)| *x == key) {
                        return Err(format!("empty or duplicate attribute `{key}`"));
                    }
                    node.attributes.push((key, unescape(&after[..end])?));
                    r = &after[end + 1..];
                }
            } else {
                return Err(format!("text content at `{}`", &rest[..rest.len().min(20)]));
            }
            rest = rest.trim_start();
        }
        let mut doc = stack.pop().ok_or("unbalanced")?;
        if !stack.is_empty() || doc.children.len() != 1 {
            return Err("not exactly one root element, or an element left open".into());
        }
        Ok(doc.children.remove(0))
    }

    fn vec3(v: &[f64]) -> Vector3<f64> {
        Vector3::new(v[0], v[1], v[2])
    }

    /// World poses of every body and site of a parsed MJCF model, by MuJoCo's kinematics
    /// (bodies at pos/quat; each body's joints applied in order: a hinge rotates about its
    /// `pos` and `axis` in the current local frame by qpos − ref, a slide translates along
    /// its local axis by qpos − ref; balls at identity), with `qpos` for the named joints
    /// (the others at their ref).
    fn mujoco_poses(root: &Node, qpos: &[(String, f64)]) -> Vec<(String, Isometry3<f64>)> {
        fn walk(
            node: &Node,
            parent: Isometry3<f64>,
            qpos: &[(String, f64)],
            out: &mut Vec<(String, Isometry3<f64>)>,
        ) {
            for c in &node.children {
                match c.name.as_str() {
                    "body" => {
                        let q = if c.attr("quat").is_some() {
                            c.numbers("quat")
                        } else {
                            vec![1.0, 0.0, 0.0, 0.0]
                        };
                        let rot = UnitQuaternion::from_quaternion(Quaternion::new(
                            q[0], q[1], q[2], q[3],
                        ));
                        let mut pose = parent
                            * Isometry3::from_parts(
                                Translation3::from(vec3(&c.numbers("pos"))),
                                rot,
                            );
                        for j in c.children.iter().filter(|j| j.name == "joint") {
                            let name = j.attr("name").expect("named joint");
                            let kind = j.attr("type").expect("joint type");
                            if kind == "ball" {
                                continue;
                            }
                            let value = qpos
                                .iter()
                                .find(|(n, _)| n == name)
                                .map(|(_, v)| *v)
                                .unwrap_or(j.numbers("ref")[0]);
                            let delta = value - j.numbers("ref")[0];
                            let axis = vec3(&j.numbers("axis"));
                            let anchor_local = vec3(&j.numbers("pos"));
                            if kind == "hinge" {
                                let anchor = pose * Point3::from(anchor_local);
                                pose.rotation *= UnitQuaternion::from_axis_angle(
                                    &Unit::new_normalize(axis),
                                    delta,
                                );
                                pose.translation.vector =
                                    anchor.coords - pose.rotation * anchor_local;
                            } else {
                                assert_eq!(kind, "slide");
                                pose.translation.vector += pose.rotation * axis * delta;
                            }
                        }
                        out.push((c.attr("name").expect("named body").to_string(), pose));
                        walk(c, pose, qpos, out);
                    }
                    "site" => {
                        let at = parent * Point3::from(vec3(&c.numbers("pos")));
                        let p = Isometry3::translation(at.x, at.y, at.z);
                        out.push((format!("site:{}", c.attr("name").expect("named site")), p));
                    }
                    _ => {}
                }
            }
        }
        let mut out = Vec::new();
        let mut wb = Vec::new();
        root.all("worldbody", &mut wb);
        assert_eq!(wb.len(), 1, "one worldbody");
        walk(wb[0], Isometry3::identity(), qpos, &mut out);
        out
    }

    fn pose_of<'a>(poses: &'a [(String, Isometry3<f64>)], name: &str) -> &'a Isometry3<f64> {
        &poses
            .iter()
            .find(|(n, _)| n == name)
            .unwrap_or_else(|| panic!("no {name}"))
            .1
    }

    fn hexapod() -> Mechanism {
        let text = include_str!("../../../../model/specs/hexapod.toml");
        parakin_model::parse(text, "model/specs/hexapod.toml").expect("hexapod spec parses")
    }

    fn export(m: &Mechanism) -> Node {
        let xml = mjcf(m, &MjcfOptions::default()).expect("exports");
        parse(&xml).unwrap_or_else(|e| panic!("not well-formed XML: {e}\n{xml}"))
    }

    #[test]
    fn reference_export_has_every_element() {
        let m = parakin_model::reference();
        let root = export(&m);
        assert_eq!(root.name, "mujoco");
        assert_eq!(root.attr("model"), Some("three_platform"));
        // 4 tree bodies + 2 per limb; 5 tree joints + ball and slide per limb.
        assert_eq!(root.count("body"), 4 + 2 * 6);
        assert_eq!(root.count("joint"), 5 + 2 * 6);
        assert_eq!(root.count("connect"), 6);
        assert_eq!(root.count("motor"), 7);
        // Sites in the model (the <default> holds one more).
        assert_eq!(root.count("site"), 3 * 6 + 1);
        assert_eq!(root.count("inertial"), 4 + 2 * 6);
        let mut joints = Vec::new();
        root.all("joint", &mut joints);
        let names: Vec<&str> = joints.iter().filter_map(|j| j.attr("name")).collect();
        assert_eq!(&names[..5], ["beta", "phi", "s", "psi", "theta"]);
        let kinds: Vec<&str> = joints[..5].iter().filter_map(|j| j.attr("type")).collect();
        assert_eq!(kinds, ["hinge", "hinge", "slide", "hinge", "hinge"]);
        for kind in ["ball", "slide"] {
            let n = joints
                .iter()
                .filter(|j| j.attr("type") == Some(kind))
                .count();
            assert_eq!(n, 6 + usize::from(kind == "slide"), "{kind}");
        }
        let mut motors = Vec::new();
        root.all("motor", &mut motors);
        let targets: Vec<&str> = motors.iter().filter_map(|a| a.attr("joint")).collect();
        assert_eq!(
            targets,
            [
                "l3.slide", "l4.slide", "l5.slide", "l6.slide", "theta", "l1.slide", "l2.slide"
            ]
        );
        assert!(
            motors
                .iter()
                .all(|a| a.attr("gear") == Some("1") && a.attr("ctrlrange").is_none())
        );
        let mut option = Vec::new();
        root.all("option", &mut option);
        assert_eq!(option[0].numbers("gravity"), [0.0, 0.0, -9.81]);
        let mut flags = Vec::new();
        root.all("flag", &mut flags);
        assert_eq!(flags[0].attr("contact"), Some("disable"));
        // Zero axial inertias are floored, the rest passed through.
        let upr = root.find("body", "name", "upr_lower");
        let inertial = upr
            .children
            .iter()
            .find(|c| c.name == "inertial")
            .expect("inertial");
        assert_eq!(inertial.numbers("diaginertia"), [0.002, 0.002, 1e-8]);
        assert_eq!(inertial.numbers("pos"), [0.0, 0.0, 0.08]);
        let a = root.find("body", "name", "A");
        let inertial = a
            .children
            .iter()
            .find(|c| c.name == "inertial")
            .expect("inertial");
        assert_eq!(inertial.numbers("mass"), [6.0]);
        assert_eq!(inertial.numbers("diaginertia"), [0.15, 0.12, 0.26]);
    }

    #[test]
    fn home_pose_closes_every_loop_and_slides_start_at_the_limb_lengths() {
        let m = parakin_model::reference();
        let root = export(&m);
        let poses = mujoco_poses(&root, &[]);
        let lengths = Reference::default().actuator_coordinates(&m.home());
        for (i, a) in m.actuators.iter().enumerate() {
            let Driven::Limb(l) = a.driven else { continue };
            let name = &m.limbs[l].name;
            let end = pose_of(&poses, &format!("site:{name}.end"))
                .translation
                .vector;
            let to = pose_of(&poses, &format!("site:{name}.to"))
                .translation
                .vector;
            assert!((end - to).norm() < 1e-12, "{name}: {}", (end - to).norm());
            let slide = root.find("joint", "name", &format!("{name}.slide"));
            assert!(
                (slide.numbers("ref")[0] - lengths[i]).abs() < 1e-12,
                "{name}"
            );
        }
        for m in [hexapod()] {
            let root = export(&m);
            let poses = mujoco_poses(&root, &[]);
            for l in &m.limbs {
                let end = pose_of(&poses, &format!("site:{}.end", l.name))
                    .translation
                    .vector;
                let to = pose_of(&poses, &format!("site:{}.to", l.name))
                    .translation
                    .vector;
                assert!((end - to).norm() < 1e-12, "{}", l.name);
            }
        }
    }

    /// The MJCF tree, moved by MuJoCo's joint semantics with qpos = q, puts every body
    /// where the data model's chain does — also with non-zero home values (the `ref` and
    /// axis transformation) and for a free joint.
    #[test]
    fn mjcf_kinematics_match_the_model_at_any_configuration() {
        let mut tilted = parakin_model::reference();
        for (c, h) in tilted
            .coordinates
            .iter_mut()
            .zip([0.1, -0.15, 0.31, 0.07, 0.2])
        {
            c.home = h;
        }
        for m in [parakin_model::reference(), tilted, hexapod()] {
            let root = export(&m);
            for k in 0..4 {
                let q: Vec<f64> = m
                    .coordinates
                    .iter()
                    .enumerate()
                    .map(|(i, c)| {
                        let t = ((i * 7 + k * 3) % 11) as f64 / 10.0;
                        c.range[0] + t * (c.range[1] - c.range[0])
                    })
                    .collect();
                let named: Vec<(String, f64)> = m
                    .coordinates
                    .iter()
                    .zip(&q)
                    .map(|(c, v)| (c.name.clone(), *v))
                    .collect();
                let mj = mujoco_poses(&root, &named);
                let model = body_poses(&m, &q).expect("poses");
                for (b, body) in m.bodies.iter().enumerate().skip(1) {
                    let p = pose_of(&mj, &body.name);
                    let dr = (p.rotation.to_rotation_matrix().matrix()
                        - rotation(&model[b]).matrix())
                    .abs()
                    .max();
                    let dp = (p.translation.vector - Vector3::from(model[b].translation)).norm();
                    assert!(
                        dr < 1e-12 && dp < 1e-12,
                        "{} body {}: {dr} {dp}",
                        m.name,
                        body.name
                    );
                }
            }
        }
    }

    #[test]
    fn body_poses_give_the_kernels_limb_lengths() {
        let m = parakin_model::reference();
        let kernels = Reference::default();
        for k in 0..5 {
            let t = k as f64 / 4.0;
            let q = [
                0.2 - 0.4 * t,
                -0.15 + 0.3 * t * t,
                0.26 + 0.08 * t,
                0.1 - 0.3 * t,
                0.3 * t,
            ];
            let poses = body_poses(&m, &q).expect("poses");
            let lengths = kernels.actuator_coordinates(&q);
            for (i, a) in m.actuators.iter().enumerate() {
                let Driven::Limb(l) = a.driven else { continue };
                let limb = &m.limbs[l];
                let from = Vector3::from(poses[limb.from.body].apply(limb.from.point));
                let to = Vector3::from(poses[limb.to.body].apply(limb.to.point));
                assert!(
                    ((to - from).norm() - lengths[i]).abs() < 1e-13,
                    "{}",
                    limb.name
                );
            }
        }
    }

    #[test]
    fn free_joint_and_full_inertia() {
        let m = hexapod();
        let root = export(&m);
        assert_eq!(root.count("body"), 1 + 2 * 7);
        assert_eq!(root.count("connect"), 7);
        let platform = root.find("body", "name", "platform");
        let kinds: Vec<&str> = platform
            .children
            .iter()
            .filter(|c| c.name == "joint")
            .filter_map(|j| j.attr("type"))
            .collect();
        assert_eq!(
            kinds,
            ["slide", "slide", "slide", "hinge", "hinge", "hinge"]
        );
        let inertial = platform
            .children
            .iter()
            .find(|c| c.name == "inertial")
            .expect("inertial");
        assert_eq!(
            inertial.numbers("fullinertia"),
            [0.3, 0.32, 0.5, 0.01, -0.004, 0.006]
        );
    }

    #[test]
    fn names_are_escaped() {
        let mut m = parakin_model::reference();
        let weird = "B\"<&>'\n x";
        m.bodies[3].name = weird.to_string();
        m.limbs[0].name = "l&3".to_string();
        let xml = mjcf(&m, &MjcfOptions::default()).expect("exports");
        assert!(!xml.contains(weird) && !xml.contains("l&3"));
        let root = parse(&xml).expect("well-formed");
        root.find("body", "name", weird);
        root.find("connect", "name", "l&3");
        root.find("joint", "name", "l&3.slide");
    }

    #[test]
    fn bad_mechanisms_are_refused_with_a_reason() {
        let mut clash = parakin_model::reference();
        clash.bodies[1].name = "l3.lower".into();
        let err = mjcf(&clash, &MjcfOptions::default()).expect_err("clash");
        assert!(err.to_string().contains("l3.lower"), "{err}");

        let mut world = parakin_model::reference();
        world.bodies[2].name = "world".into();
        assert!(mjcf(&world, &MjcfOptions::default()).is_err());

        let mut degenerate = parakin_model::reference();
        // l1 ends where it starts at home: A1 moved onto C1.
        let home = body_poses(&degenerate, &degenerate.home()).expect("poses");
        let limb = &degenerate.limbs[4];
        let c1 = Vector3::from(home[limb.from.body].apply(limb.from.point));
        let to = home[limb.to.body];
        let on_a = to.unrotate((c1 - Vector3::from(to.translation)).into());
        degenerate.limbs[4].to.point = on_a;
        let err = mjcf(&degenerate, &MjcfOptions::default()).expect_err("degenerate");
        assert!(err.to_string().contains("l1"), "{err}");

        let mut negative = parakin_model::reference();
        if let Some(i) = negative.bodies[4].inertia.as_mut() {
            i.mass = -1.0;
        }
        assert!(matches!(
            mjcf(&negative, &MjcfOptions::default()),
            Err(ExportError::Invalid(_))
        ));
    }

    #[test]
    fn a_massless_body_gets_the_floor_as_its_mass() {
        let mut massless = parakin_model::reference();
        let floor = MjcfOptions::default().min_inertia;
        if let Some(i) = massless.bodies[4].inertia.as_mut() {
            i.mass = 0.0;
        }
        let xml = mjcf(&massless, &MjcfOptions::default()).expect("a massless body exports");
        assert!(
            xml.contains(&format!("mass=\"{}\"", number(floor))),
            "{xml}"
        );
    }
}
