//! The values: numbers and expressions (of the parameters) made finite numbers of a
//! physical magnitude, lists of a given length, intervals; and the mapping of a span inside
//! an expression's text to the file.

use super::draft::{Num, Vec3};
use super::resolver::Resolver;
use crate::diagnostic::Span;
use crate::expr::{self, Expr};
use crate::raw::{SVal, SVec, Value};
use crate::suggest;

/// The largest magnitude of a value in a spec (after evaluating its expression). SI values
/// of a mechanism stay far below it: a drive's stiffness, the largest, reaches 1e9 N/m on a
/// stiff machine axis, and the bound leaves three decades above that; above it, squares
/// and products in the kinematics and the mass matrix lose all precision or overflow, and
/// the failure would show far from its cause.
pub(crate) const MAX_MAGNITUDE: f64 = 1e12;

/// Byte offset in the file of the first character of a string value's text, when the string
/// is written without escapes (so that offsets inside the text map one to one).
pub(crate) fn text_base(source: &str, span: &Span, text: &str) -> Option<usize> {
    let raw = source.get(span.clone())?;
    for quote in ["\"\"\"", "'''", "\"", "'"] {
        let q = quote.len();
        if raw.len() >= 2 * q && raw.starts_with(quote) && raw.ends_with(quote) {
            let inner = &raw[q..raw.len() - q];
            if inner == text {
                return Some(span.start + q);
            }
            if q == 3 {
                for newline in ["\n", "\r\n"] {
                    if inner.strip_prefix(newline) == Some(text) {
                        return Some(span.start + q + newline.len());
                    }
                }
            }
            return None;
        }
    }
    None
}

/// Maps a span inside an expression's text to the file.
pub(crate) fn map_span(base: Option<usize>, whole: &Span, inner: &Span) -> Span {
    match base {
        Some(b) => b + inner.start..b + inner.end,
        None => whole.clone(),
    }
}

impl Resolver<'_, '_> {
    /// Parses an expression written as a string value, reporting syntax errors.
    pub(super) fn parse_expr(&mut self, text: &str, span: &Span) -> Option<(Expr, Option<usize>)> {
        let base = text_base(self.source.text, span, text);
        match expr::parse(text) {
            Ok(e) => Some((e, base)),
            Err(e) => {
                self.diags
                    .push(map_span(base, span, &e.span), e.message, e.hint);
                None
            }
        }
    }

    /// Reports each name of `e` that is not a parameter; true if all are known.
    fn check_names(&mut self, e: &Expr, base: Option<usize>, span: &Span) -> bool {
        let mut ok = true;
        for (name, inner) in e.names() {
            if !self.params.contains_key(name) {
                let known: Vec<&str> = self.param_names.iter().map(String::as_str).collect();
                self.diags.error_hint(
                    map_span(base, span, &inner),
                    format!("unknown parameter `{name}`"),
                    suggest::unknown_hint(name, "parameters", &known),
                );
                ok = false;
            }
        }
        ok
    }

    /// Evaluates an expression whose names are all known; `None` (reported) if it is not
    /// finite, `None` (silently) if it uses a parameter that is itself in error.
    fn eval(&mut self, e: &Expr, base: Option<usize>, span: &Span) -> Option<f64> {
        let params = &self.params;
        if e.names()
            .any(|(name, _)| params.get(name).copied().flatten().is_none())
        {
            return None;
        }
        let lookup = |name: &str| params.get(name).copied().flatten();
        match e.eval(&lookup) {
            Ok(v) => Some(v),
            Err(err) => {
                self.diags
                    .push(map_span(base, span, &err.span), err.message, err.hint);
                None
            }
        }
    }

    /// A number or expression value, finite and at most [`MAX_MAGNITUDE`] in magnitude.
    pub(super) fn num(&mut self, value: &SVal) -> Option<Num> {
        let span = value.span();
        let v = match value.get_ref() {
            Value::Number(v) => {
                if !v.is_finite() {
                    self.diags.error(span, format!("value `{v}` is not finite"));
                    return None;
                }
                *v
            }
            Value::Expr(text) => {
                let (e, base) = self.parse_expr(text, &span)?;
                if !self.check_names(&e, base, &span) {
                    return None;
                }
                self.eval(&e, base, &span)?
            }
        };
        if v.abs() > MAX_MAGNITUDE {
            self.diags.error_hint(
                span,
                format!("value {v:e} is too large: magnitudes above {MAX_MAGNITUDE:e} are refused"),
                "parakin's units are SI (m, kg, s, N, rad); a value this large is no physical \
                 dimension and would overflow the kinematics and dynamics",
            );
            return None;
        }
        Some(Num { v, span })
    }

    /// An optional `what = [min, max]`: `Some(None)` when not given, `Some(Some(..))` with
    /// the two numbers and the span of the list, `None` after an error (reported here or,
    /// for a bad number, by [`Self::num`]). The order of min and max is checked later.
    pub(super) fn interval(
        &mut self,
        what: &str,
        value: Option<&SVec>,
    ) -> Option<Option<([Num; 2], Span)>> {
        let Some(list) = value else {
            return Some(None);
        };
        match list.get_ref().as_slice() {
            [lo, hi] => match (self.num(lo), self.num(hi)) {
                (Some(lo), Some(hi)) => Some(Some(([lo, hi], list.span()))),
                _ => None,
            },
            other => {
                self.diags.error_hint(
                    list.span(),
                    format!("`{what}` needs 2 values, found {}", other.len()),
                    format!("write `{what} = [min, max]`"),
                );
                None
            }
        }
    }

    /// A list of exactly `N` numbers.
    pub(super) fn vector<const N: usize>(&mut self, what: &str, value: &SVec) -> Option<[f64; N]> {
        let items = value.get_ref();
        if items.len() != N {
            self.diags.error_hint(
                value.span(),
                format!("`{what}` needs {N} values, found {}", items.len()),
                format!("write `{what} = [{}]`", vec!["0"; N].join(", ")),
            );
            return None;
        }
        let mut out = [0.0; N];
        let mut ok = true;
        for (slot, item) in out.iter_mut().zip(items) {
            match self.num(item) {
                Some(n) => *slot = n.v,
                None => ok = false,
            }
        }
        ok.then_some(out)
    }

    pub(super) fn vec3(&mut self, what: &str, value: &SVec) -> Option<Vec3> {
        let v = self.vector::<3>(what, value)?;
        Some(Vec3 {
            v,
            span: value.span(),
        })
    }

    /// An optional point, default the origin.
    pub(super) fn point(&mut self, what: &str, value: &Option<SVec>) -> Option<[f64; 3]> {
        match value {
            Some(v) => self.vector::<3>(what, v),
            None => Some([0.0; 3]),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_base_maps_plain_strings_only() {
        let src = r#"a = "x+1"
b = 'y'
c = "q\tz"
d = """
w"""
"#;
        let find = |needle: &str| {
            let start = src.find(needle).unwrap_or(0);
            start..start + needle.len()
        };
        assert_eq!(text_base(src, &find("\"x+1\""), "x+1"), Some(5));
        assert_eq!(text_base(src, &find("'y'"), "y"), Some(15));
        assert_eq!(text_base(src, &find(r#""q\tz""#), "q\tz"), None);
        let d = find("\"\"\"\nw\"\"\"");
        assert_eq!(text_base(src, &d, "w"), Some(d.start + 4));
    }
}
