//! Generates the kernels of `robot.toml` into `OUT_DIR/robot.rs` (module `robot`, type
//! `robot::Robot`, whatever the mechanism's own name). A bad spec fails the build with the
//! spec's located diagnostics.

fn main() -> Result<(), parakin_codegen::build::BuildError> {
    parakin_codegen::build::Builder::new()
        .spec_as("robot.toml", "robot")
        .compile()?;
    Ok(())
}
