//! The bodies: exactly one fixed, which becomes body 0 (the others keep spec order), and
//! mass properties a rigid body can have.

use super::validator::Validator;
use crate::diagnostic::Span;
use crate::mechanism::{Body, RigidInertia};
use crate::resolve::Draft;

/// The mechanism's order of the spec's bodies: the fixed body first, the others in spec
/// order.
pub(super) struct BodyOrder {
    /// The spec index of the fixed body; `None` (reported) when there is none.
    pub(super) base: Option<usize>,
    /// `order[i]` is the spec index of body `i`.
    pub(super) order: Vec<usize>,
    /// `remap[s]` is the index of the spec's body `s` in the mechanism.
    pub(super) remap: Vec<usize>,
}

impl BodyOrder {
    /// Finds the fixed body (reporting none, or several) and orders the bodies.
    #[allow(clippy::indexing_slicing)]
    pub(super) fn new(v: &mut Validator, d: &Draft) -> Self {
        let base = fixed_body(v, d);
        let base_spec = base.unwrap_or(0);
        // Spec index -> mechanism index.
        let mut remap = vec![0usize; d.bodies.len()];
        let mut order = Vec::with_capacity(d.bodies.len());
        if base.is_some() {
            order.push(base_spec);
        }
        order.extend((0..d.bodies.len()).filter(|&i| Some(i) != base));
        for (new, &old) in order.iter().enumerate() {
            remap[old] = new;
        }
        BodyOrder { base, order, remap }
    }
}

/// The spec index of the fixed body, the first of those marked `fixed`; each other one is
/// reported.
#[allow(clippy::indexing_slicing)]
fn fixed_body(v: &mut Validator, d: &Draft) -> Option<usize> {
    let fixed: Vec<usize> = (0..d.bodies.len())
        .filter(|&i| d.bodies[i].fixed.is_some())
        .collect();
    match fixed.as_slice() {
        [] => {
            let span = d
                .bodies
                .first()
                .map_or(d.whole.clone(), |b| b.name.span.clone());
            v.diags.error_hint(
                span,
                "no fixed body",
                "mark the base body with `fixed = true`",
            );
            None
        }
        [first, rest @ ..] => {
            for &other in rest {
                let first_body = &d.bodies[*first];
                let line = v.line(&first_body.name.span);
                let span = d.bodies[other].fixed.clone().unwrap_or_default();
                v.diags.error_hint(
                    span,
                    format!(
                        "body `{}` is fixed, but `{}` is fixed already",
                        d.bodies[other].name.name, first_body.name.name
                    ),
                    format!(
                        "exactly one body is fixed; `{}` is at line {line}",
                        first_body.name.name
                    ),
                );
            }
            Some(*first)
        }
    }
}

/// The bodies in the mechanism's order, their mass properties checked.
#[allow(clippy::indexing_slicing)]
pub(super) fn bodies(v: &mut Validator, d: &Draft, order: &BodyOrder) -> Vec<Body> {
    let mut bodies = Vec::with_capacity(order.order.len());
    for &i in &order.order {
        let b = &d.bodies[i];
        let inertia = match &b.inertia {
            None => None,
            Some(inertia) => {
                // A body may be massless (a carriage composing a planar joint): whether the
                // mechanism still has inertia in every coordinate is the code generator's
                // check of M(q) at home.
                v.non_negative(&format!("mass of body `{}`", b.name.name), &inertia.mass);
                v.inertia(&b.name.name, &inertia.tensor, &inertia.tensor_span);
                Some(RigidInertia {
                    mass: inertia.mass.v,
                    com: inertia.com,
                    inertia_com: inertia.tensor,
                })
            }
        };
        bodies.push(Body {
            name: b.name.name.clone(),
            inertia,
        });
    }
    bodies
}

impl Validator<'_, '_> {
    fn inertia(&mut self, body: &str, tensor: &[[f64; 3]; 3], span: &Span) -> bool {
        let t = tensor;
        let scale = t
            .iter()
            .flatten()
            .fold(0.0f64, |m, v| m.max(v.abs()))
            .max(1e-300);
        let tol = |order: i32| 1e-12 * scale.powi(order).max(1.0);
        let minors1 = [t[0][0], t[1][1], t[2][2]];
        let minors2 = [
            t[0][0] * t[1][1] - t[0][1] * t[0][1],
            t[0][0] * t[2][2] - t[0][2] * t[0][2],
            t[1][1] * t[2][2] - t[1][2] * t[1][2],
        ];
        let det = t[0][0] * (t[1][1] * t[2][2] - t[1][2] * t[2][1])
            - t[0][1] * (t[1][0] * t[2][2] - t[1][2] * t[2][0])
            + t[0][2] * (t[1][0] * t[2][1] - t[1][1] * t[2][0]);
        if minors1.iter().any(|&m| m < -tol(1))
            || minors2.iter().any(|&m| m < -tol(2))
            || det < -tol(3)
        {
            self.diags.error_hint(
                span.clone(),
                format!("inertia of body `{body}` is not positive semidefinite"),
                "moments must be ≥ 0 and the products of inertia small enough that every \
                 principal minor is ≥ 0",
            );
            return false;
        }
        let [xx, yy, zz] = minors1;
        let slack = 1e-9 * (xx + yy + zz) + 1e-15;
        for (a, b, c, names) in [
            (xx, yy, zz, ("Ixx", "Iyy", "Izz")),
            (xx, zz, yy, ("Ixx", "Izz", "Iyy")),
            (yy, zz, xx, ("Iyy", "Izz", "Ixx")),
        ] {
            if a + b < c - slack {
                self.diags.error_hint(
                    span.clone(),
                    format!(
                        "inertia of body `{body}` violates the triangle inequality: \
                         {} + {} = {} < {} = {c}",
                        names.0,
                        names.1,
                        a + b,
                        names.2
                    ),
                    "no rigid body has these moments: each must be at most the sum of the other two",
                );
                return false;
            }
        }
        true
    }
}
