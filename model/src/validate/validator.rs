//! The validator ([`Validator`]): the state every pass of validation shares (the source
//! for lines, the diagnostics) and the checks of single values they all use. The passes
//! (`super`'s submodules) take it, and `super` runs them; this module knows none of them.

use crate::diagnostic::{Diags, Source, Span};
use crate::resolve::{Num, Vec3};

pub(super) struct Validator<'s, 't> {
    pub(super) source: &'s Source<'t>,
    pub(super) diags: Diags,
}

impl Validator<'_, '_> {
    pub(super) fn line(&self, span: &Span) -> usize {
        self.source.line(span.start)
    }

    /// Reports `what` unless `ok`.
    pub(super) fn require(&mut self, ok: bool, num: &Num, message: String, hint: &str) -> bool {
        if !ok {
            self.diags.error_hint(num.span.clone(), message, hint);
        }
        ok
    }

    pub(super) fn positive(&mut self, what: &str, num: &Num) -> bool {
        self.require(
            num.v > 0.0,
            num,
            format!("{what} must be positive, found {}", num.v),
            "give a value greater than 0",
        )
    }

    pub(super) fn non_negative(&mut self, what: &str, num: &Num) -> bool {
        self.require(
            num.v >= 0.0,
            num,
            format!("{what} must not be negative, found {}", num.v),
            "give a value of 0 or more",
        )
    }

    /// A unit vector along `axis`, or an error for a zero-length one.
    pub(super) fn unit(&mut self, axis: &Vec3) -> Option<[f64; 3]> {
        let [x, y, z] = axis.v;
        let norm = (x * x + y * y + z * z).sqrt();
        if norm.is_nan() || norm <= 1e-12 || !norm.is_finite() {
            self.diags.error_hint(
                axis.span.clone(),
                "axis has zero length",
                "give a direction, e.g. `[0, 0, 1]`; it is normalised",
            );
            return None;
        }
        Some([x / norm, y / norm, z / norm])
    }
}
