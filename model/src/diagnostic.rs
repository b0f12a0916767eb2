//! Diagnostics: where in the spec a problem is, what it is, and how to fix it.
//!
//! Every phase collects its problems as byte spans ([`Diags`]); the first phase that finds
//! any turns them into a [`SpecError`], which knows the source text and so can give line and
//! column numbers and render through `miette`.

use std::fmt;
use std::ops::Range;
use std::sync::Arc;

use miette::{LabeledSpan, NamedSource, SourceCode};

/// The longest source line, in bytes, that a rendered diagnostic shows as a snippet.
const MAX_SNIPPET_LINE: usize = 4096;

/// A byte range in the spec source.
pub(crate) type Span = Range<usize>;

/// One problem found in a spec.
#[derive(Debug, Clone)]
pub struct Diagnostic {
    /// The file name the spec was read under.
    pub file: String,
    /// Line of the start of the span, 1-based.
    pub line: usize,
    /// Column (in characters) of the start of the span, 1-based.
    pub column: usize,
    /// Byte range in the source the problem is about.
    pub span: Range<usize>,
    /// What is wrong.
    pub message: String,
    /// How to fix it, where there is something to say.
    pub hint: Option<String>,
    /// Whether the diagnostic points into the source (false for an unreadable file).
    located: bool,
    /// Whether `miette` may render the source lines around the span: not where they are
    /// longer than [`MAX_SNIPPET_LINE`] (a snippet of them helps no one, and `miette`
    /// cannot pad columns beyond 65 535).
    snippet: bool,
    /// The whole source, for rendering.
    source: Arc<NamedSource<String>>,
}

impl Diagnostic {
    /// The one-line form `file:line:column: error: message — hint: hint`, as
    /// [`SpecError`]'s `Display` prints it.
    /// Control characters (a name written `"a\nb"` and quoted in a message) are escaped,
    /// so that the form stays one line.
    pub fn to_line(&self) -> String {
        let message = one_line(&self.message);
        let mut line = if self.located {
            format!(
                "{}:{}:{}: error: {message}",
                self.file, self.line, self.column
            )
        } else {
            format!("{}: error: {message}", self.file)
        };
        if let Some(hint) = &self.hint {
            line.push_str(" — hint: ");
            line.push_str(&one_line(hint));
        }
        line
    }
}

/// `text` with its control characters escaped (`\n`, `\u{0}`), on one line.
fn one_line(text: &str) -> String {
    text.chars()
        .map(|c| {
            if c.is_control() {
                c.escape_default().to_string()
            } else {
                c.to_string()
            }
        })
        .collect()
}

/// Only the message: the location and the hint are the source snippet and the help of the
/// `miette` rendering; [`Diagnostic::to_line`] gives the one-line form.
impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for Diagnostic {}

impl miette::Diagnostic for Diagnostic {
    fn help<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        self.hint
            .as_ref()
            .map(|h| Box::new(h) as Box<dyn fmt::Display + 'a>)
    }

    fn source_code(&self) -> Option<&dyn SourceCode> {
        if self.snippet {
            Some(&*self.source)
        } else {
            None
        }
    }

    fn labels(&self) -> Option<Box<dyn Iterator<Item = LabeledSpan> + '_>> {
        if !self.snippet {
            return None;
        }
        let label = LabeledSpan::new_primary_with_span(
            Some("here".to_string()),
            (self.span.start, self.span.end - self.span.start),
        );
        Some(Box::new(std::iter::once(label)))
    }
}

/// The error of a spec that does not parse, resolve or validate: every problem the failing
/// phase found, in source order.
#[derive(Debug, Clone)]
pub struct SpecError {
    diagnostics: Vec<Diagnostic>,
}

impl SpecError {
    /// Every problem found, in source order (at least one).
    pub fn diagnostics(&self) -> &[Diagnostic] {
        &self.diagnostics
    }

    /// An error for a spec file that cannot be read.
    pub(crate) fn unreadable(path: &std::path::Path, error: &std::io::Error) -> Self {
        Self::unreadable_file(path, "spec", error)
    }

    /// An error for a file of kind `what` (`spec`, `trajectory`) that cannot be read.
    pub(crate) fn unreadable_file(
        path: &std::path::Path,
        what: &str,
        error: &std::io::Error,
    ) -> Self {
        let file = path.display().to_string();
        let source = Arc::new(NamedSource::new(&file, String::new()));
        SpecError {
            diagnostics: vec![Diagnostic {
                file,
                line: 1,
                column: 1,
                span: 0..0,
                message: format!("cannot read the {what} file: {error}"),
                hint: None,
                located: false,
                snippet: false,
                source,
            }],
        }
    }
}

impl fmt::Display for SpecError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, d) in self.diagnostics.iter().enumerate() {
            if i > 0 {
                writeln!(f)?;
            }
            f.write_str(&d.to_line())?;
        }
        Ok(())
    }
}

impl std::error::Error for SpecError {}

