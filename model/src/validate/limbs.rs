//! The limbs: length limbs and dyads, each joining two different bodies with links of
//! physical mass and inertia; a dyad driven from the base, its `zero` perpendicular to its
//! axis, and at home within reach of its far point and away from the fold.

use super::validator::Validator;
use crate::mechanism::{
    Attachment, Body, Coordinate, CrankLink, Driven, Dyad, Joint, Limb, LimbLink,
};
use crate::resolve::{DDyad, DLimbKind, DLink, Draft};
use crate::tree_kinematics::tree_poses;

/// The spec's limbs, as the mechanism's length limbs and dyads.
pub(super) struct Limbs {
    /// The length limbs, in spec order.
    pub(super) limbs: Vec<Limb>,
    /// The dyads, in spec order.
    pub(super) dyads: Vec<Dyad>,
    /// `index[i]` is what the spec's limb `i` became.
    pub(super) index: Vec<Driven>,
}

/// Length limbs and dyads, each in spec order; `remap` maps the spec's bodies to the
/// mechanism's.
#[allow(clippy::indexing_slicing)]
pub(super) fn limbs(v: &mut Validator, d: &Draft, remap: &[usize]) -> Limbs {
    let mut limbs = Vec::with_capacity(d.limbs.len());
    let mut dyads = Vec::new();
    let mut limb_index: Vec<Driven> = Vec::with_capacity(d.limbs.len());
    for l in &d.limbs {
        if l.from.0.body == l.to.0.body {
            v.diags.error_hint(
                l.to.1.clone(),
                format!(
                    "limb `{}` has both ends on body `{}`",
                    l.name.name, d.bodies[l.to.0.body].name.name
                ),
                "a limb connects two different bodies",
            );
        }
        let from = Attachment {
            body: remap[l.from.0.body],
            point: l.from.0.at,
        };
        let to = Attachment {
            body: remap[l.to.0.body],
            point: l.to.0.at,
        };
        match &l.kind {
            DLimbKind::Length {
                end_joints,
                lower,
                upper,
            } => {
                limb_index.push(Driven::Limb(limbs.len()));
                let lower = v.link(&l.name.name, "lower", lower);
                let upper = v.link(&l.name.name, "upper", upper);
                if let (Some(lower_link), Some(upper_link)) = (lower, upper) {
                    limbs.push(Limb {
                        name: l.name.name.clone(),
                        from,
                        to,
                        end_joints: *end_joints,
                        lower_link,
                        upper_link,
                    });
                }
            }
            DLimbKind::Dyad(dy) => {
                limb_index.push(Driven::Dyad(dyads.len()));
                if from.body != 0 {
                    v.diags.error_hint(
                        l.from.1.clone(),
                        format!(
                            "the driven joint of dyad `{}` is on the moving body `{}`",
                            l.name.name, d.bodies[l.from.0.body].name.name
                        ),
                        "a dyad's `from` point is on the fixed body: its motor is on the base",
                    );
                }
                if let Some(dyad) = dyad(v, &l.name.name, from, to, dy) {
                    dyads.push(dyad);
                }
            }
        }
    }
    Limbs {
        limbs,
        dyads,
        index: limb_index,
    }
}

