//! `parakin simulate`: the paper's closed loop for the reference robot (equal to the
//! experiment run in process), for a spec that is not built in (specialised at run time), and
//! its bad input.

use parakin_runtime::{ControlConfig, Strategy};
use parakin_sim::experiment::{RunOptions, Scenario, run_reference};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// parakin, its specialised kernels cached where `cli_jit`'s are (built once per run).
fn parakin(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_parakin"))
        .args(args)
        .env(
            "PARAKIN_CACHE_DIR",
            Path::new(env!("CARGO_TARGET_TMPDIR")).join("parakin-jit-cache"),
        )
        .output()
        .expect("parakin runs")
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("parakin-simulate-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn summary(dir: &Path) -> Value {
    let text = std::fs::read_to_string(dir.join("simulate.json")).expect("simulate.json");
    serde_json::from_str(&text).expect("JSON")
}

const METRICS: [&str; 4] = [
    "internal_force_error_peak",
    "internal_force_error_rms",
    "drive_error_peak",
    "drive_error_rms",
];

#[test]
fn the_reference_robot_gives_the_experiment_s_figures() {
    // The same run as the library's experiment; 1e-15 relative covers serde_json's parsing,
    // which is not correctly rounded without its `float_roundtrip` feature.
    let out = scratch("reference");
    let o = parakin(&[
        "simulate",
        "--strategy",
        "active_internal_force",
        "--scenario",
        "mismatch",
        "--out",
        out.to_str().expect("UTF-8 path"),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("scenario: mismatch"), "{stdout}");
    // The redundant drives by number and name, the reference robot's 1.5 kg payload.
    assert!(stdout.contains("int peak"), "{stdout}");
    assert!(
        stdout.contains("internal force error, of the redundant drives #6 l1, #7 l2"),
        "{stdout}"
    );
    assert!(stdout.contains("payload: 1.5 kg on `A`"), "{stdout}");
    let s = summary(&out);
    assert_eq!(s["mechanism"], "three_platform");
    assert_eq!(s["scenario"], "mismatch");
    let expected = run_reference(
        Strategy::ActiveInternalForce,
        Scenario::MISMATCH,
        ControlConfig::default(),
        &RunOptions::default(),
    )
    .expect("runs")
    .metrics;
    let got = &s["strategies"]["active_internal_force"];
    let want = [
        expected.internal_force_error_peak,
        expected.internal_force_error_rms,
        expected.drive_error_peak,
        expected.drive_error_rms,
    ];
    for (key, want) in METRICS.iter().zip(want) {
        let v = got[key].as_f64().unwrap_or(f64::NAN);
        assert!(
            (v - want).abs() <= 1e-15 * want.abs(),
            "{key}: {v} vs {want}"
        );
    }
    assert!(out.join("mismatch_active_internal_force.csv").is_file());
    // No guard acted: every count in simulate.json is zero.
    let guards = got["guards"].as_object().expect("guards");
    assert_eq!(guards.len(), parakin_runtime::GuardCounts::NAMES.len());
    assert!(guards.values().all(|c| c == 0), "{guards:?}");
}

#[test]
fn the_faults_scenario_reports_what_each_guard_handled() {
    // One strategy of the reference robot in the faults scenario: finite figures, and
    // simulate.json counts every injection under its guard.
    let out = scratch("faults");
    let o = parakin(&[
        "simulate",
        "--strategy",
        "synchronous_coordination",
        "--scenario",
        "faults",
        "--out",
        out.to_str().expect("UTF-8 path"),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("guards: events handled"), "{stdout}");
    let s = summary(&out);
    assert_eq!(s["scenario"], "faults");
    let r = &s["strategies"]["synchronous_coordination"];
    for key in METRICS {
        assert!(
            r[key].as_f64().is_some_and(f64::is_finite),
            "{key}: {}",
            r[key]
        );
    }
    let g = &r["guards"];
    assert_eq!(g["non_finite_measurement"], 3);
    assert_eq!(g["stale_measurement"], 50);
    assert!(g["spike"].as_u64().is_some_and(|n| n >= 3), "{g}");
    assert!(
        g["command_saturated"].as_u64().is_some_and(|n| n >= 1),
        "{g}"
    );
    assert_eq!(r["faults"]["injected"], r["faults"]["handled"]);
    assert_eq!(r["faults"]["injected"]["dropout"], 50);
}

#[test]
fn a_spec_that_is_not_built_in_is_compiled_and_simulated() {
    // The embed example's robot (massless carriages, 3 DOF, 4 actuators) along its default
    // trajectory: parakin specialises its kernels at run time (src/jit).
    let out = scratch("embed");
    let spec = root().join("examples/embed/robot.toml");
    let o = parakin(&[
        "simulate",
        "--spec",
        spec.to_str().expect("UTF-8 path"),
        "--strategy",
        "all",
        "--out",
        out.to_str().expect("UTF-8 path"),
    ]);
    assert!(
        o.status.success(),
        "{}\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    let s = summary(&out);
    assert_eq!(s["mechanism"], "planar_4rpr");
    let figure = |strategy: &str, key: &str| {
        s["strategies"][strategy][key]
            .as_f64()
            .unwrap_or_else(|| panic!("{strategy} {key}: {}", s["strategies"][strategy][key]))
    };
    // Every figure (N) is finite and below 0.5 N, 2.5× the largest measured (the
    // baseline's peak, 0.202 N; the drives' limits are 500 N); an RMS is at most its peak,
    // and the redundant drive is one of all the drives, so the all-drive peak is at least
    // the internal one (measured: equal for the baseline, 0.08 ≥ 0.066 N for
    // active_internal_force).
    for strategy in Strategy::ALL {
        let key = strategy.key();
        for metric in METRICS {
            let v = figure(key, metric);
            assert!(v.is_finite() && v < 0.5, "{key} {metric} = {v}");
        }
        for (rms, peak) in [
            ("internal_force_error_rms", "internal_force_error_peak"),
            ("drive_error_rms", "drive_error_peak"),
        ] {
            assert!(
                figure(key, rms) <= figure(key, peak),
                "{key}: {rms} > {peak}"
            );
        }
        assert!(
            figure(key, "drive_error_peak") >= figure(key, "internal_force_error_peak"),
            "{key}: the all-drive peak below the redundant drive's"
        );
    }
    // The force loop takes at least half the open-loop baseline's peak off the redundant
    // drive (measured: 0.066 N against 0.202 N, 32.7 %; margin ×1.5).
    let (active, base) = (
        figure("active_internal_force", "internal_force_error_peak"),
        figure("force_position_hybrid", "internal_force_error_peak"),
    );
    assert!(
        active < 0.5 * base,
        "active {active} N against the baseline's {base} N"
    );
    for figure in [
        "desired_forces_nominal.png",
        "internal_force_error_nominal.png",
        "drive_error_nominal.png",
    ] {
        assert!(out.join(figure).is_file(), "{figure}");
    }
    assert!(!out.join("fig13_nominal.png").exists());
    // The drives by number and name, the redundant one as what it is.
    assert_eq!(s["names"]["redundant"][0], "#4 leg4");
    assert_eq!(s["names"]["q"][0], "x");
    let csv = std::fs::read_to_string(out.join("nominal_force_position_hybrid.csv")).expect("csv");
    assert!(csv.starts_with("t,desired1_leg1,"), "{}", &csv[..60]);
}

#[test]
fn bad_arguments_exit_with_2() {
    for args in [
        &["simulate", "--strategy", "fastest"][..],
        &["simulate", "--scenario", "storm"][..],
        &["simulate", "--substeps", "0"][..],
        &["simulate", "--spec", "/nonexistent/robot.toml"][..],
    ] {
        let o = parakin(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(!stderr.contains("panicked"), "{stderr}");
    }
}

#[test]
fn the_force_loop_of_a_stiff_gear_drive_stays_stable() {
    // The 4-RRR's redundant drive is a gear whose motor–drivetrain mode (≈ 1700 rad/s) lies
    // above what the 1 kHz loop supports; with the force PID's gain held as for ω₀ = ω_v
    // its force loop stays within 2× the baseline's error (measured 0.33 N·m against
    // 0.23 N·m) and never saturates a motor. Unscaled, it ran to the torque limits (85 N·m,
    // 12 730 saturated commands).
    let dir = scratch("geared");
    let spec = root().join("model/specs/planar_4rrr.toml");
    let out = parakin(&[
        "simulate",
        "--spec",
        spec.to_str().expect("a UTF-8 path"),
        "--scenario",
        "nominal",
        "--strategy",
        "all",
        "--out",
        dir.to_str().expect("a UTF-8 path"),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let json = summary(&dir);
    let strategies = &json["strategies"];
    let base = strategies["force_position_hybrid"]["internal_force_error_peak"]
        .as_f64()
        .expect("a number");
    for key in ["active_internal_force", "synchronous_coordination"] {
        let entry = &strategies[key];
        let peak = entry["internal_force_error_peak"]
            .as_f64()
            .expect("a number");
        assert!(
            peak < 2.0 * base,
            "{key}: {peak} against the baseline's {base}"
        );
        assert_eq!(entry["guards"]["command_saturated"], 0, "{key}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn ideal_sources_get_position_feedback() {
    // The five-bar's motors have no drives (ideal torque sources): the position cascades
    // act on the mechanism's inertia seen along each actuator. Without that they had no
    // gain, and the baseline diverged at t = 1.8 s; with it the baseline tracks the plan to
    // 1e-4 N·m (measured) in `nominal`, and every strategy finishes in `mismatch`.
    for scenario in ["nominal", "mismatch"] {
        let dir = scratch(&format!("five-bar-{scenario}"));
        let spec = root().join("model/specs/five_bar_redundant.toml");
        let out = parakin(&[
            "simulate",
            "--spec",
            spec.to_str().expect("a UTF-8 path"),
            "--scenario",
            scenario,
            "--out",
            dir.to_str().expect("a UTF-8 path"),
        ]);
        assert!(
            out.status.success(),
            "{scenario}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let json = summary(&dir);
        let base = json["strategies"]["force_position_hybrid"]["drive_error_peak"]
            .as_f64()
            .expect("a number");
        let bound = if scenario == "nominal" { 1e-3 } else { 10.0 };
        assert!(base < bound, "{scenario}: drive error peak {base}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
