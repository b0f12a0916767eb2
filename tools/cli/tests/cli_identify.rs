//! `parakin identify` on a built-in spec other than the reference robot: the compiled
//! kernels are found by the spec's hash, and the report lands in identification.json and
//! the validation plot.

use std::path::Path;
use std::process::Command;

fn root() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
}

#[test]
fn identify_runs_on_any_built_in_spec_and_writes_its_report() {
    let dir = std::env::temp_dir().join(format!("parakin-cli-identify-{}", std::process::id()));
    let out = Command::new(env!("CARGO_BIN_EXE_parakin"))
        .args(["identify", "--spec"])
        .arg(root().join("model/specs/planar_3rpr.toml"))
        .arg("--out")
        .arg(&dir)
        .output()
        .expect("run parakin");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(dir.join("identification.json")).expect("the report");
    let json: serde_json::Value = serde_json::from_str(&text).expect("JSON");
    assert_eq!(json["mechanism"], "planar_3rpr");
    for key in [
        "parameters",
        "base_parameters",
        "friction",
        "condition_number",
        "residual_rms",
        "validation",
        "truth_error",
    ] {
        assert!(!json[key].is_null(), "identification.json lacks `{key}`");
    }
    // The identified model predicts the validation trajectory far better than the spec's
    // (measured 0.07 % against 31 % of the RMS of J_rᵀ·f).
    let identified = json["validation"]["identified"]["joint_relative"]
        .as_f64()
        .expect("a number");
    let nominal = json["validation"]["nominal_model"]["joint_relative"]
        .as_f64()
        .expect("a number");
    assert!(
        identified < 0.01 && nominal > 0.1,
        "{identified} vs {nominal}"
    );
    assert!(dir.join("identification_validation.png").is_file());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_unknown_scenario_exits_with_code_2() {
    let out = Command::new(env!("CARGO_BIN_EXE_parakin"))
        .args(["identify", "--scenario", "windy"])
        .output()
        .expect("run parakin");
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("unknown scenario `windy`"));
}
