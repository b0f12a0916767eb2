//! The Markdown rendering of a [`BenchReport`] (`parakin bench`, the tables of
//! docs/performance.md): the header saying what was timed, the kernel table, the control
//! table and the targets.

use super::control::{Control, EXPERIMENT_RUNS, IDENTIFICATION_RUNS, SYNTHESIS_RUNS};
use super::report::BenchReport;
use super::states::STATES;
use super::timer::CLOCK;
use super::workspace_slice::WORKSPACE_GRID;
use std::fmt::{self, Formatter};

/// A report, displayed as Markdown.
pub(super) struct Markdown<'a>(pub(super) &'a BenchReport);

impl fmt::Display for Markdown<'_> {
    fn fmt(&self, f: &mut Formatter<'_>) -> fmt::Result {
        let r = self.0;
        header(r, f)?;
        kernel_table(r, f)?;
        if let Some(c) = &r.control {
            control_table(c, f)?;
        }
        targets(r, f)
    }
}

/// What was timed, where, when and how.
fn header(r: &BenchReport, f: &mut Formatter<'_>) -> fmt::Result {
    let what = if r.compiled {
        "the compiled reference kernels, with the interpreted tapes and nalgebra + finite differences as baselines"
    } else {
        "the INTERPRETED tapes (no compiled kernels exist for this spec in this binary), with nalgebra + finite differences beside them"
    };
    writeln!(
        f,
        "parakin bench — `{}` from {}: {what}.",
        r.mechanism, r.spec
    )?;
    writeln!(
        f,
        "Measured on {} on this machine ({} CPUs, {}{}; built for {}){}; median of {} batches of ≈{} ms ({CLOCK}), inputs cycling through {STATES} seeded states.",
        r.machine.date,
        r.machine.cpus,
        r.machine.cpu,
        if r.machine.generation.is_empty() {
            String::new()
        } else {
            format!(", {}", r.machine.generation)
        },
        if r.machine.target_features.is_empty() {
            "the target's baseline".to_string()
        } else {
            format!("the baseline + {}", r.machine.target_features.join(", "))
        },
        if r.quick { ", --quick (noisy)" } else { "" },
        r.timer.batches,
        r.timer.batch.as_secs_f64() * 1e3
    )?;
    writeln!(f)
}

/// Every row of the kernel table.
fn kernel_table(r: &BenchReport, f: &mut Formatter<'_>) -> fmt::Result {
    writeln!(
        f,
        "| kernel | ops after CSE | generated | interpreted | nalgebra + FD | interpreted / generated | nalgebra + FD / generated |"
    )?;
    writeln!(f, "|---|---:|---:|---:|---:|---:|---:|")?;
    for k in r.kernels.rows() {
        writeln!(
            f,
            "| {} | {} | {} | {} | {} | {} | {} |",
            k.row.label(),
            k.operations.map_or("—".into(), |o| o.to_string()),
            ns_text(k.generated),
            ns_text(k.interpreted),
            ns_text(k.naive),
            ratio_text(k.interpreted_over_generated()),
            ratio_text(k.naive_over_generated()),
        )?;
    }
    writeln!(f)
}

/// The controllers, the control cycle, the plant step, forward kinematics and the runs.
fn control_table(c: &Control, f: &mut Formatter<'_>) -> fmt::Result {
    writeln!(f, "| control (reference robot) | time |")?;
    writeln!(f, "|---|---:|")?;
    for (s, ns) in &c.updates {
        writeln!(
            f,
            "| controller update: {} | {} |",
            s.key(),
            ns_text(Some(*ns))
        )?;
    }
    for (s, ns) in &c.cycles {
        writeln!(
            f,
            "| control cycle (Planner::plan + update): {} | {} |",
            s.key(),
            ns_text(Some(*ns))
        )?;
    }
    for (i, (integrator, substeps, ns)) in c.plant_steps.iter().enumerate() {
        writeln!(
            f,
            "| plant step{} (1 ms = {substeps} {} substeps) | {} |",
            if i == 0 { "" } else { ", reference" },
            integrator.key(),
            ns_text(Some(*ns))
        )?;
    }
    writeln!(
        f,
        "| forward kinematics (all 7 L → q, from the previous 1 ms period's q) | {} |",
        ns_text(Some(c.forward_kinematics))
    )?;
    match c.experiment {
        Some((s, secs)) => writeln!(
            f,
            "| experiment run ({}, the paper's gains, nominal, t = −1…16 s; median of {EXPERIMENT_RUNS} runs) | {secs:.3} s |",
            s.key()
        )?,
        None => writeln!(f, "| experiment run | skipped (--quick) |")?,
    }
    match c.identification {
        Some(secs) => writeln!(
            f,
            "| identification from 16 s of 1 kHz data (mismatch plant; motion estimation + solves; median of {IDENTIFICATION_RUNS}) | {secs:.3} s |"
        )?,
        None => writeln!(f, "| identification | skipped (--quick) |")?,
    }
    match c.synthesis {
        Some(secs) => writeln!(
            f,
            "| gain synthesis from the spec (every drive's loops on their margins, as `parakin tune`; median of {SYNTHESIS_RUNS}) | {secs:.3} s |"
        )?,
        None => writeln!(f, "| gain synthesis | skipped (--quick) |")?,
    }
    writeln!(f)
}

