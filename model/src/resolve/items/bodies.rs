//! The `[[body]]`s: the fixed one without mass properties, each moving one with its mass,
//! centre of mass and inertia; and the `[points]` on them.

use crate::diagnostic::Span;
use crate::raw::{self, SVec};
use crate::resolve::draft::{DBody, DInertia, DPoint};
use crate::resolve::names::{Namespace, named};
use crate::resolve::resolver::Resolver;

impl Resolver<'_, '_> {
    /// The bodies that resolved, and the namespace of all their names.
    pub(in crate::resolve) fn bodies(&mut self, spec: &raw::Spec) -> (Namespace, Vec<DBody>) {
        let mut body_ns = Namespace::new("body", "bodies");
        let mut bodies = Vec::new();
        for (i, b) in spec.body.iter().enumerate() {
            let span = b.span();
            let b = b.get_ref();
            self.declare(&mut body_ns, &b.name, i);
            if let Some(body) = self.body(b, span) {
                bodies.push(body);
            }
        }
        (body_ns, bodies)
    }

    /// The points, one per `[points]` entry (`None` where it is in error), and the namespace
    /// of their names.
    pub(in crate::resolve) fn points(
        &mut self,
        spec: &raw::Spec,
        body_ns: &Namespace,
    ) -> (Namespace, Vec<Option<DPoint>>) {
        let mut point_ns = Namespace::new("point", "points");
        let mut points: Vec<Option<DPoint>> = Vec::new();
        for (i, (key, p)) in spec.points.0.iter().enumerate() {
            self.declare(&mut point_ns, key, i);
            let body = self.lookup(body_ns, &p.body);
            let at = self.vector::<3>("at", &p.at);
            points.push(match (body, at) {
                (Some(body), Some(at)) => Some(DPoint {
                    body: body.index,
                    at,
                }),
                _ => None,
            });
        }
        (point_ns, points)
    }

    fn body(&mut self, b: &raw::Body, span: Span) -> Option<DBody> {
        let fixed = b.fixed.as_ref().filter(|f| *f.get_ref()).map(|f| f.span());
        if fixed.is_some() {
            let extra = [
                ("mass", b.mass.as_ref().map(|v| v.span())),
                ("com", b.com.as_ref().map(|v| v.span())),
                ("inertia", b.inertia.as_ref().map(|v| v.span())),
            ];
            let mut ok = true;
            for (field, at) in extra {
                if let Some(at) = at {
                    self.diags.error_hint(
                        at,
                        format!(
                            "the fixed body `{}` cannot have `{field}`",
                            b.name.get_ref()
                        ),
                        "the base does not move: remove its mass properties",
                    );
                    ok = false;
                }
            }
            return ok.then(|| DBody {
                name: named(&b.name),
                fixed,
                inertia: None,
            });
        }
        let mut missing = Vec::new();
        if b.mass.is_none() {
            missing.push("`mass`");
        }
        if b.com.is_none() {
            missing.push("`com`");
        }
        if b.inertia.is_none() {
            missing.push("`inertia`");
        }
        if !missing.is_empty() {
            self.diags.error_hint(
                span,
                format!(
                    "moving body `{}` is missing {}",
                    b.name.get_ref(),
                    missing.join(", ")
                ),
                "a moving body needs `mass`, `com` and `inertia`; the base needs `fixed = true`",
            );
            return None;
        }
        let mass = b.mass.as_ref().and_then(|m| self.num(m));
        let com = b.com.as_ref().and_then(|c| self.vector::<3>("com", c));
        let tensor = b.inertia.as_ref().and_then(|i| self.inertia(i));
        let tensor_span = b.inertia.as_ref().map(|i| i.span())?;
        Some(DBody {
            name: named(&b.name),
            fixed: None,
            inertia: Some(DInertia {
                mass: mass?,
                com: com?,
                tensor: tensor?,
                tensor_span,
            }),
        })
    }

    fn inertia(&mut self, value: &SVec) -> Option<[[f64; 3]; 3]> {
        let items = value.get_ref();
        if items.len() != 3 && items.len() != 6 {
            self.diags.error_hint(
                value.span(),
                format!("`inertia` needs 3 or 6 values, found {}", items.len()),
                "write `inertia = [Ixx, Iyy, Izz]` or `[Ixx, Iyy, Izz, Ixy, Ixz, Iyz]` \
                 (about the centre of mass, body axes)",
            );
            return None;
        }
        let mut v = [0.0; 6];
        let mut ok = true;
        for (slot, item) in v.iter_mut().zip(items) {
            match self.num(item) {
                Some(n) => *slot = n.v,
                None => ok = false,
            }
        }
        let [xx, yy, zz, xy, xz, yz] = v;
        ok.then_some([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
    }
}
