//! The mechanism's name, and the sizes parakin supports.

use super::validator::Validator;
use crate::diagnostic::Span;
use crate::resolve::Draft;

/// Rust keywords (strict, reserved and edition-dependent), which cannot name a module.
const KEYWORDS: &[&str] = &[
    "as", "async", "await", "break", "const", "continue", "crate", "dyn", "else", "enum", "extern",
    "false", "fn", "for", "gen", "if", "impl", "in", "let", "loop", "match", "mod", "move", "mut",
    "pub", "ref", "return", "self", "static", "struct", "super", "trait", "true", "try", "type",
    "unsafe", "use", "where", "while", "abstract", "become", "box", "do", "final", "macro",
    "override", "priv", "typeof", "unsized", "virtual", "yield",
];

/// Whether `name` is a snake_case Rust identifier usable as a module name.
pub(crate) fn is_snake_case_identifier(name: &str) -> bool {
    let mut chars = name.chars();
    let first_ok = matches!(chars.next(), Some(c) if c.is_ascii_lowercase() || c == '_');
    first_ok
        && name
            .chars()
            .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
        && name.chars().any(|c| c != '_')
        && !KEYWORDS.contains(&name)
}

/// The mechanism's name names the generated module: a snake_case Rust identifier.
pub(super) fn mechanism_name(v: &mut Validator, d: &Draft) {
    if !is_snake_case_identifier(&d.name.name) {
        v.diags.error_hint(
            d.name.span.clone(),
            format!(
                "mechanism name `{}` is not a snake_case Rust identifier",
                d.name.name
            ),
            "it names a generated module: use lowercase ASCII letters, digits and `_`, \
             e.g. `three_platform`",
        );
    }
}

/// The sizes: past these the kernels could be derived but not controlled (see
/// [`crate::limits::MAX_ACTUATORS`]); each first item past a limit is located.
pub(super) fn sizes(v: &mut Validator, d: &Draft) {
    check_count(
        v,
        "coordinates",
        d.coordinates.iter().map(|c| &c.name.span),
        crate::limits::MAX_COORDINATES,
        "the controllers' solves hold at most this many degrees of freedom",
    );
    check_count(
        v,
        "actuators",
        d.actuators.iter().map(|a| &a.number.1),
        crate::limits::MAX_ACTUATORS,
        "the redundant force distribution solves in stack scratch of this many rows",
    );
    check_count(
        v,
        "limbs",
        d.limbs.iter().map(|l| &l.name.span),
        crate::limits::MAX_LIMBS,
        "every limb adds a constraint to the derivation; split the spec or merge passive limbs",
    );
}

/// An error at the first of `spans` past `limit`, if there is one, saying how many there
/// are and why (`why`) there may be no more.
fn check_count<'a>(
    v: &mut Validator,
    what: &str,
    spans: impl ExactSizeIterator<Item = &'a Span>,
    limit: usize,
    why: &str,
) {
    let count = spans.len();
    if let Some(first_extra) = spans.into_iter().nth(limit) {
        v.diags.error_hint(
            first_extra.clone(),
            format!(
                "{count} {what}: parakin supports at most {limit}, and this is number {}",
                limit + 1
            ),
            why,
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn snake_case() {
        assert!(is_snake_case_identifier("three_platform"));
        assert!(is_snake_case_identifier("robot2"));
        assert!(!is_snake_case_identifier("ThreePlatform"));
        assert!(!is_snake_case_identifier("2robot"));
        assert!(!is_snake_case_identifier("three-platform"));
        assert!(!is_snake_case_identifier("mod"));
        assert!(!is_snake_case_identifier("_"));
        assert!(!is_snake_case_identifier(""));
    }
}
