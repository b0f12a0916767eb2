//! The `[[limb]]`s: length limbs (two end joints and two links, or the `[limb_links]`
//! defaults) and dyads (a crank driven at a revolute joint and a distal link), each between
//! two points, and without the other kind's fields.

use crate::diagnostic::Span;
use crate::mechanism::{Branch, EndJoint};
use crate::raw;
use crate::resolve::draft::{DCrank, DDyad, DLimb, DLimbKind, DLink, DPoint, Ref};
use crate::resolve::names::{Namespace, named};
use crate::resolve::resolver::Resolver;

impl Resolver<'_, '_> {
    /// The limbs that resolved, and the namespace of all their names; `points` are the
    /// points by index in `point_ns`, `None` where in error.
    pub(in crate::resolve) fn limbs(
        &mut self,
        spec: &raw::Spec,
        point_ns: &Namespace,
        points: &[Option<DPoint>],
    ) -> (Namespace, Vec<DLimb>) {
        let default_lower = spec.limb_links.as_ref().and_then(|l| l.lower.as_ref());
        let default_upper = spec.limb_links.as_ref().and_then(|l| l.upper.as_ref());
        let default_lower = default_lower.map(|l| self.link(l.get_ref()));
        let default_upper = default_upper.map(|l| self.link(l.get_ref()));
        let mut limb_ns = Namespace::new("limb", "limbs");
        let mut limbs = Vec::new();
        for (i, l) in spec.limb.iter().enumerate() {
            let span = l.span();
            let l = l.get_ref();
            self.declare(&mut limb_ns, &l.name, i);
            let from = self.lookup(point_ns, &l.from);
            let to = self.lookup(point_ns, &l.to);
            let dyad = match &l.kind {
                None => Some(false),
                Some(kind) => self.choice("limb kind", kind, &[("length", false), ("dyad", true)]),
            };
            let kind = match dyad {
                Some(false) => self.length_limb(l, &default_lower, &default_upper),
                Some(true) => self.dyad(l, span).map(DLimbKind::Dyad),
                None => None,
            };
            let end = |r: Ref| points.get(r.index).cloned().flatten().map(|p| (p, r.span));
            let from = from.and_then(end);
            let to = to.and_then(end);
            if let (Some(from), Some(to), Some(kind)) = (from, to, kind) {
                limbs.push(DLimb {
                    name: named(&l.name),
                    from,
                    to,
                    kind,
                });
            }
        }
        (limb_ns, limbs)
    }

    /// The fields of a length limb; reports the fields of a dyad.
    fn length_limb(
        &mut self,
        l: &raw::Limb,
        default_lower: &Option<Option<DLink>>,
        default_upper: &Option<Option<DLink>>,
    ) -> Option<DLimbKind> {
        let foreign = [
            ("axis", l.axis.as_ref().map(|v| v.span())),
            ("zero", l.zero.as_ref().map(|v| v.span())),
            ("proximal", l.proximal.as_ref().map(|v| v.span())),
            ("distal", l.distal.as_ref().map(|v| v.span())),
            ("branch", l.branch.as_ref().map(|v| v.span())),
            ("proximal_link", l.proximal_link.as_ref().map(|v| v.span())),
            ("distal_link", l.distal_link.as_ref().map(|v| v.span())),
        ];
        let mut ok = true;
        for (field, at) in foreign {
            if let Some(at) = at {
                self.diags.error_hint(
                    at,
                    format!("a length limb has no `{field}`"),
                    format!(
                        "`{field}` belongs to a dyad: add `kind = \"dyad\"` to limb `{}`",
                        l.name.get_ref()
                    ),
                );
                ok = false;
            }
        }
        let ends = self.end_joints(l);
        let lower = self.limb_link(l, "lower", &l.lower_link, default_lower);
        let upper = self.limb_link(l, "upper", &l.upper_link, default_upper);
        let (end_joints, lower, upper) = (ends?, lower?, upper?);
        ok.then_some(DLimbKind::Length {
            end_joints,
            lower,
            upper,
        })
    }

