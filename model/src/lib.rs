//! parakin's mechanism description.
//!
//! A spec file (TOML, see `specs/three_platform.toml`) goes through fixed phases:
//! parse → resolve names and parameters → validate → [`Mechanism`]. The first phase that
//! finds a problem stops there and reports every problem it found as a [`SpecError`].
//!
//! ```
//! let m = parakin_model::reference();
//! assert_eq!(m.name, "three_platform");
//! assert_eq!(m.dof(), 5);
//! ```
#![deny(missing_docs)]

mod diagnostic;
mod expr;
pub mod mechanism;
mod raw;
mod resolve;
mod suggest;
mod validate;

pub use diagnostic::{Diagnostic, SpecError};
pub use mechanism::*;

use diagnostic::{Diags, Source};

/// The reference robot's spec, embedded so that every command has a default.
pub const REFERENCE_SPEC: &str = include_str!("../specs/three_platform.toml");
/// The file name the embedded reference spec is reported under.
pub const REFERENCE_SPEC_NAME: &str = "model/specs/three_platform.toml";

/// Parses, resolves and validates a spec; `file_name` is what diagnostics call the file.
pub fn parse(source: &str, file_name: &str) -> Result<Mechanism, SpecError> {
    let src = Source::new(source, file_name);
    let mut diags = Diags::default();
    let Some(spec) = raw::parse(source, &mut diags) else {
        return Err(diags.into_error(&src));
    };
    let draft = resolve::resolve(&spec, &src).map_err(|d| d.into_error(&src))?;
    validate::validate(draft, &src).map_err(|d| d.into_error(&src))
}

/// Reads and parses a spec file; an unreadable file is a [`SpecError`] naming the path.
pub fn load(path: &std::path::Path) -> Result<Mechanism, SpecError> {
    let text = std::fs::read_to_string(path).map_err(|e| SpecError::unreadable(path, &e))?;
    parse(&text, &path.display().to_string())
}

/// The reference mechanism, from the embedded [`REFERENCE_SPEC`].
pub fn reference() -> Mechanism {
    // Invariant: the embedded reference spec parses (tested by `tests/reference.rs`).
    parse(REFERENCE_SPEC, REFERENCE_SPEC_NAME).expect("the embedded reference spec is valid")
}
