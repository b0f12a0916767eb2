//! The JSON rendering of a [`BenchReport`] (`parakin bench --json`): one object with the
//! primary figures, each column's, the operation counts, the ratios and the control table.

use super::control::Control;
use super::plant::PlantFigures;
use super::report::BenchReport;
use super::rows::KernelTimes;
use parakin_runtime::Strategy;
use serde_json::{Value, json};

/// The report as one JSON object.
pub(super) fn report(r: &BenchReport) -> Value {
    let cycle = &r.kernels.cycle;
    let mut fields: Vec<(&str, Value)> = vec![
        ("mechanism", json!(r.mechanism)),
        ("spec", json!(r.spec)),
        ("implementation", json!(r.implementation())),
        ("kernel_cycle_ns", json!(r.primary(cycle))),
        ("kernels", column(r, |k| r.primary(k))),
        ("operation_counts", operation_counts(r)),
        (
            "interpreted",
            json!({
                "kernel_cycle_ns": cycle.interpreted,
                "kernels": column(r, |k| k.interpreted),
            }),
        ),
        (
            "naive",
            json!({
                "kernel_cycle_ns": cycle.naive,
                "kernels": column(r, |k| k.naive),
            }),
        ),
        ("codegen_s", json!(r.codegen_s)),
        ("workspace_slice_s", json!(r.workspace_slice_s)),
        ("quick", json!(r.quick)),
        ("clock", json!(super::timer::CLOCK)),
        (
            "machine",
            json!({
                "cpu": r.machine.cpu,
                "generation": r.machine.generation,
                "cpus": r.machine.cpus,
                "date": r.machine.date,
                "target_features": r.machine.target_features,
            }),
        ),
    ];
    if r.compiled {
        fields.push(("ratios", ratios(r)));
    }
    if !r.casadi.is_empty() {
        fields.push(("casadi", casadi(r)));
    }
    if let Some(c) = &r.control {
        fields.push(("control", control(c)));
        if let Some(p) = &c.plant {
            fields.push(("plant", plant(c, p)));
        }
    }
    Value::Object(fields.into_iter().map(|(k, v)| (k.into(), v)).collect())
}

/// A column's figures by row key, for the rows above the kernel cycle that have one.
fn column(r: &BenchReport, figure: impl Fn(&KernelTimes) -> Option<f64>) -> Value {
    Value::Object(
        r.kernels
            .parts
            .iter()
            .filter_map(|k| figure(k).map(|v| (k.row.key().into(), json!(v))))
            .collect(),
    )
}

/// The operations after CSE by row key, for every row with kernels.
fn operation_counts(r: &BenchReport) -> Value {
    Value::Object(
        r.kernels
            .rows()
            .filter_map(|k| k.operations.map(|o| (k.row.key().into(), json!(o))))
            .collect(),
    )
}

/// The baselines over the compiled kernels, per row and for the kernel cycle.
fn ratios(r: &BenchReport) -> Value {
    let cycle = &r.kernels.cycle;
    json!({
        "interpreted_over_generated": column(r, KernelTimes::interpreted_over_generated),
        "naive_over_generated": column(r, KernelTimes::naive_over_generated),
        "kernel_cycle": {
            "interpreted_over_generated": cycle.interpreted_over_generated(),
            "naive_over_generated": cycle.naive_over_generated(),
        },
    })
}

/// The control table: per strategy, and the single figures.
fn control(c: &Control) -> Value {
    let per = |v: &[(Strategy, f64)]| -> Value {
        Value::Object(
            v.iter()
                .map(|(s, ns)| (s.key().to_string(), json!(ns)))
                .collect(),
        )
    };
    json!({
        "update_ns": per(&c.updates),
        "control_cycle_ns": per(&c.cycles),
        "plant_step_ns": c.plant_steps.first().map(|(_, _, ns)| ns),
        "reference_plant_step_ns": c.plant_steps.get(1).map(|(_, _, ns)| ns),
        "forward_kinematics_ns": c.forward_kinematics,
        "experiment_run_s": c.experiment.map(|(_, s)| s),
        "identification_s": c.identification,
        "synthesis_s": c.synthesis,
    })
}

/// The plants over the experiment: the real-time factors of the default integrator and of
/// the reference (RK4 at 0.1 ms) in the same run, and the default's accuracy.
fn plant(c: &Control, p: &PlantFigures) -> Value {
    let (integrator, substeps) = p.integrator;
    json!({
        "integrator": integrator.key(),
        "substeps": substeps,
        "real_time_factor": p.real_time_factor,
        "reference_real_time_factor": p.reference_real_time_factor,
        "accuracy": p.accuracy,
        "accuracy_worst_figure": p.worst,
        "accuracy_with_noise": p.accuracy_with_noise,
        "accuracy_contract": "the largest relative deviation of every figure of the experiment (both scenarios, every strategy, noise and quantisation off) from RK4 at 0.1 ms; ≤ 0.005",
        "step_speedup": match c.plant_steps[..] {
            [(_, _, default), (_, _, reference)] => Some(reference / default),
            _ => None,
        },
    })
}

/// The CasADi baselines against the kernel cycle (which includes J̇_r·q̇), timed in the
/// same run.
fn casadi(r: &BenchReport) -> Value {
    let ours = r.kernels.cycle.generated;
    let baselines: serde_json::Map<String, Value> = r
        .casadi
        .iter()
        .map(|b| {
            (
                b.name.clone(),
                json!({
                    "library": b.path.display().to_string(),
                    "kernel_cycle_ns": b.ns,
                    "generated_over_casadi": ours.map(|ns| ns / b.ns),
                    "largest_relative_deviation": b.deviation,
                }),
            )
        })
        .collect();
    json!({
        "set": "L, J_r, J̇_r·q̇, M, c, G, τ_req, f_nr, f_r, K_c, K_sync",
        "generated_kernel_cycle_ns": ours,
        "baselines": baselines,
    })
}
