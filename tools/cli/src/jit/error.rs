//! How a specialisation shows its progress and why it fails: below the cache, the build
//! and the loaded library, which all report through them.

use std::fmt;

/// Whether to show the progress of a build on stderr.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Progress {
    /// A live status line on a terminal, one plain line otherwise.
    Stderr,
    /// Nothing.
    Silent,
}

/// Why a spec could not be specialised.
#[derive(Debug)]
pub enum JitError {
    /// No Rust toolchain to build with.
    NoToolchain {
        /// The mechanism.
        mechanism: String,
        /// The program tried.
        cargo: String,
        /// Why it could not be run.
        reason: String,
    },
    /// The build failed; its output is in `log`.
    BuildFailed {
        /// The mechanism.
        mechanism: String,
        /// cargo's exit status.
        status: String,
        /// The build's output.
        log: std::path::PathBuf,
        /// Its last lines.
        tail: String,
    },
    /// A file of the cache could not be read or written.
    Io(String),
    /// The built library does not load or answer as it must.
    Library(String),
    /// The spec does not generate.
    Spec(String),
}

impl fmt::Display for JitError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            JitError::NoToolchain {
                mechanism,
                cargo,
                reason,
            } => write!(
                f,
                "mechanism `{mechanism}` is not built into this parakin, and compiling its \
                 kernels for the plant and the controllers needs a Rust toolchain: `{cargo}` \
                 could not be run ({reason}). Install one (https://rustup.rs) or point $CARGO \
                 at cargo; it is needed once per spec. Without it, `eval`, `fk`, `swing` and \
                 `workspace` still work on this spec (they interpret it)"
            ),
            JitError::BuildFailed {
                mechanism,
                status,
                log,
                tail,
            } => write!(
                f,
                "building the kernels of `{mechanism}` failed ({status}); the build's output \
                 is in {}{}",
                log.display(),
                if tail.is_empty() {
                    String::new()
                } else {
                    format!(", ending:\n{tail}")
                }
            ),
            JitError::Io(m) | JitError::Library(m) | JitError::Spec(m) => f.write_str(m),
        }
    }
}

impl std::error::Error for JitError {}
