//! Where the specialised libraries live, what an entry is for, and the build lock.

use super::error::JitError;
use std::fmt;
use std::path::{Path, PathBuf};

/// The environment variable that overrides the cache directory.
pub const CACHE_DIR_VARIABLE: &str = "PARAKIN_CACHE_DIR";

/// The cache directory of the user: `$PARAKIN_CACHE_DIR`, else the platform's cache
/// directory with `parakin` appended; `None` if neither is known.
pub fn user_cache_dir() -> Option<PathBuf> {
    let var = |name: &str| {
        std::env::var_os(name)
            .filter(|v| !v.is_empty())
            .map(PathBuf::from)
    };
    if let Some(dir) = var(CACHE_DIR_VARIABLE) {
        return Some(dir);
    }
    if cfg!(target_os = "windows") {
        return var("LOCALAPPDATA").map(|d| d.join("parakin"));
    }
    if cfg!(target_os = "macos") {
        return var("HOME").map(|d| d.join("Library/Caches/parakin"));
    }
    var("XDG_CACHE_HOME")
        .or_else(|| var("HOME").map(|h| h.join(".cache")))
        .map(|d| d.join("parakin"))
}

/// The libraries of this parakin's version and build.
#[derive(Debug, Clone)]
pub struct Cache {
    root: PathBuf,
    version: String,
    build: String,
}

/// The key of the entry of spec text `text` for `version` and `build`:
/// `VERSION BUILD SPEC-HASH`, what the library reports of itself.
pub fn key(version: &str, build: &str, text: &str) -> String {
    format!(
        "{version} {build} {:016x}",
        parakin_codegen::emit::spec_hash(text)
    )
}

impl Cache {
    /// The cache of this version and build under the user's cache directory.
    pub fn from_env() -> Result<Self, JitError> {
        let dir = user_cache_dir().ok_or_else(|| {
            JitError::Io(format!(
                "no cache directory for the specialised kernels: set {CACHE_DIR_VARIABLE} \
                 (or HOME)"
            ))
        })?;
        Ok(Self::under(
            &dir,
            env!("CARGO_PKG_VERSION"),
            super::sources::build_id(),
        ))
    }

    /// The cache of `version` and `build` under `dir`.
    pub fn under(dir: &Path, version: &str, build: &str) -> Self {
        Self {
            root: dir.join("jit").join(format!("{version}-{build}")),
            version: version.to_string(),
            build: build.to_string(),
        }
    }

    /// Its folder.
    pub fn root(&self) -> &Path {
        &self.root
    }

    /// The embedded sources' folder.
    pub fn sources(&self) -> PathBuf {
        self.root.join("sources")
    }

    /// The cargo target folder of all builds.
    pub fn target(&self) -> PathBuf {
        self.root.join("target")
    }

    /// The entry of the spec text `text` of mechanism `name`.
    pub fn entry(&self, name: &str, text: &str) -> Entry {
        let hash = parakin_codegen::emit::spec_hash(text);
        // The folder's name is for people; the key decides.
        let readable: String = name
            .chars()
            .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
            .take(40)
            .collect();
        Entry {
            dir: self
                .root
                .join("specs")
                .join(format!("{readable}-{hash:016x}")),
            key: key(&self.version, &self.build, text),
            hash,
        }
    }

    /// Holds the lock of the builds of this cache until dropped (waiting for it).
    pub fn lock(&self) -> Result<Lock, JitError> {
        std::fs::create_dir_all(&self.root).map_err(|e| io(&self.root, e))?;
        Lock::acquire(&self.root.join("build.lock"))
    }
}

fn io(path: &Path, e: std::io::Error) -> JitError {
    JitError::Io(format!("{}: {e}", path.display()))
}

/// The cached library of one spec text.
#[derive(Debug, Clone)]
pub struct Entry {
    dir: PathBuf,
    key: String,
    hash: u64,
}

/// Why an entry is not loaded.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Stale {
    /// There is none.
    Missing,
    /// It is there but not this spec's, not this build's, or damaged.
    Damaged(String),
}

impl fmt::Display for Stale {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Stale::Missing => f.write_str("not built yet"),
            Stale::Damaged(why) => f.write_str(why),
        }
    }
}

/// The manifest of an entry: what it is for, and which library file with which content.
const MANIFEST: &str = "entry";

