//! The `[[actuator]]`s: each drives one limb or one coordinate (and nothing is driven
//! twice), with a role, a limit, an optional drive and an optional stroke.

use std::collections::HashMap;

use crate::diagnostic::Span;
use crate::mechanism::{Driven, Role};
use crate::raw;
use crate::resolve::draft::DActuator;
use crate::resolve::names::{Namespace, named};
use crate::resolve::resolver::Resolver;

impl Resolver<'_, '_> {
    /// The actuators, in spec order; `None` if one is in error. `limbs`, `coordinates` and
    /// `drives` are the namespaces they refer to.
    pub(in crate::resolve) fn actuators(
        &mut self,
        spec: &raw::Spec,
        limbs: &Namespace,
        coordinates: &Namespace,
        drives: &Namespace,
    ) -> Option<Vec<DActuator>> {
        let mut names = Namespace::new("actuator", "actuators");
        // What each limb/coordinate is driven by: (number, span of the reference).
        let mut driven_by: HashMap<(bool, usize), (i64, Span)> = HashMap::new();
        let key = |d: &Driven| match *d {
            // Resolution refers to every limb by its spec index; validation splits them.
            Driven::Limb(i) | Driven::Dyad(i) => (true, i),
            Driven::Coordinate(i) => (false, i),
        };
        let mut out = Vec::new();
        let mut ok = true;
        for (i, a) in spec.actuator.iter().enumerate() {
            let a = a.get_ref();
            let number = *a.number.get_ref();
            let driven = match (&a.limb, &a.coordinate) {
                (Some(_), Some(c)) => {
                    self.diags.error_hint(
                        c.span(),
                        format!("actuator #{number} has both `limb` and `coordinate`"),
                        "an actuator drives exactly one limb or one coordinate",
                    );
                    None
                }
                (None, None) => {
                    self.diags.error_hint(
                        a.number.span(),
                        format!("actuator #{number} drives nothing"),
                        "give it `limb = \"...\"` or `coordinate = \"...\"`",
                    );
                    None
                }
                (Some(l), None) => self.lookup(limbs, l).map(|r| (Driven::Limb(r.index), l)),
                (None, Some(c)) => self
                    .lookup(coordinates, c)
                    .map(|r| (Driven::Coordinate(r.index), c)),
            };
            let mut driven_twice = false;
            if let Some((d, reference)) = &driven {
                if let Some((other, first)) = driven_by.get(&key(d)) {
                    let line = self.source.line(first.start);
                    self.diags.error_hint(
                        reference.span(),
                        format!(
                            "`{}` is already driven by actuator #{other}",
                            reference.get_ref()
                        ),
                        format!("actuator #{other} is at line {line}; each limb or coordinate has at most one actuator"),
                    );
                    driven_twice = true;
                } else {
                    driven_by.insert(key(d), (number, reference.span()));
                }
            }
            let name = match (&a.name, &driven) {
                (Some(n), _) => Some(n.clone()),
                (None, Some((_, reference))) => Some((*reference).clone()),
                (None, None) => None,
            };
            if let (Some(name), false) = (&name, driven_twice) {
                self.declare(&mut names, name, i);
            }
            let role = self.choice(
                "role",
                &a.role,
                &[("position", Role::Position), ("force", Role::Force)],
            );
            let limit = self.num(&a.limit);
            let drive = match &a.drive {
                None => Some(None),
                Some(d) => self.lookup(drives, d).map(|r| Some(r.index)),
            };
            let stroke = self.interval("stroke", a.stroke.as_ref());
            match (driven, name, role, limit, drive, stroke) {
                (
                    Some((driven, _)),
                    Some(name),
                    Some(role),
                    Some(limit),
                    Some(drive),
                    Some(stroke),
                ) => out.push(DActuator {
                    number: (number, a.number.span()),
                    name: named(&name),
                    driven,
                    role,
                    role_span: a.role.span(),
                    limit,
                    drive,
                    stroke,
                }),
                _ => ok = false,
            }
        }
        ok.then_some(out)
    }
}
