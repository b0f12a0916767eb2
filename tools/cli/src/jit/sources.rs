//! The sources the specialised library is built from, embedded in this binary by
//! `build.rs` (`FILES`, the workspace's manifest and lock file, the library's own files),
//! and this build's id: below every other part of the specialisation.

include!(concat!(env!("OUT_DIR"), "/jit_sources.rs"));

/// This build's id: a hash of the version and every source the library is built from.
pub fn build_id() -> &'static str {
    BUILD_ID
}