/// FNV-1a 64 of `bytes`.
pub fn content_hash(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

impl Entry {
    /// Its folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// `VERSION BUILD SPEC-HASH`.
    pub fn key(&self) -> &str {
        &self.key
    }

    /// The spec text's hash.
    pub fn spec_hash(&self) -> u64 {
        self.hash
    }

    /// The log of its last build.
    pub fn log(&self) -> PathBuf {
        self.dir.join("build.log")
    }

    /// The library file to load: the one the manifest names, its content checked.
    pub fn library(&self) -> Result<PathBuf, Stale> {
        let manifest = self.dir.join(MANIFEST);
        let text = match std::fs::read_to_string(&manifest) {
            Ok(text) => text,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Err(Stale::Missing),
            Err(e) => return Err(Stale::Damaged(format!("{}: {e}", manifest.display()))),
        };
        let mut lines = text.lines();
        let (Some(key), Some(file), Some(hash)) = (lines.next(), lines.next(), lines.next()) else {
            return Err(Stale::Damaged(format!(
                "{} is incomplete",
                manifest.display()
            )));
        };
        if key != self.key {
            return Err(Stale::Damaged(format!(
                "{} is for `{key}`, not `{}`",
                manifest.display(),
                self.key
            )));
        }
        if file.contains(['/', '\\']) || file.starts_with('.') {
            return Err(Stale::Damaged(format!(
                "{} names a file outside its folder",
                manifest.display()
            )));
        }
        let path = self.dir.join(file);
        let bytes =
            std::fs::read(&path).map_err(|e| Stale::Damaged(format!("{}: {e}", path.display())))?;
        let found = format!("{:016x}", content_hash(&bytes));
        if found != hash {
            return Err(Stale::Damaged(format!(
                "{} has changed since it was built (content hash {found}, built {hash})",
                path.display()
            )));
        }
        Ok(path)
    }

    /// Installs the library `built` as this entry's: copied in under a name of its content
    /// and published by renaming the manifest into place; older libraries are removed.
    pub fn install(&self, built: &Path) -> Result<PathBuf, JitError> {
        let bytes = std::fs::read(built).map_err(|e| io(built, e))?;
        let hash = format!("{:016x}", content_hash(&bytes));
        let name = format!(
            "{}parakin-{hash}{}",
            std::env::consts::DLL_PREFIX,
            std::env::consts::DLL_SUFFIX
        );
        let path = self.dir.join(&name);
        crate::atomic::write(&path, &bytes).map_err(JitError::Io)?;
        let manifest = format!("{}\n{name}\n{hash}\n", self.key);
        crate::atomic::write(&self.dir.join(MANIFEST), manifest).map_err(JitError::Io)?;
        if let Ok(listing) = std::fs::read_dir(&self.dir) {
            for old in listing.flatten() {
                let file = old.file_name().to_string_lossy().into_owned();
                if file != name
                    && file.starts_with(&format!("{}parakin-", std::env::consts::DLL_PREFIX))
                    && file.ends_with(std::env::consts::DLL_SUFFIX)
                {
                    // A process that has it loaded keeps its mapping.
                    let _ = std::fs::remove_file(old.path());
                }
            }
        }
        Ok(path)
    }
}

/// An exclusive lock on a file, released when dropped.
#[derive(Debug)]
pub struct Lock {
    #[cfg(unix)]
    _file: std::fs::File,
    #[cfg(not(unix))]
    path: PathBuf,
}

impl Lock {
    #[cfg(unix)]
    fn acquire(path: &Path) -> Result<Self, JitError> {
        use std::os::fd::AsRawFd;
        let file = std::fs::OpenOptions::new()
            .create(true)
            .truncate(false)
            .write(true)
            .open(path)
            .map_err(|e| io(path, e))?;
        loop {
            // SAFETY: `flock` on a descriptor this function owns; it only blocks.
            let done = unsafe { libc::flock(file.as_raw_fd(), libc::LOCK_EX) };
            if done == 0 {
                return Ok(Self { _file: file });
            }
            let e = std::io::Error::last_os_error();
            if e.kind() != std::io::ErrorKind::Interrupted {
                return Err(io(path, e));
            }
        }
    }

    /// Without `flock`: the file created exclusively, waited for while another holds it
    /// (taken over after ten minutes, the holder presumed dead).
    #[cfg(not(unix))]
    fn acquire(path: &Path) -> Result<Self, JitError> {
        let start = std::time::Instant::now();
        loop {
            match std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(path)
            {
                Ok(_) => return Ok(Self { path: path.into() }),
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    if start.elapsed() > std::time::Duration::from_secs(600) {
                        let _ = std::fs::remove_file(path);
                    }
                    std::thread::sleep(std::time::Duration::from_millis(200));
                }
                Err(e) => return Err(io(path, e)),
            }
        }
    }
}

#[cfg(not(unix))]
impl Drop for Lock {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn entries_are_keyed_by_version_build_and_spec_text() {
        let dir = Path::new("/cache");
        let cache = Cache::under(dir, "0.1.0", "00ff");
        let a = cache.entry("robot", "[mechanism]\nname = \"robot\"\n");
        let b = cache.entry("robot", "[mechanism]\nname = \"robot\"\n# edited\n");
        // Specs that share a name never share an entry.
        assert_ne!(a.dir(), b.dir());
        assert_ne!(a.key(), b.key());
        // Another version's, or another build's, entry of the same text is elsewhere and
        // keyed otherwise.
        for other in [
            Cache::under(dir, "0.2.0", "00ff"),
            Cache::under(dir, "0.1.0", "0100"),
        ] {
            let c = other.entry("robot", "[mechanism]\nname = \"robot\"\n");
            assert_ne!(a.dir(), c.dir());
            assert_ne!(a.key(), c.key());
        }
        assert!(a.key().starts_with("0.1.0 00ff "), "{}", a.key());
    }

    #[test]
    fn an_entry_of_another_key_or_content_is_not_loaded() {
        let dir = std::env::temp_dir().join(format!("parakin-cache-test-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let cache = Cache::under(&dir, "0.1.0", "00ff");
        let entry = cache.entry("robot", "text");
        assert_eq!(entry.library(), Err(Stale::Missing));
        std::fs::create_dir_all(entry.dir()).expect("entry folder");
        let built = dir.join("built.so");
        std::fs::write(&built, b"a library").expect("write");
        let path = entry.install(&built).expect("install");
        assert_eq!(entry.library().as_ref(), Ok(&path));
        // The same folder read for another version's key: refused.
        let other = Cache::under(&dir, "0.1.0", "00ff").entry("robot", "text");
        let foreign = Entry {
            key: key("0.0.9", "00ff", "text"),
            ..other
        };
        assert!(matches!(foreign.library(), Err(Stale::Damaged(_))));
        // A damaged library: refused.
        std::fs::write(&path, b"a librarz").expect("write");
        assert!(matches!(entry.library(), Err(Stale::Damaged(_))));
        let _ = std::fs::remove_dir_all(&dir);
    }
}
