//! parakin's exports of a resolved [`parakin_model::Mechanism`] to the formats of other
//! tools, for verification against independent simulators.
//!
//! - [`mjcf`]: a MuJoCo MJCF model (tree joints, limbs as ball + slide chains closed by
//!   `connect` equalities, motors on the actuated joints).
//!
//! [`XmlWriter`] is the small XML writer the exports share: every attribute value and every
//! text goes through [`escape`], so names taken from a spec can never break the document.
#![deny(missing_docs)]
// No panics on user input: no unwrap, expect or unchecked index outside tests.
#![cfg_attr(
    not(test),
    warn(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)
)]

pub mod mjcf;

use std::fmt;

/// A failure to export a mechanism.
#[derive(Debug, Clone, PartialEq)]
pub enum ExportError {
    /// The mechanism cannot be expressed in the target format, with the reason.
    Unsupported(String),
    /// The mechanism is inconsistent (a degenerate limb, an index out of range, clashing
    /// names), with the reason.
    Invalid(String),
}

impl fmt::Display for ExportError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ExportError::Unsupported(m) => write!(f, "cannot export: {m}"),
            ExportError::Invalid(m) => write!(f, "invalid mechanism for export: {m}"),
        }
    }
}

impl std::error::Error for ExportError {}

impl From<parakin_model::tree_kinematics::TreeError> for ExportError {
    fn from(e: parakin_model::tree_kinematics::TreeError) -> Self {
        ExportError::Invalid(e.to_string())
    }
}

/// Escapes a string for use inside a double-quoted XML attribute value or as text:
/// `&`, `<`, `>`, `"` and `'` become entities; control characters other than tab, newline
/// and carriage return (not allowed in XML 1.0) become U+FFFD.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            '\t' => out.push_str("&#9;"),
            '\n' => out.push_str("&#10;"),
            '\r' => out.push_str("&#13;"),
            c if (c as u32) < 0x20 => out.push('\u{FFFD}'),
            c => out.push(c),
        }
    }
    out
}

/// Formats a number for an XML attribute: the shortest text that reads back to the same
/// `f64` (Rust's `Display`), in exponent form for very small or very large magnitudes.
pub fn number(x: f64) -> String {
    let a = x.abs();
    if x == 0.0 {
        "0".to_string()
    } else if (1e-4..1e7).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// Numbers separated by single spaces (an MJCF vector attribute).
pub fn numbers(xs: &[f64]) -> String {
    xs.iter().map(|&x| number(x)).collect::<Vec<_>>().join(" ")
}

/// A minimal, correct XML writer: elements with attributes, properly nested and indented,
/// every attribute value escaped.
#[derive(Debug, Default)]
pub struct XmlWriter {
    out: String,
    open: Vec<String>,
}

impl XmlWriter {
    /// An empty document.
    pub fn new() -> Self {
        Self::default()
    }

    fn indent(&mut self) {
        for _ in 0..self.open.len() {
            self.out.push_str("  ");
        }
    }

    fn tag(&mut self, name: &str, attributes: &[(&str, String)]) {
        debug_assert!(
            is_xml_name(name),
            "element name `{name}` is not an XML name"
        );
        self.indent();
        self.out.push('<');
        self.out.push_str(name);
        for (key, value) in attributes {
            debug_assert!(
                is_xml_name(key),
                "attribute name `{key}` is not an XML name"
            );
            self.out.push(' ');
            self.out.push_str(key);
            self.out.push_str("=\"");
            self.out.push_str(&escape(value));
            self.out.push('"');
        }
    }

    /// Opens element `name` with `attributes`; close it with [`XmlWriter::end`].
    pub fn start(&mut self, name: &str, attributes: &[(&str, String)]) {
        self.tag(name, attributes);
        self.out.push_str(">\n");
        self.open.push(name.to_string());
    }

    /// Writes the empty element `<name attributes/>`.
    pub fn empty(&mut self, name: &str, attributes: &[(&str, String)]) {
        self.tag(name, attributes);
        self.out.push_str("/>\n");
    }

    /// Writes a comment; `--` inside it is broken up so that the comment stays well formed.
    pub fn comment(&mut self, text: &str) {
        self.indent();
        self.out.push_str("<!-- ");
        self.out.push_str(&text.replace("--", "- -"));
        self.out.push_str(" -->\n");
    }

    /// Closes the innermost open element. Closing with nothing open is a no-op that
    /// [`XmlWriter::finish`] reports.
    pub fn end(&mut self) {
        if let Some(name) = self.open.pop() {
            self.indent();
            self.out.push_str("</");
            self.out.push_str(&name);
            self.out.push_str(">\n");
        }
    }

    /// The document; an error if an element is still open.
    pub fn finish(self) -> Result<String, ExportError> {
        match self.open.last() {
            None => Ok(self.out),
            Some(name) => Err(ExportError::Invalid(format!(
                "XML element <{name}> left open"
            ))),
        }
    }
}

/// Whether `name` is a plain XML name (ASCII letters, digits, `_`, `-`, `.`, `:`; not
/// starting with a digit, `-` or `.`). Element and attribute names are the writer's own,
/// never a spec's; this guards them in debug builds.
fn is_xml_name(name: &str) -> bool {
    let mut chars = name.chars();
    match chars.next() {
        Some(c) if c.is_ascii_alphabetic() || c == '_' || c == ':' => {}
        _ => return false,
    }
    chars.all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.' | ':'))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escapes_markup_and_quotes() {
        assert_eq!(
            escape(r#"a<b>&"c"'d'"#),
            "a&lt;b&gt;&amp;&quot;c&quot;&apos;d&apos;"
        );
        assert_eq!(escape("x\ny\u{1}"), "x&#10;y\u{FFFD}");
    }

    #[test]
    fn numbers_read_back_exactly() {
        for x in [
            0.0,
            1e-8,
            -0.346116,
            0.519173,
            1.0 / 3.0,
            9.81,
            2.5e9,
            -1e-12,
        ] {
            assert_eq!(number(x).parse::<f64>().ok(), Some(x), "{x}");
        }
        assert_eq!(number(1e-8), "1e-8");
        assert_eq!(number(0.3), "0.3");
    }

    #[test]
    fn writer_nests_and_escapes() {
        let mut w = XmlWriter::new();
        w.start("a", &[("name", "x\"y".to_string())]);
        w.empty("b", &[("v", numbers(&[1.0, 0.5]))]);
        w.comment("a -- b");
        w.end();
        let text = w.finish().expect("closed");
        assert_eq!(
            text,
            "<a name=\"x&quot;y\">\n  <b v=\"1 0.5\"/>\n  <!-- a - - b -->\n</a>\n"
        );
        let mut open = XmlWriter::new();
        open.start("a", &[]);
        assert!(open.finish().is_err());
    }
}
