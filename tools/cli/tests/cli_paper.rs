//! `parakin paper`: the twelve runs go to the cores in parallel, and every result must still land
//! on its own scenario and strategy, the same as a run made alone.

use parakin_runtime::{ControlConfig, Strategy};
use parakin_sim::experiment::{GainRule, RunOptions, Scenario, run_reference};
use std::process::Command;

#[test]
fn paper_attaches_each_parallel_run_to_its_own_job() {
    let dir = std::env::temp_dir().join(format!("parakin-cli-paper-{}", std::process::id()));
    let out = Command::new(env!("CARGO_BIN_EXE_parakin"))
        .args(["paper", "--out"])
        .arg(&dir)
        .output()
        .expect("run parakin");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(dir.join("paper.json")).expect("paper.json");
    let json: serde_json::Value = serde_json::from_str(&text).expect("JSON");

    // Every job's figures are those of the same run made here alone, to the last bit that
    // serde_json's parser keeps (it may round the last of the 17 digits it wrote; figures of
    // different jobs differ by more than 1 %).
    for scenario in [Scenario::NOMINAL, Scenario::MISMATCH] {
        for strategy in [
            Strategy::ActiveInternalForce,
            Strategy::SynchronousCoordination,
        ] {
            let alone = run_reference(
                strategy,
                scenario,
                ControlConfig::default(),
                &RunOptions {
                    gains: GainRule::Paper,
                    ..RunOptions::default()
                },
            )
            .expect("run");
            let figures = &json["scenarios"][scenario.name][strategy.key()];
            for (key, value) in [
                (
                    "internal_force_error_peak",
                    alone.metrics.internal_force_error_peak,
                ),
                (
                    "internal_force_error_rms",
                    alone.metrics.internal_force_error_rms,
                ),
                ("drive_error_peak", alone.metrics.drive_error_peak),
                ("drive_error_rms", alone.metrics.drive_error_rms),
            ] {
                let written = figures[key].as_f64().expect("a number");
                assert!(
                    (written - value).abs() <= 2.0 * f64::EPSILON * value.abs(),
                    "{} / {}: {key} = {written} in paper.json, {value} alone",
                    scenario.name,
                    strategy.key()
                );
            }
        }
    }

    // The tables list the strategies in their fixed order, nominal first.
    let stdout = String::from_utf8(out.stdout).expect("utf-8");
    let rows: Vec<&str> = stdout
        .lines()
        .filter_map(|l| l.split_whitespace().next())
        .filter(|w| Strategy::ALL.iter().any(|s| s.key() == *w))
        .collect();
    let expected: Vec<&str> = [Strategy::ALL, Strategy::ALL]
        .concat()
        .iter()
        .map(|s| s.key())
        .collect();
    assert_eq!(rows, expected);
    assert!(stdout.find("scenario: nominal") < stdout.find("scenario: mismatch"));
    let _ = std::fs::remove_dir_all(&dir);
}
