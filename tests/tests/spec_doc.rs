//! docs/spec.md's tutorial: the final spec it shows is `docs/tutorial/pan_tilt.toml`
//! verbatim, and that file is a valid mechanism that passes the dynamics check (its
//! compiled kernels are held against the interpreter in `codegen.rs`).

use std::path::{Path, PathBuf};

const TUTORIAL_SPEC: &str = "docs/tutorial/pan_tilt.toml";

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("tests/ sits in the workspace")
        .to_path_buf()
}

#[test]
fn the_spec_reference_shows_the_tutorial_spec_verbatim() {
    let doc = std::fs::read_to_string(root().join("docs/spec.md")).expect("docs/spec.md");
    let text = std::fs::read_to_string(root().join(TUTORIAL_SPEC)).expect(TUTORIAL_SPEC);
    let block = format!("```toml\n{text}```");
    assert!(
        doc.contains(&block),
        "docs/spec.md does not show {TUTORIAL_SPEC} as it is; paste it again"
    );
}

#[test]
fn the_tutorial_spec_parses_and_passes_the_dynamics_check() {
    let m = parakin_model::load(&root().join(TUTORIAL_SPEC)).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(m.name, "pan_tilt");
    assert_eq!((m.dof(), m.actuators.len()), (2, 3));
    let set = parakin_codegen::derive::kernel_set(&m);
    parakin_codegen::check::mass_matrix_at_home(&m, &set).unwrap_or_else(|e| panic!("{e}"));
}