/// Each dyad's home: its far point P at home within reach and away from the fold; run
/// once everything else is valid, for the pose at home needs the whole tree.
#[allow(clippy::indexing_slicing)]
pub(super) fn check_dyad_homes(
    v: &mut Validator,
    d: &Draft,
    coordinates: &[Coordinate],
    bodies: &[Body],
    joints: &[Joint],
    dyads: &[Dyad],
) {
    let home: Vec<f64> = coordinates.iter().map(|c| c.home).collect();
    let poses = match tree_poses(joints, bodies, &home) {
        Ok(poses) => poses,
        Err(e) => {
            // The passes before report every fault of the tree, and this one runs only
            // when they found none.
            v.diags
                .error(0..0, format!("internal error: the tree at home: {e}"));
            return;
        }
    };
    let dyad_specs = d
        .limbs
        .iter()
        .filter(|l| matches!(l.kind, DLimbKind::Dyad(_)));
    for (dy, l) in dyads.iter().zip(dyad_specs) {
        let p = poses[dy.to.body].apply(dy.to.point);
        let margin = dy.margin(p);
        let dist = (0..3)
            .map(|i| (p[i] - dy.from.point[i]).powi(2))
            .sum::<f64>()
            .sqrt();
        let (a, b) = (dy.proximal, dy.distal);
        if margin < 0.0 {
            v.diags.error_hint(
                l.name.span.clone(),
                format!(
                    "at home, dyad `{}` cannot reach its far point: |P − B| = {dist:.6} m, \
                     its reach is [{:.6}, {:.6}] m (|a − b|, a + b) and the circle of the \
                     crank tip misses the sphere of radius b = {b} about P",
                    l.name.name,
                    (a - b).abs(),
                    a + b
                ),
                "change `proximal`, `distal`, the points or the home coordinates",
            );
        } else if margin < Dyad::FOLD_MARGIN {
            v.diags.error_hint(
                l.name.span.clone(),
                format!(
                    "at home, dyad `{}` is at its own singularity: the crank and the distal \
                     link are aligned (in one plane with the axis), θ(q) has no derivative",
                    l.name.name
                ),
                "choose a home where the crank and the distal link make an angle",
            );
        }
    }
}

/// A dyad from its resolved fields: unit axis and zero direction (perpendicular), positive
/// lengths, non-negative masses and inertias; `None` after an error.
fn dyad(
    v: &mut Validator,
    name: &str,
    from: Attachment,
    to: Attachment,
    dy: &DDyad,
) -> Option<Dyad> {
    let axis = v.unit(&dy.axis);
    let zero = v.unit(&dy.zero);
    let mut ok = v.positive(&format!("proximal length of dyad `{name}`"), &dy.proximal)
        & v.positive(&format!("distal length of dyad `{name}`"), &dy.distal);
    ok &= v.non_negative(
        &format!("proximal link mass of dyad `{name}`"),
        &dy.crank.mass,
    ) & v.non_negative(
        &format!("proximal link inertia of dyad `{name}`"),
        &dy.crank.inertia,
    );
    let distal_link = v.link(name, "distal", &dy.distal_link);
    let (axis, zero) = (axis?, zero?);
    let cos = axis.iter().zip(&zero).map(|(a, z)| a * z).sum::<f64>();
    if cos.abs() > 1e-9 {
        v.diags.error_hint(
            dy.zero.span.clone(),
            format!(
                "`zero` of dyad `{name}` is not perpendicular to its `axis`: the angle between \
                 them is {:.6}°",
                cos.clamp(-1.0, 1.0).acos().to_degrees()
            ),
            "`zero` is the crank's direction at θ = 0, in the plane the crank turns in",
        );
        ok = false;
    }
    let distal_link = distal_link?;
    ok.then(|| Dyad {
        name: name.to_string(),
        from,
        to,
        axis,
        zero,
        proximal: dy.proximal.v,
        distal: dy.distal.v,
        branch: dy.branch,
        joints: dy.joints.0,
        proximal_link: CrankLink {
            mass: dy.crank.mass.v,
            com_distance: dy.crank.com.v,
            inertia: dy.crank.inertia.v,
        },
        distal_link,
    })
}

impl Validator<'_, '_> {
    fn link(&mut self, limb: &str, which: &str, l: &DLink) -> Option<LimbLink> {
        let ok = self.non_negative(&format!("{which} link mass of limb `{limb}`"), &l.mass)
            & self.non_negative(
                &format!("{which} link inertia_perpendicular of limb `{limb}`"),
                &l.inertia,
            );
        ok.then_some(LimbLink {
            mass: l.mass.v,
            com_distance: l.com.v,
            inertia_perpendicular: l.inertia.v,
        })
    }
}
