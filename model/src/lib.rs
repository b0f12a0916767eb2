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
pub mod mechanism;
pub mod names;
mod raw;
mod resolve;
mod suggest;
pub mod trajectory;
pub mod tree_kinematics;
mod validate;

pub use diagnostic::{Diagnostic, SpecError};
pub use mechanism::*;
pub use trajectory::Trajectory;

use diagnostic::{Diags, Source};

/// The reference robot's spec, embedded so that every command has a default.
pub const REFERENCE_SPEC: &str = include_str!("../specs/three_platform.toml");
/// The file name the embedded reference spec is reported under.
pub const REFERENCE_SPEC_NAME: &str = "model/specs/three_platform.toml";

/// The largest spec (or trajectory) file parakin reads, in bytes (1 MiB: the largest
/// built-in spec is 10 kB). A larger file is refused before it is parsed, at the byte where
/// it crosses the limit.
pub const MAX_SPEC_BYTES: usize = 1 << 20;

/// The most actuators a mechanism may have: the embeddable path's limit. The redundant
/// force distribution and the coordination solve in stack scratch of at most 16 rows
/// (`parakin_distribution::linalg::MAX_DIM`), so a spec with more actuators could be
/// derived but never controlled; validation refuses it instead.
pub const MAX_ACTUATORS: usize = 16;

/// The most generalised coordinates (degrees of freedom): at most one per actuator, since
/// every coordinate needs a position actuator, so [`MAX_ACTUATORS`].
pub const MAX_COORDINATES: usize = MAX_ACTUATORS;

/// The most limbs, passive ones included. Each adds a constraint to the derivation, whose
/// size grows with the limbs times the coordinates; four per actuator is far beyond any
/// mechanism of our field and keeps a hand-typed spec from stalling the code generator.
pub const MAX_LIMBS: usize = 4 * MAX_ACTUATORS;

/// Parses, resolves and validates a spec given as bytes, as read from a file (see
/// [`spec_text`] for text that is not UTF-8).
pub fn parse_bytes(bytes: &[u8], file_name: &str) -> Result<Mechanism, SpecError> {
    parse(spec_text(bytes, file_name)?, file_name)
}

/// The bytes of a spec (or trajectory) file as text: bytes that are not UTF-8 are an error
/// located at the first invalid byte (the line:column of the valid text before it, and the
/// byte offset in the message).
pub fn spec_text<'a>(bytes: &'a [u8], file_name: &str) -> Result<&'a str, SpecError> {
    std::str::from_utf8(bytes).map_err(|e| {
        let text = String::from_utf8_lossy(bytes);
        let src = Source::new(&text, file_name);
        let offset = e.valid_up_to();
        let byte = bytes.get(offset).copied().unwrap_or(0);
        let mut diags = Diags::default();
        diags.error_hint(
            offset..offset + 1,
            format!("invalid UTF-8: byte 0x{byte:02X} at byte offset {offset}"),
            "parakin reads UTF-8 text; save the file as UTF-8",
        );
        diags.into_error(&src)
    })
}

/// The checks of the raw text before TOML sees it: its size ([`MAX_SPEC_BYTES`]) and NUL
/// bytes (TOML forbids control characters; a NUL usually means a binary file).
pub(crate) fn check_text(src: &Source<'_>) -> Result<(), SpecError> {
    let text = src.text;
    let mut diags = Diags::default();
    if text.len() > MAX_SPEC_BYTES {
        let at = MAX_SPEC_BYTES;
        diags.error_hint(
            at..at,
            format!(
                "the file is {} bytes, more than the {MAX_SPEC_BYTES} parakin reads \
                 (byte offset {at} is past the limit)",
                text.len()
            ),
            "a spec or trajectory takes a few kB; is this the right file?",
        );
    } else if let Some(at) = text.find('\0') {
        diags.error_hint(
            at..at + 1,
            format!("NUL byte at byte offset {at}"),
            "parakin reads text; a NUL byte usually means a binary or corrupted file",
        );
    }
    if diags.is_empty() {
        Ok(())
    } else {
        Err(diags.into_error(src))
    }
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
