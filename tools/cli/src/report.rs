//! The experiment's outputs: the per-scenario tables next to the paper's figures,
//! `paper.json`, CSV time series and PNG plots of the analogues of Figs. 13 and 14.

use crate::plot::{Figure, Panel, Series, write_png};
use parakin_runtime::Strategy;
use parakin_sim::experiment::{Metrics, RunResult};
use serde_json::{Map, Value, json};
use std::fmt::Write as _;
use std::path::Path;

/// The paper's peak errors (Figs. 13, 14): internal force error of #6–7 (N) and drive
/// error of #1–7 (N·m), `None` where the paper reports none.
pub fn paper_figures(strategy: Strategy) -> (Option<f64>, Option<f64>) {
    match strategy {
        Strategy::ForcePositionHybrid => (Some(4.0), Some(4.1)),
        Strategy::ActiveInternalForce => (Some(0.45), None),
        Strategy::NnActiveInternalForce => (Some(0.26), None),
        Strategy::SynchronousCoordination => (None, Some(0.46)),
        Strategy::NnSynchronousCoordination => (None, Some(0.23)),
        Strategy::IdentifiedModel => (None, None),
    }
}

fn ratio(value: f64, baseline: f64) -> String {
    if baseline > 0.0 {
        format!("{:>6.1} %", 100.0 * value / baseline)
    } else {
        "     —".into()
    }
}

fn paper(value: Option<f64>) -> String {
    value.map_or_else(|| "    —".into(), |v| format!("{v:>5.2}"))
}

/// The table of one scenario of the reference robot, as `parakin paper` prints it: its
/// redundant drives #6–7 and the paper's figures beside the measured ones.
pub fn table(scenario: &str, results: &[&RunResult]) -> String {
    table_for(scenario, results, &[5, 6], true)
}

/// `F6,7` for redundant drives #6 and #7 (0-based indices `force`).
fn redundant_label(force: &[usize]) -> String {
    let numbers: Vec<String> = force.iter().map(|i| (i + 1).to_string()).collect();
    format!("F{}", numbers.join(","))
}

/// The table of one scenario of any mechanism: the errors of its redundant drives `force`
/// (0-based) and of all drives, as ratios to the baseline; with the paper's figures where
/// `paper` (the reference robot), else `—`.
pub fn table_for(
    scenario: &str,
    results: &[&RunResult],
    force: &[usize],
    paper_column: bool,
) -> String {
    let label = redundant_label(force);
    let (peak_label, rms_label) = (format!("{label} peak"), format!("{label} rms"));
    let mut out = String::new();
    let base = results
        .iter()
        .find(|r| r.strategy == Strategy::ForcePositionHybrid)
        .map(|r| r.metrics);
    let _ = writeln!(out, "scenario: {scenario}");
    let _ = writeln!(
        out,
        "{:<28} | {:>9} {:>9} {:>8} {:>8} {:>6} | {:>9} {:>9} {:>8} {:>8} {:>6}",
        "strategy",
        peak_label,
        rms_label,
        "peak/base",
        "rms/base",
        "paper",
        "drv peak",
        "drv rms",
        "peak/base",
        "rms/base",
        "paper"
    );
    for r in results {
        if let Some(d) = &r.diverged {
            let _ = writeln!(
                out,
                "{:<28} | diverged at t = {:.3} s: {}",
                r.strategy.key(),
                d.t,
                d.reason
            );
            continue;
        }
        let m = r.metrics;
        // Without the baseline in the run there is nothing to compare with: ratios `—`.
        let b = base.unwrap_or_default();
        let (paper_internal, paper_drive) = if paper_column {
            paper_figures(r.strategy)
        } else {
            (None, None)
        };
        let _ = writeln!(
            out,
            "{:<28} | {:>9.4} {:>9.4} {:>9} {:>8} {:>6} | {:>9.4} {:>9.4} {:>9} {:>8} {:>6}",
            r.strategy.key(),
            m.internal_force_error_peak,
            m.internal_force_error_rms,
            ratio(m.internal_force_error_peak, b.internal_force_error_peak),
            ratio(m.internal_force_error_rms, b.internal_force_error_rms),
            paper(paper_internal),
            m.drive_error_peak,
            m.drive_error_rms,
            ratio(m.drive_error_peak, b.drive_error_peak),
            ratio(m.drive_error_rms, b.drive_error_rms),
            paper(paper_drive),
        );
    }
    let transient = results
        .iter()
        .map(|r| {
            format!(
                "{} {:.3}",
                r.strategy.key(),
                r.metrics.start_transient_drive_error_peak
            )
        })
        .collect::<Vec<_>>()
        .join(", ");
    let _ = writeln!(
        out,
        "start transient t ∈ [−1, 0) s, peak drive error: {transient}"
    );
    out
}

/// The metrics of one run as `paper.json` and `simulate.json` write them, SI units.
pub fn metrics_json(m: &Metrics) -> Value {
    json!({
        "internal_force_error_peak": m.internal_force_error_peak,
        "internal_force_error_rms": m.internal_force_error_rms,
        "drive_error_peak": m.drive_error_peak,
        "drive_error_rms": m.drive_error_rms,
        "start_transient_drive_error_peak": m.start_transient_drive_error_peak,
        "max_abs_network_weight": m.max_abs_weight,
    })
}

