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

#[test]
fn the_tutorial_mistakes_give_the_errors_it_quotes() {
    let text = std::fs::read_to_string(root().join(TUTORIAL_SPEC)).expect(TUTORIAL_SPEC);
    for (from, to, expected) in [
        (
            "to = \"h3\"",
            "to = \"h4\"",
            "pan_tilt.toml:75:6: error: unknown point `h4` — hint: did you mean `h1`? \
             points are: b1, b2, b3, h1, h2, h3",
        ),
        (
            "efficiency = 0.9",
            "efficiency = 90",
            "pan_tilt.toml:82:14: error: efficiency of drive `screw` must be in (0, 1], \
             found 90 — hint: an efficiency is a fraction: 0.9 for 90 %",
        ),
    ] {
        assert_eq!(text.matches(from).count(), 1, "{from}");
        let wrong = text.replace(from, to);
        let error = parakin_model::parse(&wrong, "pan_tilt.toml").expect_err(to);
        assert_eq!(error.to_string(), expected);
    }
}
