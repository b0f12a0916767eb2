//! Hints for unknown names: the closest known name, and the list of known ones.

/// How many known names a hint lists before it elides the rest.
const LISTED: usize = 12;

/// Edit (Levenshtein) distance between two strings, in characters.
pub(crate) fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    // row[j]: the distance between the prefix of `a` read so far and b[..j].
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        // The previous row's entry j (diagonal) and the new row's entry j (left).
        let mut diagonal = i;
        let mut left = i + 1;
        if let Some(first) = row.first_mut() {
            *first = left;
        }
        for (&cb, slot) in b.iter().zip(row.iter_mut().skip(1)) {
            let substitution = diagonal + usize::from(ca != cb);
            diagonal = *slot;
            left = substitution.min(left + 1).min(diagonal + 1);
            *slot = left;
        }
    }
    row.last().copied().unwrap_or(0)
}

/// The known name closest to `name`, if one is close enough to be a likely typo.
pub(crate) fn closest<'a>(name: &str, known: &[&'a str]) -> Option<&'a str> {
    let limit = (name.chars().count() / 3).max(1);
    known
        .iter()
        .map(|k| (edit_distance(name, k), *k))
        .filter(|(d, _)| *d <= limit)
        .min_by_key(|(d, _)| *d)
        .map(|(_, k)| k)
}

/// A hint for an unknown `name` among the `known` ones of a kind (`"bodies"`):
/// `did you mean `B`? bodies are: D, A, B`.
pub(crate) fn unknown_hint(name: &str, kind_plural: &str, known: &[&str]) -> String {
    let mut hint = String::new();
    if let Some(close) = closest(name, known) {
        hint.push_str(&format!("did you mean `{close}`? "));
    }
    if known.is_empty() {
        hint.push_str(&format!("no {kind_plural} are defined"));
    } else {
        hint.push_str(&format!("{kind_plural} are: {}", list(known)));
    }
    hint
}

/// `a, b, c` — at most [`LISTED`] names, then `... (N more)`.
pub(crate) fn list(names: &[&str]) -> String {
    let mut out = names
        .iter()
        .take(LISTED)
        .copied()
        .collect::<Vec<_>>()
        .join(", ");
    if names.len() > LISTED {
        out.push_str(&format!(", ... ({} more)", names.len() - LISTED));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distance() {
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("", "abc"), 3);
        assert_eq!(edit_distance("Bx", "B"), 1);
    }

    #[test]
    fn hints() {
        assert_eq!(
            unknown_hint("Bx", "bodies", &["D", "A", "B"]),
            "did you mean `B`? bodies are: D, A, B"
        );
        assert_eq!(closest("lambda3", &["lambda1", "k1"]), Some("lambda1"));
        assert_eq!(closest("zzz", &["lambda1", "k1"]), None);
    }
}
