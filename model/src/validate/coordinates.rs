//! The coordinates: at least one, each with a non-empty range that holds its home.

use super::validator::Validator;
use crate::mechanism::Coordinate;
use crate::resolve::Draft;

/// The coordinates in spec order; one without a `range` gets home ± 0.2.
pub(super) fn coordinates(v: &mut Validator, d: &Draft) -> Vec<Coordinate> {
    if d.coordinates.is_empty() {
        v.diags.error_hint(
            d.whole.clone(),
            "the mechanism has no coordinates: nothing can move",
            "add a `[[coordinate]]` for each degree of freedom, and the joints that use them",
        );
    }
    let mut coordinates = Vec::new();
    for c in &d.coordinates {
        let (range, span) = match &c.range {
            Some((r, span)) => ([r[0].v, r[1].v], span.clone()),
            None => ([c.home.v - 0.2, c.home.v + 0.2], c.home.span.clone()),
        };
        if range[0] >= range[1] {
            v.diags.error_hint(
                span,
                format!(
                    "range of coordinate `{}` is empty: min {} is not below max {}",
                    c.name.name, range[0], range[1]
                ),
                "write `range = [min, max]` with min < max",
            );
        } else if c.home.v < range[0] || c.home.v > range[1] {
            v.diags.error_hint(
                c.home.span.clone(),
                format!(
                    "home {} of coordinate `{}` is outside its range [{}, {}]",
                    c.home.v, c.name.name, range[0], range[1]
                ),
                "the home configuration must lie within the range",
            );
        }
        coordinates.push(Coordinate {
            name: c.name.name.clone(),
            home: c.home.v,
            range,
        });
    }
    coordinates
}
