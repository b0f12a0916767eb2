//! `parakin check` (its exit status: 0 clean, 1 warnings, 2 errors, and its located
//! findings) and `parakin draw` (PNG, SVG, a trajectory's faint poses, bad arguments).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn parakin(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_parakin"))
        .args(args)
        .output()
        .expect("run parakin")
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("parakin-cli-check-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// The planar 3-RPR's spec with `from` replaced by `to`, written to `dir`.
fn edited(dir: &Path, from: &str, to: &str) -> String {
    let spec = std::fs::read_to_string(root().join("model/specs/planar_3rpr.toml")).expect("spec");
    assert!(spec.contains(from), "{from}");
    let path = dir.join("edited.toml");
    std::fs::write(&path, spec.replacen(from, to, 1)).expect("write");
    path.to_string_lossy().into_owned()
}

#[test]
fn check_exits_with_the_worst_finding() {
    let dir = scratch("exit");
    let clean = root().join("model/specs/five_bar_redundant.toml");
    let o = parakin(&["check", "--spec", clean.to_str().expect("path")]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stdout));
    assert!(text(&o.stdout).contains("0 errors, 0 warnings"));

    // A limb link a hundred times too light: a warning at its actuator, exit 1.
    let light = edited(&dir, "upper = { mass = 0.3,", "upper = { mass = 0.003,");
    let o = parakin(&["check", "--spec", &light]);
    let out = text(&o.stdout);
    assert_eq!(o.status.code(), Some(1), "{out}");
    assert!(out.contains("edited.toml:"), "{out}");
    assert!(
        out.contains("warning: the upper link of limb `leg1` weighs 0.003 kg, 200× lighter"),
        "{out}"
    );

    // The unit slip: 2500 kg for 2.5 kg; errors at every actuator, exit 2.
    let slip = edited(&dir, "mass = 2.5\n", "mass = 2500\n");
    let o = parakin(&["check", "--spec", &slip]);
    let out = text(&o.stdout);
    assert_eq!(o.status.code(), Some(2), "{out}");
    assert!(
        out.contains("error: actuator #4 leg4 holds the mechanism still at home with 9815 N"),
        "{out}"
    );
    assert!(
        out.contains("warning: body `platform` weighs 2500 kg"),
        "{out}"
    );

    // An invalid spec is reported as every command reports it, exit 2.
    let bad = edited(&dir, "to = \"p3\"", "to = \"p33\"");
    let o = parakin(&["check", "--spec", &bad]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o.stderr).contains("unknown point `p33`"),
        "{}",
        text(&o.stderr)
    );
    std::fs::remove_dir_all(&dir).expect("cleanup");
}

#[test]
fn draw_writes_png_and_svg_with_faint_poses() {
    let dir = scratch("draw");
    let png = dir.join("robot.png");
    let o = parakin(&[
        "draw",
        "--trajectory",
        root()
            .join("model/trajectories/three_platform_lift.toml")
            .to_str()
            .expect("path"),
        "--out",
        png.to_str().expect("path"),
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let bytes = std::fs::read(&png).expect("png");
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    let svg = dir.join("planar.svg");
    let spec = root().join("model/specs/planar_3rpr.toml");
    let o = parakin(&[
        "draw",
        "--spec",
        spec.to_str().expect("path"),
        "--q",
        "0.05,-0.03,0.2",
        "--out",
        svg.to_str().expect("path"),
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let drawn = std::fs::read_to_string(&svg).expect("svg");
    for label in [
        "platform (end effector)",
        "frame (fixed base)",
        "#4 leg4",
        "b1",
        "x = 0.05",
    ] {
        assert!(drawn.contains(label), "{label}");
    }
    let o = parakin(&["draw", "--spec", spec.to_str().expect("path"), "--q", "1,2"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o.stderr).contains("--q needs 3 comma-separated values"));
    std::fs::remove_dir_all(&dir).expect("cleanup");
}
