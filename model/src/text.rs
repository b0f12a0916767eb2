//! The raw text of a spec or trajectory file, before TOML sees it: bytes that are not
//! UTF-8 ([`spec_text`]) and a text too large or holding NUL bytes (`check_text`) are
//! located errors. Used by the spec's parse (the crate's root) and the trajectory's alike.

use crate::diagnostic::{Diags, Source, SpecError};
use crate::limits::MAX_SPEC_BYTES;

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