/// `paper.json`: `{"scenarios": {name: {strategy: {metric: value}}}}`, SI units.
pub fn json(results: &[RunResult]) -> Value {
    let mut scenarios = Map::new();
    for r in results {
        let entry = scenarios
            .entry(r.scenario.name.to_string())
            .or_insert_with(|| Value::Object(Map::new()));
        if let Value::Object(map) = entry {
            map.insert(r.strategy.key().to_string(), metrics_json(&r.metrics));
        }
    }
    json!({ "scenarios": scenarios, "units": "N for limb forces, N·m for drive #5" })
}

/// The CSV time series of one run: t, the desired force and the error of every drive.
pub fn csv(result: &RunResult) -> String {
    let a = result.series.desired.first().map_or(0, Vec::len);
    let mut out = String::from("t");
    for i in 1..=a {
        let _ = write!(out, ",desired{i}");
    }
    for i in 1..=a {
        let _ = write!(out, ",error{i}");
    }
    out.push('\n');
    for ((t, d), e) in result
        .series
        .time
        .iter()
        .zip(&result.series.desired)
        .zip(&result.series.error)
    {
        let _ = write!(out, "{t}");
        for v in d.iter().chain(e) {
            let _ = write!(out, ",{v}");
        }
        out.push('\n');
    }
    out
}

/// Drive `i`'s desired force (or error) over a run; an error where a record has no drive `i`.
fn column(result: &RunResult, i: usize, desired: bool) -> Result<Vec<f64>, String> {
    let source = if desired {
        &result.series.desired
    } else {
        &result.series.error
    };
    source
        .iter()
        .map(|row| {
            row.get(i).copied().ok_or_else(|| {
                format!(
                    "{}: a record has {} drives, not #{}",
                    result.strategy.key(),
                    row.len(),
                    i + 1
                )
            })
        })
        .collect()
}

/// Writes the analogues of Fig. 13 (internal force of #6–7: desired, and each strategy's
/// error) and Fig. 14 (desired drive forces #1–7, and the drive errors of the baseline and
/// the coordination strategies) for one scenario.
pub fn plots(
    dir: &Path,
    scenario: &str,
    results: &[&RunResult],
    force: &[usize],
) -> Result<(), String> {
    let Some(base) = results
        .iter()
        .find(|r| r.strategy == Strategy::ForcePositionHybrid)
    else {
        return Ok(());
    };
    let t = base.series.time.clone();
    let mut desired = Panel::new(
        "Desired internal force of the redundant drives",
        "t (s)",
        "force (N)",
    );
    for &i in force {
        desired = desired.with_series(Series::new(
            format!("#{}", i + 1),
            t.clone(),
            column(base, i, true)?,
        ));
    }
    let mut fig13 =
        Figure::new(format!("Internal force error of #6–7 ({scenario})")).with_panel(desired);
    for strategy in [
        Strategy::ForcePositionHybrid,
        Strategy::ActiveInternalForce,
        Strategy::NnActiveInternalForce,
        Strategy::IdentifiedModel,
    ] {
        if let Some(r) = results.iter().find(|r| r.strategy == strategy) {
            let mut panel = Panel::new(strategy.key(), "t (s)", "true − desired (N)");
            for &i in force {
                panel = panel.with_series(Series::new(
                    format!("#{}", i + 1),
                    t.clone(),
                    column(r, i, false)?,
                ));
            }
            fig13 = fig13.with_panel(panel);
        }
    }
    write_png(
        &dir.join(format!("fig13_{scenario}.png")),
        &fig13,
        1200,
        1700,
    )
    .map_err(|e| e.to_string())?;

    let a = base.series.desired.first().map_or(0, Vec::len);
    let mut desired = Panel::new(
        "Desired drive forces #1–7",
        "t (s)",
        "force (N) / torque (N·m)",
    );
    for i in 0..a {
        desired = desired.with_series(Series::new(
            format!("#{}", i + 1),
            t.clone(),
            column(base, i, true)?,
        ));
    }
    let mut fig14 = Figure::new(format!("Drive error of #1–7 ({scenario})")).with_panel(desired);
    for strategy in [
        Strategy::ForcePositionHybrid,
        Strategy::SynchronousCoordination,
        Strategy::NnSynchronousCoordination,
        Strategy::IdentifiedModel,
    ] {
        if let Some(r) = results.iter().find(|r| r.strategy == strategy) {
            let mut panel = Panel::new(strategy.key(), "t (s)", "true − desired (N, N·m)");
            for i in 0..a {
                panel = panel.with_series(Series::new(
                    format!("#{}", i + 1),
                    t.clone(),
                    column(r, i, false)?,
                ));
            }
            fig14 = fig14.with_panel(panel);
        }
    }
    write_png(
        &dir.join(format!("fig14_{scenario}.png")),
        &fig14,
        1200,
        1700,
    )
    .map_err(|e| e.to_string())
}
