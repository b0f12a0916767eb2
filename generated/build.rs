//! Runs parakin's code generator on every spec in `model/specs/` and writes one module per
//! spec plus an index into `OUT_DIR`. Files are rewritten only when their bytes change, and
//! cargo is told to rerun whenever a spec (or the set of specs) changes, so the kernels can
//! never be stale.

use std::path::{Path, PathBuf};

fn write_if_changed(path: &Path, contents: &str) -> std::io::Result<()> {
    if std::fs::read_to_string(path).is_ok_and(|old| old == contents) {
        return Ok(());
    }
    std::fs::write(path, contents)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let manifest = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR")?);
    let workspace = manifest
        .parent()
        .ok_or("generated/ has no parent directory")?;
    let specs_dir = workspace.join("model").join("specs");
    let out_dir = PathBuf::from(std::env::var("OUT_DIR")?);
    println!("cargo:rerun-if-changed={}", specs_dir.display());

    let mut specs: Vec<PathBuf> = std::fs::read_dir(&specs_dir)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    specs.sort();

    let mut modules = Vec::new();
    for path in &specs {
        println!("cargo:rerun-if-changed={}", path.display());
        let text = std::fs::read_to_string(path)?;
        let shown = path
            .strip_prefix(workspace)
            .unwrap_or(path)
            .display()
            .to_string();
        let mechanism = match parakin_model::parse(&text, &shown) {
            Ok(m) => m,
            Err(e) => {
                // A bad spec fails the build with the spec's own diagnostics.
                return Err(format!("spec {shown} is invalid:\n{e}").into());
            }
        };
        let module = parakin_codegen::emit::generate(&mechanism, &text, &shown)?;
        write_if_changed(&out_dir.join(format!("{}.rs", module.name)), &module.source)?;
        modules.push(module);
    }
    let index = parakin_codegen::emit::module_index(&modules)?;
    write_if_changed(&out_dir.join("mechanisms.rs"), &index)?;
    Ok(())
}
