//! `parakin tune`: the report's shape, and margins of at least 45° and 6 dB on every
//! actuator of a built-in spec, as the command promises.

use serde_json::Value;
use std::process::{Command, Output};

fn parakin(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_parakin"))
        .args(args)
        .output()
        .expect("run parakin")
}

fn report(args: &[&str]) -> Value {
    let out = parakin(args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("JSON")
}

#[test]
fn tune_reports_every_actuator_with_its_margins() {
    let spec = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../model/specs/planar_4rrr.toml"
    );
    for args in [vec!["tune"], vec!["tune", "--spec", spec, "--delay", "1"]] {
        let r = report(&args);
        let actuators = r["actuators"].as_array().expect("actuators");
        assert!(!actuators.is_empty());
        for a in actuators {
            for key in [
                "number",
                "role",
                "gains",
                "bandwidths",
                "reflected_inertia",
                "loops",
            ] {
                assert!(!a[key].is_null(), "{args:?}: {key} missing in {a}");
            }
            assert!(
                a["drivetrain_mode"].as_f64().is_some_and(|w| w > 0.0),
                "{a}"
            );
            let pm = a["phase_margin_deg"].as_f64().expect("a phase margin");
            let gm = a["gain_margin_db"].as_f64().unwrap_or(f64::INFINITY);
            assert!(
                pm >= 45.0 && gm >= 6.0,
                "{args:?}: #{} {pm}° {gm} dB",
                a["number"]
            );
        }
    }
}

#[test]
fn tune_refuses_a_period_that_is_not_positive() {
    let out = parakin(&["tune", "--period", "0"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--period"));
}
