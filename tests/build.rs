//! Compiles the specs that are not reference mechanisms — the oracle's general test
//! mechanism, the embed example's robot and the pan-tilt head of docs/spec.md's tutorial —
//! through parakin's build API into this crate, so that `cargo test` proves their generated code compiles outside
//! `parakin-generated` and the tests can hold the compiled kernels against the interpreter.

use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let manifest = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR")?);
    let root = manifest.parent().ok_or("tests/ has no parent directory")?;
    parakin_codegen::build::Builder::new()
        .spec_as(
            root.join("codegen/tests/oracle/general.toml"),
            "oracle_general",
        )
        .spec_as(root.join("examples/embed/robot.toml"), "embed_robot")
        .spec_as(
            root.join("docs/tutorial/pan_tilt.toml"),
            "tutorial_pan_tilt",
        )
        .show_paths_relative_to(root)
        .index_file(Some("test_mechanisms.rs"))
        .compile()?;
    Ok(())
}