/// The speed targets, each measured and met or missed.
fn targets(r: &BenchReport, f: &mut Formatter<'_>) -> fmt::Result {
    let cycle = &r.kernels.cycle;
    writeln!(f, "| target | measured | |")?;
    writeln!(f, "|---|---:|---|")?;
    if let Some(ns) = cycle.generated {
        writeln!(
            f,
            "| kernel cycle ≤ 0.9 µs | {} | {} |",
            ns_text(Some(ns)),
            met(ns <= 900.0)
        )?;
    }
    if r.compiled {
        let worst = r
            .kernels
            .rows()
            .filter_map(|k| k.interpreted_over_generated().map(|x| (x, k.row.key())))
            .min_by(|a, b| a.0.total_cmp(&b.0));
        if let Some(x) = cycle.interpreted_over_generated() {
            writeln!(
                f,
                "| generated ≥ 50× faster than interpreted | kernel cycle {x:.1}×{} | {} |",
                worst.map_or(String::new(), |(w, k)| format!(", lowest {w:.1}× ({k})")),
                met(x >= 50.0 && worst.is_none_or(|(w, _)| w >= 50.0))
            )?;
        }
    }
    if let Some(ours) = r.kernels.cycle.generated {
        for b in &r.casadi {
            writeln!(
                f,
                "| kernel cycle ≤ 0.25× CasADi's C (`{}`: {} there, outputs within {:.0e}) | {} = {:.2}× | {} |",
                b.name,
                ns_text(Some(b.ns)),
                b.deviation,
                ns_text(Some(ours)),
                ours / b.ns,
                met(ours <= 0.25 * b.ns)
            )?;
        }
    }
    if let Some(c) = &r.control {
        writeln!(
            f,
            "| forward kinematics ≤ 2 µs | {} | {} |",
            ns_text(Some(c.forward_kinematics)),
            met(c.forward_kinematics <= 2000.0)
        )?;
    }
    writeln!(
        f,
        "| spec → formatted source ≤ 0.5 s | {:.3} s | {} |",
        r.codegen_s,
        met(r.codegen_s <= 0.5)
    )?;
    writeln!(
        f,
        "| one {WORKSPACE_GRID}×{WORKSPACE_GRID} workspace slice ≤ 0.5 s ({}, {} threads) | {:.3} s | {} |",
        r.implementation(),
        rayon::current_num_threads(),
        r.workspace_slice_s,
        met(r.workspace_slice_s <= 0.5)
    )?;
    if let Some((_, secs)) = r.control.as_ref().and_then(|c| c.experiment) {
        writeln!(
            f,
            "| one strategy's 16 s experiment ≤ 0.2 s | {secs:.3} s | {} |",
            met(secs <= 0.2)
        )?;
    }
    if let Some(c) = &r.control {
        plant_targets(c, f)?;
    }
    if let Some(secs) = r.control.as_ref().and_then(|c| c.identification) {
        writeln!(
            f,
            "| identification from 16 s of 1 kHz data ≤ 1 s | {secs:.3} s | {} |",
            met(secs <= 1.0)
        )?;
    }
    Ok(())
}

/// The plant's targets: its step against the reference's, and (unless quick) the accuracy
/// over the experiment.
fn plant_targets(c: &Control, f: &mut Formatter<'_>) -> fmt::Result {
    if let [(_, _, default), (_, _, reference)] = c.plant_steps[..] {
        let speedup = reference / default;
        writeln!(
            f,
            "| plant step ≥ 5× faster than rk4 at 0.1 ms | {speedup:.1}× | {} |",
            met(speedup >= 5.0)
        )?;
    }
    if let Some(p) = &c.plant {
        writeln!(
            f,
            "| experiment figures within {:.1} % of rk4 at 0.1 ms (noise off; real time ×{:.0} against ×{:.0}) | {:.3} % ({}) | {} |",
            100.0 * super::plant::CONTRACT,
            p.real_time_factor,
            p.reference_real_time_factor,
            100.0 * p.accuracy,
            p.worst,
            met(p.accuracy <= super::plant::CONTRACT)
        )?;
        writeln!(
            f,
            "| the same with noise and quantisation on (see docs/performance.md) | {:.1} % | {} |",
            100.0 * p.accuracy_with_noise,
            met(p.accuracy_with_noise <= super::plant::CONTRACT)
        )?;
    }
    Ok(())
}

/// A time in ns, µs or ms; "—" for none.
fn ns_text(ns: Option<f64>) -> String {
    match ns {
        None => "—".into(),
        Some(v) if v >= 1e6 => format!("{:.2} ms", v / 1e6),
        Some(v) if v >= 1e4 => format!("{:.1} µs", v / 1e3),
        Some(v) => format!("{v:.0} ns"),
    }
}

fn ratio_text(r: Option<f64>) -> String {
    r.map_or("—".into(), |r| format!("{r:.1}×"))
}

fn met(ok: bool) -> &'static str {
    if ok { "met" } else { "missed" }
}
