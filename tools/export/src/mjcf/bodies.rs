//! The body tree of the document: each tree body with its inertial, its joints (one per
//! coordinate) and its sites, each limb's two bodies and each dyad's crank and distal link
//! nested in the body they start on.

use super::plan::{Plan, elements};
use crate::{ExportError, XmlWriter, number, numbers};
use nalgebra::{Matrix3, Rotation3, SymmetricEigen, UnitQuaternion, Vector3};
use parakin_model::tree_kinematics::RigidTransform;
use parakin_model::{Joint, RigidInertia};

/// The rotation of a body pose as nalgebra's.
pub(super) fn rotation(pose: &RigidTransform) -> Rotation3<f64> {
    // nalgebra reads nested arrays as columns: the transpose of the rows.
    Rotation3::from_matrix_unchecked(Matrix3::from(pose.rotation).transpose())
}

fn quaternion(r: &Rotation3<f64>) -> String {
    let q = UnitQuaternion::from_rotation_matrix(r);
    numbers(&[q.w, q.i, q.j, q.k])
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

impl Plan<'_> {
    /// Sites of the limb ends (and the dyads' far points) that lie on body `b`.
    pub(super) fn sites(&self, w: &mut XmlWriter, b: usize) {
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
    pub(super) fn children(&self, w: &mut XmlWriter, b: usize) -> Result<(), ExportError> {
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

    /// A tree body, written at its home pose relative to its parent, with its inertial,
    /// one MuJoCo joint per coordinate of its joint and what hangs off it.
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
                .fold(RigidTransform::IDENTITY, |r, (e, h)| r.then(&e.pose(*h)));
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

    /// A limb: its lower link on a ball joint at the `from` point, z along the limb at
    /// home, and in it the upper link on a slide along z (`ref` = the home length), site
    /// `l.end` at its end.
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
}
