//! Verification against MuJoCo, an independent simulator: runs `tests/mujoco/check.py` on
//! the exported MJCF of the reference robot, of every spec in `model/specs/` and of the embed
//! example's robot, and asserts the agreement of the dynamics.
//!
//! Needs Python with the `mujoco` package (`pip install mujoco`). The interpreter is
//! `$PARAKIN_PYTHON`, else `python3`. Without MuJoCo the tests print why and pass, unless
//! `PARAKIN_MUJOCO=require` is set, which turns the missing package into a failure.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

fn python() -> String {
    std::env::var("PARAKIN_PYTHON").unwrap_or_else(|_| "python3".to_string())
}

fn repository() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .canonicalize()
        .expect("tools/cli/ sits two folders into the workspace")
}

/// Whether `import mujoco` works; if not, skips (or fails when MuJoCo is required).
fn mujoco_available() -> bool {
    let py = python();
    let ok = Command::new(&py)
        .args(["-c", "import mujoco"])
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false);
    if !ok {
        let required = std::env::var("PARAKIN_MUJOCO").is_ok_and(|v| v == "require");
        assert!(
            !required,
            "PARAKIN_MUJOCO=require but `{py} -c \"import mujoco\"` fails"
        );
        eprintln!(
            "skipped: `{py} -c \"import mujoco\"` fails; `pip install mujoco` (or set \
             PARAKIN_PYTHON to a Python that has it) to run the MuJoCo verification"
        );
    }
    ok
}

/// Runs the check and returns its JSON summary; the script itself fails on any threshold.
fn check(spec: Option<&str>) -> Value {
    let root = repository();
    let mut cmd = Command::new(python());
    cmd.current_dir(&root)
        .arg(root.join("tests/mujoco/check.py"))
        .args(["--parakin", env!("CARGO_BIN_EXE_parakin"), "--json"]);
    if let Some(spec) = spec {
        cmd.arg("--spec").arg(root.join(spec));
    }
    let out = cmd.output().expect("python runs");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "check.py failed ({}):\n{stdout}\n{stderr}",
        out.status
    );
    serde_json::from_str(&stdout).expect("check.py prints JSON")
}

fn number(v: &Value, path: &[&str]) -> f64 {
    let mut x = v;
    for key in path {
        x = &x[*key];
    }
    x.as_f64()
        .unwrap_or_else(|| panic!("{} missing in {v}", path.join(".")))
}

fn assert_agreement(summary: &Value, set: &str) {
    let s = &summary[set];
    // parakin's tau_req against MuJoCo's inverse dynamics projected on the coordinates;
    // the 1e-8 inertia floor the export adds is the only difference (~1e-12 relative).
    assert!(number(s, &["inverse_tau", "max_rel"]) < 1e-8, "{set}: {s}");
    assert!(
        number(s, &["inverse_tau_no_floor", "max_rel"]) < 1e-12,
        "{set}: {s}"
    );
    assert!(
        number(s, &["inverse_actuators", "max_rel"]) < 1e-8,
        "{set}: {s}"
    );
    // Forward dynamics with the loop closures solved rigidly from MuJoCo's quantities.
    assert!(
        number(s, &["forward_rigid", "max_abs_over_max_qdd"]) < 1e-7,
        "{set}: {s}"
    );
    // MuJoCo's own soft-constraint solver: limited by its softness (d ≤ 0.9999) ...
    assert!(
        number(s, &["forward_mujoco_d0.9999", "max_abs"]) < 5e-3,
        "{set}: {s}"
    );
    // ... which is linear in (1 − d)/d: extrapolated to rigid, it agrees to ~1e-6.
    assert!(
        number(s, &["forward_mujoco_extrapolated", "max_abs"]) < 1e-5,
        "{set}: {s}"
    );
}

#[test]
fn reference_robot_agrees_with_mujoco() {
    if !mujoco_available() {
        return;
    }
    let summary = check(None);
    assert_eq!(number(&summary, &["swing", "states"]), 40.0);
    assert_eq!(number(&summary, &["random", "states"]), 20.0);
    assert_agreement(&summary, "swing");
    assert_agreement(&summary, "random");
}

#[test]
fn every_spec_in_model_specs_agrees_with_mujoco() {
    // Every mechanism of `model/specs/` (the reference robot, the hexapod on a free joint,
    // the planar 3-RPR on massless carriages, the Tricept-like U-P chain, and the dyad
    // machines: the planar 4-RRR, the redundant five-bar, the Delta with four RSS arms,
    // their cranks on hinges and distal links on ball joints), over the check's
    // seeded random states, against the same thresholds as the reference robot's.
    if !mujoco_available() {
        return;
    }
    let mut specs: Vec<PathBuf> = std::fs::read_dir(repository().join("model/specs"))
        .expect("model/specs/ is readable")
        .map(|e| e.expect("a directory entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    specs.sort();
    assert!(specs.len() >= 4, "model/specs/ holds {specs:?}");
    for spec in &specs {
        let relative = spec
            .strip_prefix(repository())
            .expect("inside the workspace")
            .to_str()
            .expect("a UTF-8 path");
        let summary = check(Some(relative));
        assert_eq!(number(&summary, &["random", "states"]), 20.0, "{relative}");
        assert_agreement(&summary, "random");
    }
}

#[test]
fn planar_robot_with_massless_carriages_agrees_with_mujoco() {
    // The embed example's robot: two massless carriages (the export gives them the 1e-8
    // floor as their mass; `*_no_floor` removes it again). Measured: forward 3.4e-13
    // relative to max|q̈|, inverse 3.4e-16 relative.
    if !mujoco_available() {
        return;
    }
    let summary = check(Some("examples/embed/robot.toml"));
    assert_agreement(&summary, "random");
}
