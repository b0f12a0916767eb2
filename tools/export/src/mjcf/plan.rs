//! The plan of an export: everything the writer needs — the bodies' home poses relative
//! to their tree parents, each limb's home axis and length, each dyad's home angle and
//! frames — computed and checked before the first byte is written, and the MuJoCo names
//! checked for clashes.

use super::options::MjcfOptions;
use crate::ExportError;
use nalgebra::{Matrix3, Rotation3, Vector3};
use parakin_model::tree_kinematics::{RigidTransform, body_poses, joint_motions, joint_pose};
use parakin_model::{Driven, ElementaryMotion, Joint, Mechanism};
use std::collections::HashSet;

/// The elementary motions of `joint`, in the order MuJoCo applies its scalar joints, each
/// with its coordinate's home value.
pub(super) fn elements(
    m: &Mechanism,
    joint: &Joint,
) -> Result<Vec<(ElementaryMotion, f64)>, ExportError> {
    // joint_motions checked every coordinate against the mechanism's.
    let home = |c: usize| m.coordinates.get(c).map_or(f64::NAN, |c| c.home);
    Ok(joint_motions(joint, m.dof())?
        .into_iter()
        .map(|e| (e, home(e.coordinate)))
        .collect())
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
pub(super) struct Plan<'a> {
    pub(super) m: &'a Mechanism,
    pub(super) options: &'a MjcfOptions,
    /// Home pose of each body relative to its tree parent (index 0 unused).
    pub(super) local: Vec<RigidTransform>,
    /// Per limb: the home axis in the `from` body's frame and the home length.
    pub(super) limb_axis: Vec<(Vector3<f64>, f64)>,
    /// Per dyad: θ at home and the crank's home frame (x along the crank, z along the
    /// axis; base frame), and the distal link's home direction in that frame.
    pub(super) dyad_home: Vec<(f64, Rotation3<f64>, Vector3<f64>)>,
}

impl<'a> Plan<'a> {
    /// The plan of `m`'s export with `options`; an error for what MuJoCo cannot express.
    pub(super) fn new(m: &'a Mechanism, options: &'a MjcfOptions) -> Result<Self, ExportError> {
        let home = m.home();
        let world = body_poses(m, &home)?;
        // body_poses checked every joint's child.
        let mut local = vec![RigidTransform::IDENTITY; m.bodies.len()];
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

    /// An error where two MuJoCo elements of one kind would have the same name.
    pub(super) fn check_names(&self) -> Result<(), ExportError> {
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
}
