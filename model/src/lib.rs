//! parakin's mechanism description.
//!
//! A spec file (TOML, see `specs/three_platform.toml`) goes through fixed phases:
//! parse → resolve names and parameters → validate → [`Mechanism`]. The first phase that
//! finds a problem stops there and reports every problem it found as a [`SpecError`].
//!
//! # The spec format
//!
//! The format has one description, `docs/spec.md` in the repository: every field with its
//! units, default and checks, the conventions (frames, units, names, the signs of forces),
//! the errors, the limits on hostile input, and a tutorial that writes a new mechanism from
//! an empty file. What a spec resolves into is [`mechanism`] ([`Mechanism`], [`Dyad`], …).
//! Trajectories in a mechanism's coordinates have a TOML description of their own, parsed
//! against a mechanism with the same diagnostics: see [`trajectory`]. The poses of a
//! mechanism's bodies at a configuration are [`tree_kinematics`]; what the outputs call its
//! coordinates and actuators, with their units, [`names`].
//!
//! ```
//! let m = parakin_model::reference();
//! assert_eq!(m.name, "three_platform");
//! assert_eq!(m.dof(), 5);
//! ```
#![deny(missing_docs)]
// No panics on user input: no unwrap, expect or unchecked index outside tests.
#![cfg_attr(
    not(test),
    warn(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)
)]

mod diagnostic;
mod expr;
mod limits;
pub mod mechanism;
pub mod names;
mod raw;
mod resolve;
mod suggest;
mod text;
pub mod trajectory;
pub mod tree_kinematics;
mod validate;

pub use diagnostic::{Diagnostic, SpecError};
pub use limits::{MAX_ACTUATORS, MAX_COORDINATES, MAX_LIMBS, MAX_SPEC_BYTES};
pub use mechanism::*;
pub use text::spec_text;
pub use trajectory::TrajectoryDescription;

use diagnostic::{Diags, Source};
use text::check_text;

/// The reference robot's spec, embedded so that every command has a default.
pub const REFERENCE_SPEC: &str = include_str!("../specs/three_platform.toml");
/// The file name the embedded reference spec is reported under.
pub const REFERENCE_SPEC_NAME: &str = "model/specs/three_platform.toml";

/// Parses, resolves and validates a spec given as bytes, as read from a file (see
/// [`spec_text`] for text that is not UTF-8).
pub fn parse_bytes(bytes: &[u8], file_name: &str) -> Result<Mechanism, SpecError> {
    parse(spec_text(bytes, file_name)?, file_name)
}

/// Parses, resolves and validates a spec; `file_name` is what diagnostics call the file.
pub fn parse(source: &str, file_name: &str) -> Result<Mechanism, SpecError> {
    let src = Source::new(source, file_name);
    check_text(&src)?;
    let mut diags = Diags::default();
    let Some(spec) = raw::parse(source, &mut diags) else {
        return Err(diags.into_error(&src));
    };
    let draft = resolve::resolve(&spec, &src).map_err(|d| d.into_error(&src))?;
    validate::validate(draft, &src).map_err(|d| d.into_error(&src))
}

/// Reads and parses a spec file; an unreadable file is a [`SpecError`] naming the path.
pub fn load(path: &std::path::Path) -> Result<Mechanism, SpecError> {
    let bytes = std::fs::read(path).map_err(|e| SpecError::unreadable(path, &e))?;
    parse_bytes(&bytes, &path.display().to_string())
}

/// The reference mechanism, from the embedded [`REFERENCE_SPEC`].
#[allow(clippy::expect_used)] // Invariant: the embedded spec parses (tests/reference.rs).
pub fn reference() -> Mechanism {
    parse(REFERENCE_SPEC, REFERENCE_SPEC_NAME).expect("the embedded reference spec is valid")
}
