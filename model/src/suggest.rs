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

/// The stem of a name: the name without its trailing digits (`p3` → `p`, `leg12` → `leg`,
/// `B` → `B`); the digits number members of one family (`p`, `p1`, `p2`).
fn stem(name: &str) -> &str {
    let stem = name.trim_end_matches(|c: char| c.is_ascii_digit());
    if stem.is_empty() { name } else { stem }
}

/// Length in characters of the common prefix of `a` and `b`.
fn common_prefix(a: &str, b: &str) -> usize {
    a.chars().zip(b.chars()).take_while(|(x, y)| x == y).count()
}

/// The known name closest to `name`, if one is close enough to be a likely typo.
///
/// A known name of the same family — the same [`stem`], as `p`, `p1`, `p2` are for
/// `p3` — comes before any other, whatever its edit distance; among equals the smaller
/// edit distance wins, then the longer common prefix, then the earlier name. Other
/// names are suggested only within an edit distance of a third of the name's length
/// (at least 1).
pub(crate) fn closest<'a>(name: &str, known: &[&'a str]) -> Option<&'a str> {
    let limit = (name.chars().count() / 3).max(1);
    let family = stem(name);
    known
        .iter()
        .map(|k| {
            let same_family = stem(k) == family;
            let distance = edit_distance(name, k);
            (
                !same_family,
                distance,
                usize::MAX - common_prefix(name, k),
                *k,
            )
        })
        .filter(|&(other_family, distance, _, _)| !other_family || distance <= limit)
        .min_by_key(|&(other_family, distance, prefix, _)| (other_family, distance, prefix))
        .map(|(_, _, _, k)| k)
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

    /// `p3` among the base points b1–b3 and the platform's `p`: the family `p` wins over
    /// `b3`, one edit away too; and a family member is suggested even when far by edits.
    #[test]
    fn the_same_family_comes_first() {
        assert_eq!(closest("p3", &["b1", "b2", "b3", "p"]), Some("p"));
        assert_eq!(closest("p3", &["b1", "b2", "b3", "p1", "p2"]), Some("p1"));
        assert_eq!(closest("b3", &["b1", "b2", "p3"]), Some("b1"));
        assert_eq!(closest("leg12", &["arm1", "leg1"]), Some("leg1"));
        assert_eq!(closest("anchor10", &["anchor", "axis1"]), Some("anchor"));
        assert_eq!(stem("p3"), "p");
        assert_eq!(stem("42"), "42");
    }
}
