//! Embeds what `parakin simulate` and `parakin identify` need to specialise a spec that is
//! not built in (`src/jit`), so that an installed binary needs no source checkout: the
//! sources of the crates the specialised library is built from (`parakin-kernel`,
//! `parakin-distribution`, `parakin-runtime`, `parakin-sim`: their manifests and `src/`),
//! the workspace's manifest and lock file, and the library's own files (`jit/lib.rs`,
//! `jit/library.toml`, `src/jit/abi.rs` and its submodules under `src/jit/abi/`). Writes `OUT_DIR/jit_sources.rs` with them and `BUILD_ID`, a hash of
//! all of them and of the code generator's and the spec model's sources: the cache key of
//! this build's specialised libraries.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The crates the library is built from, relative to the workspace.
const CRATES: [&str; 4] = ["kernel", "distribution", "runtime", "tools/sim"];
/// Sources that shape the generated kernels without being embedded.
const GENERATORS: [&str; 2] = ["codegen/src", "model/src"];

fn files_under(dir: &Path, out: &mut Vec<PathBuf>) -> Result<(), String> {
    let listing =
        std::fs::read_dir(dir).map_err(|e| format!("cannot list {}: {e}", dir.display()))?;
    for entry in listing {
        let path = entry
            .map_err(|e| format!("cannot list {}: {e}", dir.display()))?
            .path();
        if path.is_dir() {
            files_under(&path, out)?;
        } else {
            out.push(path);
        }
    }
    Ok(())
}

fn fnv(hash: &mut u64, bytes: &[u8]) {
    for b in bytes {
        *hash ^= u64::from(*b);
        *hash = hash.wrapping_mul(0x0100_0000_01b3);
    }
}

fn relative(root: &Path, path: &Path) -> Result<String, String> {
    let rel = path
        .strip_prefix(root)
        .map_err(|_| format!("{} is outside {}", path.display(), root.display()))?;
    let parts: Vec<String> = rel
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    Ok(parts.join("/"))
}

/// Writes to `out` the constant `constant` (documented `doc`): the (path relative to
/// `base`, text) of each of `paths`, included at compile time; hashes each path and text
/// into `hash`.
fn embed_list(
    out: &mut String,
    hash: &mut u64,
    constant: &str,
    doc: &str,
    base: &Path,
    paths: &[PathBuf],
) -> Result<(), String> {
    let _ = writeln!(out, "/// {doc}\npub const {constant}: &[(&str, &str)] = &[");
    for path in paths {
        let name = relative(base, path)?;
        let text =
            std::fs::read(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        fnv(hash, name.as_bytes());
        fnv(hash, &text);
        let _ = writeln!(
            out,
            "    ({name:?}, include_str!({:?})),",
            path.display().to_string()
        );
    }
    out.push_str("];\n");
    Ok(())
}

fn main() -> Result<(), String> {
    let manifest = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").map_err(|e| e.to_string())?);
    let root = manifest
        .join("../..")
        .canonicalize()
        .map_err(|e| format!("the workspace of {}: {e}", manifest.display()))?;
    if !root.join("Cargo.lock").is_file() || !root.join("kernel/Cargo.toml").is_file() {
        return Err(format!(
            "parakin is built from its workspace (the crates it embeds for `simulate --spec` \
             are not next to {})",
            manifest.display()
        ));
    }
    let mut embedded = Vec::new();
    for krate in CRATES {
        let dir = root.join(krate);
        embedded.push(dir.join("Cargo.toml"));
        let mut sources = Vec::new();
        files_under(&dir.join("src"), &mut sources)?;
        sources.sort();
        embedded.extend(sources);
        println!(
            "cargo:rerun-if-changed={}",
            dir.join("Cargo.toml").display()
        );
        println!("cargo:rerun-if-changed={}", dir.join("src").display());
    }
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    fnv(&mut hash, env!("CARGO_PKG_VERSION").as_bytes());
    let mut out = String::new();
    embed_list(
        &mut out,
        &mut hash,
        "FILES",
        "The files of the crates the specialised library is built from: (path in the \
         workspace, text).",
        &root,
        &embedded,
    )?;
    let singles = [
        (
            "ROOT_MANIFEST",
            root.join("Cargo.toml"),
            "the workspace's manifest",
        ),
        ("LOCK", root.join("Cargo.lock"), "the workspace's lock file"),
        (
            "LIBRARY",
            manifest.join("jit/lib.rs"),
            "the library's root module",
        ),
        (
            "LIBRARY_MANIFEST",
            manifest.join("jit/library.toml"),
            "the library's manifest, its package name and paths filled in per spec",
        ),
        (
            "ABI",
            manifest.join("src/jit/abi.rs"),
            "the interface, compiled on both sides",
        ),
    ];
    for (constant, path, what) in &singles {
        let text =
            std::fs::read(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        fnv(&mut hash, &text);
        println!("cargo:rerun-if-changed={}", path.display());
        let _ = writeln!(
            out,
            "/// {what}.\npub const {constant}: &str = include_str!({:?});",
            path.display().to_string()
        );
    }
    // The interface's submodules (`src/jit/abi/`), written beside the library's `abi.rs`.
    let abi_dir = manifest.join("src/jit/abi");
    let mut modules = Vec::new();
    files_under(&abi_dir, &mut modules)?;
    modules.sort();
    embed_list(
        &mut out,
        &mut hash,
        "ABI_MODULES",
        "The interface's submodules: (path under `abi/`, text).",
        &abi_dir,
        &modules,
    )?;
    println!("cargo:rerun-if-changed={}", abi_dir.display());
    for dir in GENERATORS {
        let dir = root.join(dir);
        let mut sources = Vec::new();
        files_under(&dir, &mut sources)?;
        sources.sort();
        for path in sources {
            let text =
                std::fs::read(&path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
            fnv(&mut hash, relative(&root, &path)?.as_bytes());
            fnv(&mut hash, &text);
        }
        println!("cargo:rerun-if-changed={}", dir.display());
    }
    let _ = writeln!(
        out,
        "/// A hash of everything above, of the version and of the code generator's and the \
         spec model's sources.\npub const BUILD_ID: &str = \"{hash:016x}\";"
    );
    let out_dir = PathBuf::from(std::env::var("OUT_DIR").map_err(|e| e.to_string())?);
    std::fs::write(out_dir.join("jit_sources.rs"), out)
        .map_err(|e| format!("cannot write {}: {e}", out_dir.display()))?;
    Ok(())
}