    /// The fields of a dyad limb; reports missing ones and those of a length limb.
    fn dyad(&mut self, l: &raw::Limb, span: Span) -> Option<DDyad> {
        let name = l.name.get_ref();
        let mut ok = true;
        for (field, at) in [
            ("lower_link", l.lower_link.as_ref().map(|v| v.span())),
            ("upper_link", l.upper_link.as_ref().map(|v| v.span())),
        ] {
            if let Some(at) = at {
                self.diags.error_hint(
                    at,
                    format!("a dyad limb has no `{field}`"),
                    "a dyad's links are `proximal_link = { mass, com, inertia }` and \
                     `distal_link = { mass, com, inertia_perpendicular }`",
                );
                ok = false;
            }
        }
        let missing: Vec<&str> = [
            ("axis", l.axis.is_none()),
            ("zero", l.zero.is_none()),
            ("proximal", l.proximal.is_none()),
            ("distal", l.distal.is_none()),
            ("branch", l.branch.is_none()),
            ("proximal_link", l.proximal_link.is_none()),
            ("distal_link", l.distal_link.is_none()),
        ]
        .iter()
        .filter(|(_, m)| *m)
        .map(|(f, _)| *f)
        .collect();
        if !missing.is_empty() {
            self.diags.error_hint(
                span,
                format!("dyad limb `{name}` is missing `{}`", missing.join("`, `")),
                "a dyad takes `axis`, `zero`, `proximal`, `distal`, `branch`, \
                 `proximal_link` and `distal_link`",
            );
            return None;
        }
        let axis = l.axis.as_ref().and_then(|v| self.vec3("axis", v));
        let zero = l.zero.as_ref().and_then(|v| self.vec3("zero", v));
        let proximal = l.proximal.as_ref().and_then(|v| self.num(v));
        let distal = l.distal.as_ref().and_then(|v| self.num(v));
        let branch = l.branch.as_ref().and_then(|b| {
            self.choice(
                "branch",
                b,
                &[
                    ("positive", Branch::Positive),
                    ("negative", Branch::Negative),
                ],
            )
        });
        let choices = [
            ("revolute", EndJoint::Revolute),
            ("universal", EndJoint::Universal),
            ("spherical", EndJoint::Spherical),
        ];
        let joints = match l.joints.get_ref().as_slice() {
            [a, b, c] => {
                let a = self.choice("dyad joint", a, &choices);
                let b = self.choice("dyad joint", b, &choices);
                let c = self.choice("dyad joint", c, &choices);
                match (a, b, c) {
                    (Some(EndJoint::Revolute), Some(b), Some(c)) => {
                        Some(([EndJoint::Revolute, b, c], l.joints.span()))
                    }
                    (Some(_), Some(_), Some(_)) => {
                        let first = l.joints.get_ref().first().map(|j| j.span());
                        self.diags.error_hint(
                            first.unwrap_or_else(|| l.joints.span()),
                            format!("the driven joint of dyad `{name}` is not revolute"),
                            "a dyad is driven at a revolute: `joints = [\"revolute\", …]`",
                        );
                        None
                    }
                    _ => None,
                }
            }
            other => {
                self.diags.error_hint(
                    l.joints.span(),
                    format!("a dyad's `joints` needs 3 joints, found {}", other.len()),
                    "write `joints = [\"revolute\", \"revolute\", \"revolute\"]` (RRR), \
                     `[\"revolute\", \"spherical\", \"spherical\"]` (RSS) or \
                     `[\"revolute\", \"universal\", \"spherical\"]` (RUS)",
                );
                None
            }
        };
        let crank = l.proximal_link.as_ref().and_then(|c| {
            let c = c.get_ref();
            let mass = self.num(&c.mass);
            let com = self.num(&c.com);
            let inertia = self.num(&c.inertia);
            Some(DCrank {
                mass: mass?,
                com: com?,
                inertia: inertia?,
            })
        });
        let distal_link = l.distal_link.as_ref().and_then(|d| self.link(d.get_ref()));
        let dyad = DDyad {
            axis: axis?,
            zero: zero?,
            proximal: proximal?,
            distal: distal?,
            branch: branch?,
            joints: joints?,
            crank: crank?,
            distal_link: distal_link?,
        };
        ok.then_some(dyad)
    }

    fn end_joints(&mut self, l: &raw::Limb) -> Option<[EndJoint; 2]> {
        let choices = [
            ("revolute", EndJoint::Revolute),
            ("universal", EndJoint::Universal),
            ("spherical", EndJoint::Spherical),
        ];
        match l.joints.get_ref().as_slice() {
            [a, b] => {
                let a = self.choice("limb end joint", a, &choices);
                let b = self.choice("limb end joint", b, &choices);
                Some([a?, b?])
            }
            other => {
                self.diags.error_hint(
                    l.joints.span(),
                    format!("`joints` needs 2 end joints, found {}", other.len()),
                    "write `joints = [\"universal\", \"spherical\"]` (the `from` end first)",
                );
                None
            }
        }
    }

    fn link(&mut self, l: &raw::LimbLink) -> Option<DLink> {
        let mass = self.num(&l.mass);
        let com = self.num(&l.com);
        let inertia = self.num(&l.inertia_perpendicular);
        Some(DLink {
            mass: mass?,
            com: com?,
            inertia: inertia?,
        })
    }

    /// A limb's own link, or the default; `Option<Option<_>>` for the default: outer `None`
    /// when there is no default, inner `None` when the default is in error.
    fn limb_link(
        &mut self,
        l: &raw::Limb,
        which: &str,
        own: &Option<toml::Spanned<raw::LimbLink>>,
        default: &Option<Option<DLink>>,
    ) -> Option<DLink> {
        if let Some(own) = own {
            return self.link(own.get_ref());
        }
        match default {
            Some(d) => d.clone(),
            None => {
                self.diags.error_hint(
                    l.name.span(),
                    format!("limb `{}` has no {which} link", l.name.get_ref()),
                    format!("give it `{which}_link = {{ mass, com, inertia_perpendicular }}` or set `{which}` in `[limb_links]`"),
                );
                None
            }
        }
    }
}
