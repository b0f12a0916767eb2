//! Name and parameter resolution: turns the [`raw`](crate::raw) spec into a [`Draft`], in
//! which every parameter and value is a number and every reference an index, still carrying
//! the spans [`validate`](crate::validate) needs for its diagnostics.
//!
//! Parameters are evaluated in dependency order (declaration order does not matter); cycles
//! and unknown names are errors. Everything this phase finds is reported together; an item
//! that depends on one already in error is skipped silently, so one mistake gives one
//! diagnostic.
//!
//! The [`draft`] is what this phase produces; the `resolver` is the state every step
//! shares. [`names`] declares and looks up the names of each kind of item, [`values`]
//! turns numbers, expressions and lists into checked values, [`parameters`] evaluates the
//! `[parameters]`, and [`items`] resolves each kind of item (coordinates, bodies and
//! points, joints, limbs, drives, actuators) in that order, the order [`Resolver::spec`]
//! walks the spec in.

mod draft;
mod items;
mod names;
mod parameters;
mod resolver;
mod values;

use std::collections::HashMap;

use crate::diagnostic::{Diags, Source};
use crate::raw;
pub(crate) use draft::*;
use names::named;
use resolver::Resolver;
pub(crate) use values::{map_span, text_base};

/// Resolves a parsed spec; `Err` with every problem this phase found.
pub(crate) fn resolve(spec: &raw::Spec, source: &Source) -> Result<Draft, Diags> {
    let mut r = Resolver {
        source,
        diags: Diags::default(),
        params: HashMap::new(),
        param_names: Vec::new(),
    };
    let draft = r.spec(spec);
    match draft {
        Some(draft) if r.diags.is_empty() => Ok(draft),
        Some(_) => Err(r.diags),
        None => {
            if r.diags.is_empty() {
                // Every failure reports before it returns `None`; keep the error visible
                // should one ever not.
                r.diags.error(
                    0..0,
                    "internal error: resolution failed without a diagnostic",
                );
            }
            Err(r.diags)
        }
    }
}

impl Resolver<'_, '_> {
    /// The whole spec: the parameters first (every value may use them), then the items,
    /// each kind after those it refers to.
    fn spec(&mut self, spec: &raw::Spec) -> Option<Draft> {
        let parameters = self.parameters(&spec.parameters);

        let m = spec.mechanism.get_ref();
        let gravity = self.vector::<3>("gravity", &m.gravity);

        let (coordinate_ns, coordinates) = self.coordinates(spec);
        let (body_ns, bodies) = self.bodies(spec);
        let (point_ns, points) = self.points(spec, &body_ns);
        let joints = self.joints(spec, &body_ns, &coordinate_ns);
        let (limb_ns, limbs) = self.limbs(spec, &point_ns, &points);
        let (drive_ns, drives) = self.drives(spec);
        let actuators = self.actuators(spec, &limb_ns, &coordinate_ns, &drive_ns);
        let end_effector = match &m.end_effector {
            None => Some(None),
            Some(name) => self.lookup(&body_ns, name).map(Some),
        };
        let drives: Option<Vec<DDrive>> = drives.into_iter().collect();

        Some(Draft {
            name: named(&m.name),
            description: m.description.clone().unwrap_or_default(),
            gravity: gravity?,
            parameters: parameters?,
            coordinates,
            bodies,
            joints,
            limbs,
            points: spec
                .points
                .0
                .iter()
                .zip(&points)
                .filter_map(|((key, _), p)| p.clone().map(|p| (key.get_ref().to_string(), p)))
                .collect(),
            drives: drives?,
            actuators: actuators?,
            end_effector: end_effector?,
            whole: m.name.span(),
        })
    }
}
