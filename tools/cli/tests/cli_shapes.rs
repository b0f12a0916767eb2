//! Mechanisms of unusual shape through the commands that take any spec: the embed example's
//! robot without its redundant limb (no force actuator, R = 0) and with its limbs replaced
//! by coordinate motors (no limb at all). `eval`, `swing`, `workspace` and `export mjcf`
//! succeed on both, with no panic.

use std::path::{Path, PathBuf};
use std::process::Command;

/// A fresh, empty folder for one test.
fn scratch(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("parakin-shapes-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch folder");
    dir
}

fn robot() -> String {
    let path = format!(
        "{}/../../examples/embed/robot.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    std::fs::read_to_string(path).expect("robot.toml")
}

/// The text of `text` from `from` (included) up to `to` (excluded) cut out.
fn cut(text: &str, from: &str, to: &str) -> String {
    let start = text.find(from).expect("the start of the cut");
    let end = start + text[start..].find(to).expect("the end of the cut");
    format!("{}{}", &text[..start], &text[end..])
}

/// Without limb `leg4` and its force actuator #4: three position actuators, R = 0.
fn without_redundancy() -> String {
    let text = cut(&robot(), "[[limb]]\nname = \"leg4\"", "[drives.screw]");
    let start = text.find("[[actuator]]\nnumber = 4").expect("actuator #4");
    text[..start].to_string()
}

/// No limbs: a motor on each coordinate.
fn without_limbs() -> String {
    let text = robot();
    let start = text.find("[limb_links]").expect("the limbs");
    let mut out = text[..start].to_string();
    for (number, coordinate) in [(1, "x"), (2, "y"), (3, "phi")] {
        out.push_str(&format!(
            "[[actuator]]\nnumber = {number}\ncoordinate = \"{coordinate}\"\n\
             role = \"position\"\nlimit = 500\n\n"
        ));
    }
    out
}

fn runs(dir: &Path, name: &str, text: &str) {
    let spec = dir.join(format!("{name}.toml"));
    std::fs::write(&spec, text).expect("write spec");
    let spec = spec.to_string_lossy().to_string();
    let out_dir = dir.join(format!("{name}_workspace"));
    let out_dir = out_dir.to_string_lossy().to_string();
    let commands: [&[&str]; 4] = [
        &["eval", "--spec", &spec],
        &["swing", "--spec", &spec, "--dt", "0.5"],
        &[
            "workspace",
            "--spec",
            &spec,
            "--grid",
            "3",
            "--out",
            &out_dir,
        ],
        &["export", "mjcf", "--spec", &spec],
    ];
    for args in commands {
        let out = Command::new(env!("CARGO_BIN_EXE_parakin"))
            .args(args)
            .output()
            .expect("run parakin");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "{name}: {args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{name}: {args:?}: {stderr}");
        assert!(!out.stdout.is_empty(), "{name}: {args:?} printed nothing");
    }
    assert!(Path::new(&out_dir).join("x_y.png").is_file(), "{name}");
}

#[test]
fn a_mechanism_without_redundant_actuators_runs_through_the_commands() {
    let dir = scratch("r0");
    let text = without_redundancy();
    assert!(!text.contains("role = \"force\""));
    runs(&dir, "no_redundancy", &text);
    std::fs::remove_dir_all(&dir).expect("cleanup");
}

#[test]
fn a_mechanism_without_limbs_runs_through_the_commands() {
    let dir = scratch("nolimbs");
    let text = without_limbs();
    assert!(!text.contains("[[limb]]"));
    runs(&dir, "no_limbs", &text);
    std::fs::remove_dir_all(&dir).expect("cleanup");
}
