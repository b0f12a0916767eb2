//! Validation: the checks that need the whole resolved spec (the kinematic tree, coordinate
//! use, actuator numbering) and the physical ranges of values; builds the [`Mechanism`].
//!
//! Bodies are reindexed so that the fixed body is 0 (the others keep spec order) and joints
//! are ordered parent before child (spec order where the tree allows).
//!
//! One pass per concern, in this order, each reporting into the one [`Diags`] of the
//! `validator` they share: the mechanism's name and sizes ([`names`]), the
//! [`coordinates`], the [`bodies`], the joint [`tree`], the [`limbs`] and dyads (the dyads'
//! poses at home checked once all else is valid, by the
//! [`tree_kinematics`](crate::tree_kinematics)), the [`drives`] and the
//! [`actuators`]; [`build`] assembles the [`Mechanism`] from what they return.
//!
//! The passes index the draft's lists with the indices resolution gave them: a reference's
//! `index` is the position of the named item in its own list (bodies, joints, coordinates,
//! points), and the per-body and per-joint vectors here have those lists' lengths. An
//! invariant of resolution, whatever the spec says (the seeded mutations of
//! tests/robustness.rs and the fuzzer exercise it); the functions that rely on it carry
//! `#[allow(clippy::indexing_slicing)]`.

mod actuators;
mod bodies;
mod coordinates;
mod drives;
mod limbs;
mod names;
mod tree;
mod validator;

use crate::diagnostic::{Diags, Source, Span};
use crate::mechanism::{Attachment, Mechanism, NamedPoint, SpecLocations};
use crate::resolve::Draft;
use validator::Validator;

/// Validates a draft and builds the mechanism; `Err` with every problem found.
pub(crate) fn validate(d: Draft, source: &Source) -> Result<Mechanism, Diags> {
    let mut v = Validator {
        source,
        diags: Diags::default(),
    };
    let mechanism = build(&mut v, d);
    match mechanism {
        Some(m) if v.diags.is_empty() => Ok(m),
        _ => {
            if v.diags.is_empty() {
                // Every failure reports before it returns `None`; keep it visible should
                // one ever not.
                v.diags.error(
                    0..0,
                    "internal error: validation failed without a diagnostic",
                );
            }
            Err(v.diags)
        }
    }
}

/// Runs the passes in order and assembles the mechanism from their results.
fn build(v: &mut Validator, d: Draft) -> Option<Mechanism> {
    names::mechanism_name(v, &d);
    names::sizes(v, &d);
    let coordinates = coordinates::coordinates(v, &d);
    let order = bodies::BodyOrder::new(v, &d);
    let bodies = bodies::bodies(v, &d, &order);
    let joints = tree::joints(v, &d, &order);
    let limbs = limbs::limbs(v, &d, &order.remap);
    if v.diags.is_empty() {
        limbs::check_dyad_homes(v, &d, &coordinates, &bodies, &joints, &limbs.dyads);
    }
    let drives = drives::drives(v, &d);
    let actuators = actuators::actuators(v, &d, coordinates.len(), &limbs.index, &drives);
    let end_effector = tree::end_effector(v, &d, &order.remap, bodies.len(), &joints);
    let locations = locations(v, &d, &order.order);
    let remap = order.remap;
    Some(Mechanism {
        name: d.name.name,
        description: d.description,
        parameters: d.parameters,
        coordinates,
        bodies,
        joints,
        limbs: limbs.limbs,
        dyads: limbs.dyads,
        actuators,
        points: d
            .points
            .iter()
            .filter_map(|(name, p)| {
                Some(NamedPoint {
                    name: name.clone(),
                    at: Attachment {
                        body: *remap.get(p.body)?,
                        point: p.at,
                    },
                })
            })
            .collect(),
        gravity: d.gravity,
        end_effector,
        locations,
    })
}

/// Where the spec wrote each item, in the mechanism's order: `order[i]` is the spec index
/// of body `i`, the actuators by number.
#[allow(clippy::indexing_slicing)]
fn locations(v: &Validator, d: &Draft, order: &[usize]) -> SpecLocations {
    SpecLocations {
        file: v.source.name.clone(),
        text: std::sync::Arc::from(v.source.text),
        coordinates: d.coordinates.iter().map(|c| c.name.span.clone()).collect(),
        bodies: order
            .iter()
            .map(|&i| d.bodies[i].name.span.clone())
            .collect(),
        actuators: {
            let mut spans: Vec<(i64, Span)> =
                d.actuators.iter().map(|a| a.number.clone()).collect();
            spans.sort_by_key(|(number, _)| *number);
            spans.into_iter().map(|(_, span)| span).collect()
        },
        whole: d.name.span.clone(),
    }
}
