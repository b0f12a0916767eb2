//! parakin's output files written atomically: each is written to a temporary file in the
//! same folder and renamed over its path once complete, so that a run killed at any moment
//! leaves every output either as it was before or complete (a rename within one file system
//! is atomic). The command line's reports, the plots and pictures, and the cache of
//! specialised libraries write through it.
#![deny(missing_docs)]
// No panics on user input: no unwrap, expect or unchecked index outside tests.
#![cfg_attr(
    not(test),
    warn(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)
)]

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// A name for a temporary file beside `path`, unique within this process and among
/// processes (it holds the process id), hidden (a leading dot) and ending in `.ext` (the
/// plot backends choose the format by it; no extension when `ext` is empty).
pub fn temporary_path(path: &Path, ext: &str) -> PathBuf {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let name = path
        .file_name()
        .map_or_else(|| "output".into(), |n| n.to_string_lossy().into_owned());
    let dot = if ext.is_empty() { "" } else { "." };
    path.with_file_name(format!(
        ".{name}.{}-{n}.partial{dot}{ext}",
        std::process::id()
    ))
}

/// [`temporary_path`] with `path`'s own extension.
fn temporary_beside(path: &Path) -> PathBuf {
    let ext = path.extension().map(|e| e.to_string_lossy().into_owned());
    temporary_path(path, ext.as_deref().unwrap_or(""))
}

/// Writes what `write` produces to `path` atomically. On any error the temporary file is
/// removed and `path` is left as it was; the error names `path`.
pub fn write_with(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), String> {
    let failed = |e: std::io::Error| format!("cannot write {}: {e}", path.display());
    let tmp = temporary_beside(path);
    let result = (|| {
        let file = std::fs::File::create(&tmp)?;
        let mut out = std::io::BufWriter::new(file);
        write(&mut out)?;
        let file = out
            .into_inner()
            .map_err(std::io::IntoInnerError::into_error)?;
        // On disk before the rename, so that a crash cannot leave a complete name over
        // incomplete contents.
        file.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(failed)
}

/// Writes `contents` to `path` atomically (see [`write_with`]).
pub fn write(path: &Path, contents: impl AsRef<[u8]>) -> Result<(), String> {
    write_with(path, |out| out.write_all(contents.as_ref()))
}

/// Runs `draw` on a temporary path beside `path` ending in `.ext` and renames the file it
/// leaves there over `path` if it succeeds; removes it otherwise. For writers that open
/// the file themselves (the plot backends).
pub fn write_by<E>(
    path: &Path,
    ext: &str,
    draw: impl FnOnce(&Path) -> Result<(), E>,
    rename_failed: impl FnOnce(std::io::Error) -> E,
) -> Result<(), E> {
    let tmp = temporary_path(path, ext);
    match draw(&tmp) {
        Ok(()) => std::fs::rename(&tmp, path).map_err(|e| {
            let _ = std::fs::remove_file(&tmp);
            rename_failed(e)
        }),
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            Err(e)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("parakin-atomic-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("a scratch folder");
        dir
    }

    fn entries(dir: &Path) -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(dir)
            .expect("read the folder")
            .map(|e| {
                e.expect("an entry")
                    .file_name()
                    .to_string_lossy()
                    .into_owned()
            })
            .collect();
        names.sort();
        names
    }

    #[test]
    fn a_write_replaces_the_file_whole_and_leaves_nothing_else() {
        let dir = scratch("replace");
        let path = dir.join("out.json");
        write(&path, "old\n").expect("first write");
        write(&path, "new\n").expect("second write");
        assert_eq!(std::fs::read_to_string(&path).expect("read"), "new\n");
        assert_eq!(entries(&dir), ["out.json"]);
    }

    #[test]
    fn a_failed_write_leaves_the_old_file_and_no_temporary() {
        let dir = scratch("fail");
        let path = dir.join("out.csv");
        write(&path, "complete\n").expect("first write");
        let err = write_with(&path, |out| {
            out.write_all(b"half of it")?;
            Err(std::io::Error::other("killed halfway"))
        })
        .expect_err("the writer fails");
        assert!(
            err.contains("out.csv") && err.contains("killed halfway"),
            "{err}"
        );
        assert_eq!(std::fs::read_to_string(&path).expect("read"), "complete\n");
        assert_eq!(entries(&dir), ["out.csv"]);
    }

    #[test]
    fn while_a_write_runs_the_old_file_is_untouched() {
        let dir = scratch("during");
        let path = dir.join("out.txt");
        write(&path, "before").expect("first write");
        write_with(&path, |out| {
            out.write_all(b"aft")?;
            out.flush()?;
            // Halfway through: the path still holds the old contents, the new ones are in
            // a hidden temporary file beside it.
            assert_eq!(std::fs::read_to_string(&path)?, "before");
            let names = entries(&dir);
            assert_eq!(names.len(), 2, "{names:?}");
            assert!(
                names
                    .iter()
                    .any(|n| n.starts_with(".out.txt.") && n.ends_with(".partial.txt")),
                "{names:?}"
            );
            out.write_all(b"er")
        })
        .expect("second write");
        assert_eq!(std::fs::read_to_string(&path).expect("read"), "after");
        assert_eq!(entries(&dir), ["out.txt"]);
    }

    #[test]
    fn a_missing_folder_is_an_error_naming_the_path() {
        let dir = scratch("missing");
        let path = dir.join("no/such/folder/out.json");
        let err = write(&path, "x").expect_err("no folder");
        assert!(err.contains("out.json"), "{err}");
    }
}
