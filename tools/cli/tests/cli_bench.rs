//! `parakin bench`: the JSON report's keys and positive timings, for the compiled reference
//! kernels and for a spec given with `--spec` (interpreted). No timing is asserted.

use serde_json::Value;
use std::process::Command;

fn bench(args: &[&str]) -> Value {
    let out = Command::new(env!("CARGO_BIN_EXE_parakin"))
        .arg("bench")
        .args(args)
        .output()
        .expect("run parakin");
    assert!(
        out.status.success(),
        "parakin bench {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("not JSON ({e}):\n{}", String::from_utf8_lossy(&out.stdout)))
}

fn positive(v: &Value, what: &str) -> f64 {
    let x = v
        .as_f64()
        .unwrap_or_else(|| panic!("{what} is not a number: {v}"));
    assert!(x > 0.0 && x.is_finite(), "{what} = {x}");
    x
}

const KERNELS: [&str; 5] = ["L", "J_r", "M", "c", "G"];

#[test]
fn json_reports_the_kernel_cycle_and_every_kernel() {
    let v = bench(&["--json", "--quick"]);
    assert_eq!(v["implementation"], "compiled");
    assert_eq!(v["mechanism"], "three_platform");
    positive(&v["kernel_cycle_ns"], "kernel_cycle_ns");
    for k in KERNELS
        .iter()
        .chain(&["poses", "Jdot_qd", "inverse_dynamics"])
    {
        positive(&v["kernels"][k], k);
        positive(&v["interpreted"]["kernels"][k], k);
        positive(&v["naive"]["kernels"][k], k);
        positive(&v["ratios"]["interpreted_over_generated"][k], k);
        assert!(
            v["operation_counts"][k].as_u64().is_some_and(|n| n > 0),
            "operation count of {k}"
        );
    }
    positive(&v["interpreted"]["kernel_cycle_ns"], "interpreted cycle");
    positive(&v["naive"]["kernel_cycle_ns"], "naive cycle");
    positive(
        &v["ratios"]["kernel_cycle"]["interpreted_over_generated"],
        "ratio",
    );
    positive(&v["codegen_s"], "codegen_s");
    positive(&v["workspace_slice_s"], "workspace_slice_s");
    positive(&v["kernels"]["distribution"], "distribution (fixed sizes)");
    positive(
        &v["kernels"]["distribution_general"],
        "distribution (general)",
    );
    positive(&v["control"]["plant_step_ns"], "plant step");
    positive(
        &v["control"]["reference_plant_step_ns"],
        "reference plant step",
    );
    assert_eq!(
        v["clock"],
        if cfg!(unix) {
            "thread CPU time"
        } else {
            "wall clock"
        }
    );
    positive(&v["control"]["forward_kinematics_ns"], "forward kinematics");
    for s in [
        "force_position_hybrid",
        "active_internal_force",
        "nn_active_internal_force",
        "synchronous_coordination",
        "nn_synchronous_coordination",
    ] {
        positive(&v["control"]["update_ns"][s], s);
        positive(&v["control"]["control_cycle_ns"][s], s);
    }
    // --quick skips the 16 s experiment run and the plants over the experiment.
    assert!(v["control"]["experiment_run_s"].is_null());
    assert!(v.get("plant").is_none());
    // No --casadi, no baselines.
    assert!(v.get("casadi").is_none());
}

#[test]
fn a_spec_is_timed_interpreted() {
    let spec = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../model/specs/three_platform.toml"
    );
    let v = bench(&["--json", "--quick", "--spec", spec]);
    assert_eq!(v["implementation"], "interpreted");
    let cycle = positive(&v["kernel_cycle_ns"], "kernel_cycle_ns");
    assert_eq!(v["interpreted"]["kernel_cycle_ns"].as_f64(), Some(cycle));
    for k in KERNELS {
        let ns = positive(&v["kernels"][k], k);
        assert_eq!(v["interpreted"]["kernels"][k].as_f64(), Some(ns));
    }
    assert!(v.get("control").is_none() && v.get("ratios").is_none());
}

#[test]
fn the_table_says_what_it_timed() {
    let out = Command::new(env!("CARGO_BIN_EXE_parakin"))
        .args(["bench", "--quick"])
        .output()
        .expect("run parakin");
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).expect("utf-8");
    assert!(text.contains("compiled reference kernels"), "{text}");
    assert!(text.contains("| **kernel cycle**"), "{text}");
    assert!(text.contains("kernel cycle ≤ 0.9 µs"), "{text}");
    assert!(text.contains("| forward kinematics ≤ 2 µs |"), "{text}");
    assert!(
        text.contains("| plant step ≥ 5× faster than rk4 at 0.1 ms |"),
        "{text}"
    );
}

#[test]
fn the_casadi_graph_is_written_and_a_missing_library_refused() {
    let dir = std::env::temp_dir().join(format!("parakin-casadi-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let graph = dir.join("graph.json");
    let out = Command::new(env!("CARGO_BIN_EXE_parakin"))
        .args(["bench", "--casadi-graph"])
        .arg(&graph)
        .output()
        .expect("run parakin");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&std::fs::read(&graph).unwrap()).unwrap();
    assert_eq!(v["dof"], 5);
    assert_eq!(v["actuators"], 7);
    assert!(v["nodes"].as_array().is_some_and(|n| n.len() > 1000));
    assert_eq!(
        v["states"].as_array().map(Vec::len),
        v["expected"].as_array().map(Vec::len)
    );
    for name in [
        "coordinates",
        "jacobian",
        "mass_matrix",
        "rate",
        "kinetic_energy",
        "potential_energy",
    ] {
        assert!(v["outputs"][name].is_array(), "{name}");
    }
    let out = Command::new(env!("CARGO_BIN_EXE_parakin"))
        .args(["bench", "--quick", "--casadi"])
        .arg(dir.join("missing.so"))
        .output()
        .expect("run parakin");
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("missing.so") && stderr.contains("cycle.py"),
        "{stderr}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