impl miette::Diagnostic for SpecError {
    fn code<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        Some(Box::new("parakin::spec"))
    }

    fn help<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        match self.diagnostics.as_slice() {
            [only] => miette::Diagnostic::help(only),
            _ => None,
        }
    }

    fn source_code(&self) -> Option<&dyn SourceCode> {
        self.diagnostics
            .first()
            .and_then(miette::Diagnostic::source_code)
    }

    fn labels(&self) -> Option<Box<dyn Iterator<Item = LabeledSpan> + '_>> {
        match self.diagnostics.as_slice() {
            [only] => miette::Diagnostic::labels(only),
            _ => None,
        }
    }

    fn related<'a>(&'a self) -> Option<Box<dyn Iterator<Item = &'a dyn miette::Diagnostic> + 'a>> {
        if self.diagnostics.len() > 1 {
            Some(Box::new(
                self.diagnostics
                    .iter()
                    .map(|d| d as &dyn miette::Diagnostic),
            ))
        } else {
            None
        }
    }
}

/// Problems collected by one phase, as byte spans.
#[derive(Debug, Default)]
pub(crate) struct Diags {
    items: Vec<(Span, String, Option<String>)>,
}

impl Diags {
    /// Records a problem without a hint.
    pub(crate) fn error(&mut self, span: Span, message: impl Into<String>) {
        self.items.push((span, message.into(), None));
    }

    /// Records a problem with a hint.
    pub(crate) fn error_hint(
        &mut self,
        span: Span,
        message: impl Into<String>,
        hint: impl Into<String>,
    ) {
        self.items.push((span, message.into(), Some(hint.into())));
    }

    /// Records a problem with an optional hint.
    pub(crate) fn push(&mut self, span: Span, message: String, hint: Option<String>) {
        self.items.push((span, message, hint));
    }

    /// Whether nothing was recorded.
    pub(crate) fn is_empty(&self) -> bool {
        self.items.is_empty()
    }

    /// The recorded problems as an error, in source order.
    pub(crate) fn into_error(mut self, source: &Source) -> SpecError {
        self.items
            .sort_by_key(|(span, _, _)| (span.start, span.end));
        let shared = Arc::new(NamedSource::new(&source.name, source.text.to_string()));
        let diagnostics = self
            .items
            .into_iter()
            .map(|(span, message, hint)| {
                let span = source.clamp(span);
                let (line, column) = source.line_col(span.start);
                let snippet = source.longest_line_around(&span) <= MAX_SNIPPET_LINE;
                Diagnostic {
                    file: source.name.clone(),
                    line,
                    column,
                    span,
                    message,
                    hint,
                    located: true,
                    snippet,
                    source: Arc::clone(&shared),
                }
            })
            .collect();
        SpecError { diagnostics }
    }
}

/// The spec source with its line index.
#[derive(Debug)]
pub(crate) struct Source<'a> {
    /// The file name to report.
    pub(crate) name: String,
    /// The text.
    pub(crate) text: &'a str,
    /// Byte offsets of the line starts.
    line_starts: Vec<usize>,
}

impl<'a> Source<'a> {
    /// Indexes `text`.
    pub(crate) fn new(text: &'a str, name: &str) -> Self {
        let mut line_starts = vec![0];
        line_starts.extend(text.match_indices('\n').map(|(i, _)| i + 1));
        Source {
            name: name.to_string(),
            text,
            line_starts,
        }
    }

    /// Clamps a span to the text and to character boundaries.
    fn clamp(&self, span: Span) -> Span {
        let fix = |mut i: usize| {
            i = i.min(self.text.len());
            while !self.text.is_char_boundary(i) {
                i -= 1;
            }
            i
        };
        let start = fix(span.start);
        let end = fix(span.end).max(start);
        start..end
    }

    /// 1-based line and column (in characters) of a byte offset.
    pub(crate) fn line_col(&self, offset: usize) -> (usize, usize) {
        let offset = offset.min(self.text.len());
        let line = self.line_starts.partition_point(|&s| s <= offset);
        // `line_starts` begins with 0 ≤ offset, so `line` ≥ 1.
        let start = self
            .line_starts
            .get(line.saturating_sub(1))
            .copied()
            .unwrap_or(0);
        let column = self
            .text
            .get(start..offset)
            .map_or(1, |s| s.chars().count() + 1);
        (line, column)
    }

    /// The length in bytes of the longest line a snippet of `span` shows: the lines it
    /// covers and the one before and after.
    fn longest_line_around(&self, span: &Span) -> usize {
        let first = self.line_col(span.start).0.saturating_sub(1).max(1);
        let last = self.line_col(span.end).0 + 1;
        (first..=last)
            .map(|line| {
                let start = self
                    .line_starts
                    .get(line - 1)
                    .copied()
                    .unwrap_or(self.text.len());
                let end = self
                    .line_starts
                    .get(line)
                    .copied()
                    .unwrap_or(self.text.len());
                end.saturating_sub(start)
            })
            .max()
            .unwrap_or(0)
    }

    /// 1-based line of a byte offset.
    pub(crate) fn line(&self, offset: usize) -> usize {
        self.line_col(offset).0
    }
}
