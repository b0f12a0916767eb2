//! The experiment's outputs: the per-scenario tables next to the paper's figures,
//! `paper.json`, CSV time series and PNG plots of the analogues of Figs. 13 and 14.

use parakin_model::names::Names;
use parakin_plot::{Figure, Panel, PlotSeries, write_png};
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
    table_with(scenario, results, "F6,7", true)
}

/// The table of one scenario of any mechanism: the errors of its redundant drives and of
/// all drives, as ratios to the baseline; with the paper's figures where `paper_column`
/// (the reference robot along its swing), else `—`. A line above it names the drives of
/// each group, with their units.
pub fn table_for(
    scenario: &str,
    results: &[&RunResult],
    names: &Names,
    paper_column: bool,
) -> String {
    let all = names.all();
    let legend = format!(
        "int: internal force error, of the {} (force-controlled; {}); drv: drive error, of \
         all drives #1–#{} ({})\n",
        names.redundant_drives(),
        names.force_unit(&names.redundant()),
        all.len(),
        names.force_unit(&all)
    );
    legend + &table_with(scenario, results, "int", paper_column)
}

/// The table, its internal-force columns headed `label peak` and `label rms`.
fn table_with(scenario: &str, results: &[&RunResult], label: &str, paper_column: bool) -> String {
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

/// The CSV time series of one run: t, the desired force and the error of every drive,
/// each column by the drive's number and name (`desired4_leg4`, `error4_leg4`).
pub fn csv(result: &RunResult, names: &Names) -> String {
    let a = result.series.desired.first().map_or(0, Vec::len);
    let mut out = String::from("t");
    for i in 0..a {
        let _ = write!(out, ",{}", names.actuator_column("desired", i));
    }
    for i in 0..a {
        let _ = write!(out, ",{}", names.actuator_column("error", i));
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
        desired = desired.with_series(PlotSeries::new(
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
                panel = panel.with_series(PlotSeries::new(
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
        desired = desired.with_series(PlotSeries::new(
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
                panel = panel.with_series(PlotSeries::new(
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

/// The files [`strategy_plots`] writes for `scenario`, in `dir`.
pub fn strategy_plot_paths(dir: &Path, scenario: &str) -> [std::path::PathBuf; 3] {
    [
        dir.join(format!("desired_forces_{scenario}.png")),
        dir.join(format!("internal_force_error_{scenario}.png")),
        dir.join(format!("drive_error_{scenario}.png")),
    ]
}

/// One figure per quantity, every strategy of `results` in each, for `parakin simulate`
/// on any mechanism: the desired drive forces (the baseline's plan), the internal force
/// error of each redundant drive, and the error of each drive. The panels of an error
/// figure share one y range, so that the strategies compare at a glance; every title
/// names the mechanism, the scenario and `along` (the trajectory), every drive its number
/// and name. Returns the files written ([`strategy_plot_paths`]).
pub fn strategy_plots(
    dir: &Path,
    scenario: &str,
    results: &[&RunResult],
    names: &Names,
    along: &str,
) -> Result<Vec<std::path::PathBuf>, String> {
    let Some(first) = results
        .iter()
        .find(|r| r.strategy == Strategy::ForcePositionHybrid)
        .or_else(|| results.first())
    else {
        return Ok(Vec::new());
    };
    let t = first.series.time.clone();
    let a = first.series.desired.first().map_or(0, Vec::len);
    let all: Vec<usize> = (0..a).collect();
    let context = format!("{}, scenario {scenario}, along {along}", names.mechanism);
    let [desired_path, internal_path, drive_path] = strategy_plot_paths(dir, scenario);
    let height = |panels: usize| (240 * panels as u32 + 80).clamp(400, 4000);

    let mut desired = Panel::new(
        format!("Desired forces of {} (its plan)", first.strategy.key()),
        "t (s)",
        format!("force ({})", names.force_unit(&all)),
    );
    for &i in &all {
        desired = desired.with_series(PlotSeries::new(
            names.actuator(i),
            t.clone(),
            column(first, i, true)?,
        ));
    }
    let figure = Figure::new(format!("Desired drive forces — {context}")).with_panel(desired);
    write_png(&desired_path, &figure, 1400, 700).map_err(|e| e.to_string())?;
    let mut written = vec![desired_path];

    // One panel per drive, a series per strategy.
    let per_drive = |drives: &[usize], title: String| -> Result<Figure, String> {
        let mut figure = Figure::new(title);
        for &i in drives {
            let unit = names.actuators.get(i).map_or("N", |a| a.force_unit);
            let mut panel = Panel::new(
                format!("{}: true − desired force", names.actuator(i)),
                "t (s)",
                format!("error ({unit})"),
            );
            for r in results {
                panel = panel.with_series(PlotSeries::new(
                    r.strategy.key(),
                    r.series.time.clone(),
                    column(r, i, false)?,
                ));
            }
            figure = figure.with_panel(panel);
        }
        Ok(figure.with_shared_y(0))
    };
    let redundant = names.redundant();
    if !redundant.is_empty() {
        let figure = per_drive(
            &redundant,
            format!(
                "Internal force error of the {} — {context}",
                names.redundant_drives()
            ),
        )?;
        write_png(&internal_path, &figure, 1400, height(redundant.len()))
            .map_err(|e| e.to_string())?;
        written.push(internal_path);
    }
    let figure = per_drive(&all, format!("Drive error, every drive — {context}"))?;
    write_png(&drive_path, &figure, 1400, height(a)).map_err(|e| e.to_string())?;
    written.push(drive_path);
    Ok(written)
}
