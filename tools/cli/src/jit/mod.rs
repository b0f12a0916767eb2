//! Specialisation of a spec that is not built into this parakin, at run time.
//!
//! The plant, the planner, the controllers and the identification's data collection are
//! generic over a mechanism's fixed-size kernels, so running them on a new spec means
//! compiling them for it. [`specialise`] builds, once per spec text, the smallest unit that
//! must be monomorphised: a `cdylib` of the spec's generated kernels (generated here, by
//! this binary's own code generator), the embeddable crates (`parakin-kernel`,
//! `parakin-distribution`, `parakin-runtime`) and the generic part of `parakin-sim` (no
//! faer, plots or command line; nalgebra for the identification's small matrices), behind the narrow C interface of [`abi`]. It
//! loads the library with `libloading`; the dense solves run back in this binary
//! (`parakin_sim::dense`), and so do the reports.
//!
//! **Sources.** The crates' sources travel inside this binary (embedded at build time:
//! `build.rs`), and are written into the cache, so an installed `parakin` needs no checkout.
//!
//! **Cache** ([`cache`]): `$PARAKIN_CACHE_DIR`, else the user's cache directory
//! (`$XDG_CACHE_HOME/parakin` or `~/.cache/parakin`; `~/Library/Caches/parakin` on macOS,
//! `%LOCALAPPDATA%\parakin` on Windows), then `jit/VERSION-BUILD/` for this parakin's
//! version and build (a hash of every source that shapes the library), one folder per spec
//! text under `specs/NAME-HASH/`, one cargo target folder for all of them (the dependencies
//! are compiled once). An entry is loaded only if its key (version, build, spec hash),
//! interface version and content hash all match; otherwise it is rebuilt. Builds hold a lock
//! file, and finished libraries are moved into place by rename, so two processes never see
//! a half-written entry.
//!
//! A Rust toolchain (`cargo`, or `$CARGO`) is needed the first time a spec is specialised;
//! later runs load the cached library without it.
//!
//! **As a library** (the command line's `simulate`, `identify` and `tune`, and the Python
//! bindings): [`specialise`] the spec's text, then [`Specialised::run`] one strategy in one
//! scenario along any [`Sampler`] (the swing, a trajectory description) — the same
//! `parakin_sim::experiment::run` as on built-in kernels — or [`Specialised::identify`], or
//! [`Specialised::tune`];
//! [`Specialised::description`] tells the mechanism's sizes and roles. A [`Specialised`]
//! is `Send + Sync`: runs may go in parallel.

pub mod abi;
mod build;
pub mod cache;
mod error;
mod library;
mod sources;

pub use library::{Sampler, Specialised};

pub use error::{JitError, Progress};
pub use sources::build_id;

/// The specialised library of the spec `text` (reported as `shown`): loaded from the cache,
/// or built first (then `progress` says how far the build is).
pub fn specialise(text: &str, shown: &str, progress: Progress) -> Result<Specialised, JitError> {
    let mechanism = parakin_model::parse(text, shown).map_err(|e| JitError::Spec(e.to_string()))?;
    let cache = cache::Cache::from_env()?;
    let entry = cache.entry(&mechanism.name, text);
    match Specialised::load(&entry) {
        Ok(library) => return Ok(library),
        Err(cache::Stale::Missing) => {}
        Err(cache::Stale::Damaged(why)) => {
            if progress == Progress::Stderr {
                eprintln!(
                    "parakin: the cached kernels of `{}` are not usable ({why}); rebuilding",
                    mechanism.name
                );
            }
        }
    }
    let _lock = cache.lock()?;
    // Another process may have built it while this one waited for the lock.
    if let Ok(library) = Specialised::load(&entry) {
        return Ok(library);
    }
    build::build(&cache, &entry, &mechanism, text, shown, progress)?;
    match Specialised::load(&entry) {
        Ok(library) => Ok(library),
        // cargo's own copy may be the damaged one: built again from scratch, once.
        Err(_) => {
            build::forget(&cache, &entry);
            build::build(&cache, &entry, &mechanism, text, shown, progress)?;
            Specialised::load(&entry).map_err(|e| {
                JitError::Library(format!(
                    "the library just built for `{}` does not load: {e}",
                    mechanism.name
                ))
            })
        }
    }
}
