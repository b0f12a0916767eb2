//! The actuators: numbered 1 to n, each number once; positive limits and non-empty
//! strokes; at least one per degree of freedom, and exactly one position actuator per
//! degree of freedom.

use std::collections::HashMap;

use super::validator::Validator;
use crate::diagnostic::Span;
use crate::mechanism::{Actuator, Drive, Driven, Role};
use crate::resolve::{DActuator, Draft};

/// The actuators in numbering order, of a mechanism of `dof` coordinates; `limb_index` is
/// what each of the spec's limbs became, `drives` are the drives in spec order.
pub(super) fn actuators(
    v: &mut Validator,
    d: &Draft,
    dof: usize,
    limb_index: &[Driven],
    drives: &[Drive],
) -> Vec<Actuator> {
    numbering(v, d);
    limits_and_strokes(v, d);
    count(v, d, dof);
    let mut actuators: Vec<Actuator> = d
        .actuators
        .iter()
        .map(|a| Actuator {
            number: u32::try_from(a.number.0).unwrap_or(0),
            name: a.name.name.clone(),
            driven: match a.driven {
                Driven::Limb(i) | Driven::Dyad(i) => limb_index.get(i).copied().unwrap_or(a.driven),
                Driven::Coordinate(c) => Driven::Coordinate(c),
            },
            role: a.role,
            limit: a.limit.v,
            drive: a.drive.and_then(|i| drives.get(i).copied()),
            stroke: a.stroke.as_ref().map(|([lo, hi], _)| [lo.v, hi.v]),
        })
        .collect();
    actuators.sort_by_key(|a| a.number);
    roles(v, d, dof);
    actuators
}

/// The numbers: 1 to n, each once.
fn numbering(v: &mut Validator, d: &Draft) {
    let n = d.actuators.len();
    let mut first_with: HashMap<i64, Span> = HashMap::new();
    for a in &d.actuators {
        let (number, span) = &a.number;
        if *number < 1 {
            v.diags.error_hint(
                span.clone(),
                format!("actuator number {number} is not positive"),
                "actuators are numbered 1, 2, 3, ...",
            );
        } else if let Some(first) = first_with.get(number) {
            let line = v.line(first);
            v.diags.error_hint(
                span.clone(),
                format!("duplicate actuator number {number}"),
                format!("the first actuator #{number} is at line {line}"),
            );
        } else {
            first_with.insert(*number, span.clone());
        }
    }
    let missing: Vec<i64> = (1..=n as i64)
        .filter(|k| !first_with.contains_key(k))
        .collect();
    if let Some(&first_missing) = missing.first() {
        for a in &d.actuators {
            let (number, span) = &a.number;
            if *number > n as i64 {
                v.diags.error_hint(
                    span.clone(),
                    format!("actuator number {number} leaves a gap: {first_missing} is missing"),
                    format!("with {n} actuators the numbers are 1 to {n}, each once"),
                );
            }
        }
    }
}

/// Each actuator's limit is positive and its stroke, if given, not empty.
fn limits_and_strokes(v: &mut Validator, d: &Draft) {
    for a in &d.actuators {
        v.positive(&format!("limit of actuator #{}", a.number.0), &a.limit);
        // Both ends are finite (resolution rejects anything else), so `>=` is exact.
        if let Some(([lo, hi], span)) = &a.stroke
            && lo.v >= hi.v
        {
            v.diags.error_hint(
                span.clone(),
                format!(
                    "stroke of actuator #{} is empty: min {} is not below max {}",
                    a.number.0, lo.v, hi.v
                ),
                "write `stroke = [min, max]` with min < max (m for a limb's length, \
                 m or rad for a coordinate)",
            );
        }
    }
}

/// At least one actuator per degree of freedom.
fn count(v: &mut Validator, d: &Draft, dof: usize) {
    let n = d.actuators.len();
    if n < dof {
        let span = d
            .actuators
            .last()
            .map_or(d.whole.clone(), |a| a.number.1.clone());
        v.diags.error_hint(
            span,
            format!("actuator count {n} is below the {dof} degrees of freedom"),
            "a mechanism needs at least one actuator per coordinate",
        );
    }
}

/// The position actuators' rows form J_nr, which the controllers invert: exactly one
/// position actuator per degree of freedom.
fn roles(v: &mut Validator, d: &Draft, dof: usize) {
    let n = d.actuators.len();
    let position: Vec<&DActuator> = d
        .actuators
        .iter()
        .filter(|a| a.role == Role::Position)
        .collect();
    if n >= dof && position.len() != dof {
        let (span, message) = match position.get(dof) {
            Some(extra) => (
                extra.role_span.clone(),
                format!(
                    "{} position actuators for {dof} degrees of freedom: actuator #{} is one \
                     too many",
                    position.len(),
                    extra.number.0
                ),
            ),
            None => (
                position
                    .last()
                    .copied()
                    .or(d.actuators.last())
                    .map_or(d.whole.clone(), |a| a.role_span.clone()),
                format!(
                    "{} position actuator{} for {dof} degrees of freedom",
                    position.len(),
                    if position.len() == 1 { "" } else { "s" }
                ),
            ),
        };
        v.diags.error_hint(
            span,
            message,
            format!(
                "exactly {dof} actuators (one per coordinate) have `role = \"position\"`; \
                 the others are redundant and have `role = \"force\"`"
            ),
        );
    }
}
