//! Compiles every spec in `model/specs/` through parakin's build API
//! ([`parakin_codegen::build`], the same call a user's `build.rs` makes) into one module per
//! spec plus the index `mechanisms.rs` in `OUT_DIR`. Files are rewritten only when their
//! bytes change, and cargo reruns this whenever a spec (or the set of specs) changes, so
//! the kernels can never be stale.

use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let manifest = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR")?);
    let workspace = manifest
        .parent()
        .ok_or("generated/ has no parent directory")?;
    parakin_codegen::build::Builder::new()
        .specs_in(workspace.join("model").join("specs"))
        .show_paths_relative_to(workspace)
        .compile()?;
    Ok(())
}
