//! The README's "Use parakin in your own crate" shows the embed example's files verbatim.

use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("tests/ sits in the workspace")
        .to_path_buf()
}

#[test]
fn the_readme_shows_the_embed_example_verbatim() {
    let readme = std::fs::read_to_string(root().join("README.md")).expect("README.md");
    for (file, fence) in [
        ("examples/embed/Cargo.toml", "toml"),
        ("examples/embed/build.rs", "rust"),
        ("examples/embed/src/main.rs", "rust"),
    ] {
        let text = std::fs::read_to_string(root().join(file)).expect(file);
        let block = format!("```{fence}\n{text}```");
        assert!(
            readme.contains(&block),
            "README.md does not show {file} as it is; paste it again"
        );
    }
}
