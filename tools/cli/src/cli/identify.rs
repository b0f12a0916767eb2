//! `parakin identify`: identification of the plant's inertial parameters and drive friction
//! from its sensors along an optimised excitation (`parakin_sim::identification`).

use super::compiled::Either;
use super::registry::Registry;
use super::shared::{CliError, SpecArg};
use parakin_kernel::{Mechanism, MechanismVisitor};
use parakin_plot::{Figure, Panel, PlotSeries, write_png};
use parakin_sim::experiment::Scenario;
use parakin_sim::identification::report::{self, Estimate, ForceComparison, Report};
use parakin_sim::identification::{Options, PredictionError};
use serde_json::{Map, Value, json};
use std::path::PathBuf;

/// Arguments of `parakin identify`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The spec.
    #[command(flatten)]
    pub spec: SpecArg,
    /// The plant: `mismatch` (masses +15 %, and a payload on the end effector — a quarter
    /// of its mass unless `--payload` says otherwise: 1.5 kg on the reference robot's 6 kg
    /// platform A) or `nominal`.
    #[arg(long, default_value = "mismatch")]
    scenario: String,
    /// The mismatch payload, kg, at the end effector's origin (only with `--scenario
    /// mismatch`).
    #[arg(long, value_name = "KG", allow_hyphen_values = true)]
    payload: Option<f64>,
    /// Directory for identification.json.
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// Turn sensor noise and encoder quantisation off.
    #[arg(long)]
    no_noise: bool,
}

fn estimate(e: &Estimate) -> Value {
    json!({
        "name": e.name,
        "value": e.value,
        "standard_deviation": e.standard_deviation,
        "truth": e.truth,
        "relative_error": e.relative_error(),
        "sigmas": e.sigmas(),
    })
}

fn prediction(p: &PredictionError) -> Value {
    json!({
        "joint_rms": p.joint_rms,
        "joint_relative": p.joint_relative,
        "force_drive_torque_rms": p.force_drive_torque_rms,
        "force_drive_torque_relative": p.force_drive_torque_relative,
    })
}

/// `identification.json`.
pub fn to_json(r: &Report) -> Value {
    let parameters: Map<String, Value> = r
        .parameters
        .iter()
        .map(|(n, v)| (n.clone(), json!(v)))
        .collect();
    json!({
        "mechanism": r.mechanism,
        "scenario": r.scenario,
        "parameters": parameters,
        "base_parameters": r.base_parameters.iter().map(estimate).collect::<Vec<_>>(),
        "friction": r.friction.iter().map(estimate).collect::<Vec<_>>(),
        "condition_number": r.condition_number,
        "excitation_condition_number": r.excitation_condition_number,
        "residual_rms": r.residual_rms,
        "fit_residual_rms": r.fit_residual_rms,
        "noise_sigma": r.noise_sigma,
        "residual_over_sigma": r.residual_rms / r.noise_sigma,
        "cutoff_hz": r.cutoff,
        "consistency": {
            "consistent_as_identified": r.consistency.violations.is_empty(),
            "violations": r.consistency.violations,
            "projections": r.consistency.projections,
            "base_shift": r.consistency.base_shift,
        },
        "validation": {
            "identified": prediction(&r.validation),
            "nominal_model": prediction(&r.validation_nominal),
        },
        "truth_error": {
            "base_parameters_max_relative": r.truth_error_base,
            "base_parameters_max_sigmas": r.truth_error_sigmas,
            "friction_max_relative": r.truth_error_friction,
        },
        "rows": r.rows,
        "samples": r.samples,
        "saturated_samples": r.saturated_samples,
        "identification_seconds": r.identification_seconds,
        "design_seconds": r.design_seconds,
    })
}

/// Measured against predicted forces of the position drives on the validation trajectory:
/// one panel per drive with the identified and the nominal model's predictions (the
/// identified one drawn last, over the measured force it matches), then the identified
/// model's prediction error of every drive.
fn validation_figure(forces: &ForceComparison) -> Figure {
    let mut figure = Figure::new(
        "Validation trajectory: position drives' measured force against the models' predictions",
    );
    let mut errors = Panel::new(
        "identified model: measured − predicted",
        "t (s)",
        "force (N) / torque (N·m)",
    );
    for (c, &i) in forces.drives.iter().enumerate() {
        let series = |name: &str, values: &[Vec<f64>]| {
            PlotSeries::new(
                name,
                forces.times.clone(),
                values.get(c).cloned().unwrap_or_default(),
            )
        };
        figure = figure.with_panel(
            Panel::new(format!("#{}", i + 1), "t (s)", "force (N) / torque (N·m)")
                .with_series(series("nominal model", &forces.nominal))
                .with_series(series(
                    "measured (current estimate, low-passed)",
                    &forces.measured,
                ))
                .with_series(series("identified model", &forces.identified)),
        );
        let error = forces
            .measured
            .get(c)
            .zip(forces.identified.get(c))
            .map(|(m, p)| m.iter().zip(p).map(|(m, p)| m - p).collect())
            .unwrap_or_default();
        errors = errors.with_series(PlotSeries::new(
            format!("#{}", i + 1),
            forces.times.clone(),
            error,
        ));
    }
    figure.with_panel(errors)
}

/// The identification of the compiled mechanism the visitor is called with.
struct Identification {
    scenario: Scenario,
    options: Options,
}

impl MechanismVisitor for Identification {
    type Output = Result<Report, CliError>;

    fn visit<
        M: Mechanism<N, A, P>,
        const N: usize,
        const A: usize,
        const P: usize,
        const R: usize,
    >(
        self,
    ) -> Self::Output {
        report::run::<M, N, A, P, R>(&self.scenario, &self.options)
            .map_err(|e| CliError::Message(format!("{}: {e}", M::NAME)))
    }
}

/// What an identification is asked for, besides the spec.
#[derive(Debug, Clone, PartialEq)]
pub struct Request {
    /// `mismatch` or `nominal`.
    pub scenario: String,
    /// The mismatch payload, kg (`--payload`); `None` for the rule's.
    pub payload: Option<f64>,
    /// Sensor noise and encoder quantisation on.
    pub noise: bool,
    /// The progress of a run-time specialisation on stderr (the command line) or none.
    pub progress: crate::jit::Progress,
}

/// Identifies spec `text` (read under `name`) as `parakin identify` does: on the compiled
/// kernels of `R` or of the reference mechanisms, else on the spec's kernels specialised
/// at run time ([`crate::jit`]).
pub fn identification<R: Registry>(
    text: &str,
    name: &str,
    request: &Request,
) -> Result<Report, CliError> {
    let mechanism = super::shared::load(text, name)?;
    let scenario = match request.scenario.as_str() {
        "mismatch" | "nominal" => {
            super::simulate::scenario(&request.scenario, &mechanism, request.payload)?
        }
        other => {
            return Err(CliError::Message(format!(
                "unknown scenario `{other}` (mismatch or nominal)"
            )));
        }
    };
    let options = Options {
        noise: request.noise,
        ..Options::default()
    };
    let compiled = Either::<R>::visit(
        parakin_codegen::emit::spec_hash(text),
        Identification { scenario, options },
    );
    match compiled {
        Some(report) => report,
        // Not built in: specialised at run time.
        None => crate::jit::specialise(text, name, request.progress)
            .map_err(|e| CliError::Message(e.to_string()))?
            .identify(&scenario, &options)
            .map_err(|e| CliError::Message(format!("{name}: {e}"))),
    }
}

/// Runs the command on the compiled kernels of the spec (those of `R` or the reference
/// mechanisms'; any other spec's specialised at run time, [`crate::jit`]).
pub fn run<R: Registry>(args: &Args) -> Result<(), CliError> {
    let (text, name) = args.spec.source()?;
    let request = Request {
        scenario: args.scenario.clone(),
        payload: args.payload,
        noise: !args.no_noise,
        progress: crate::jit::Progress::Stderr,
    };
    let r = identification::<R>(&text, &name, &request)?;
    println!(
        "identification — {} ({} plant), {} samples at 1 kHz ({} with a saturated command), {} rows, {} base parameters",
        r.mechanism,
        r.scenario,
        r.samples,
        r.saturated_samples,
        r.rows,
        r.base_parameters.len()
    );
    println!(
        "{:<44} {:>13} {:>11} {:>13} {:>7} {:>9}",
        "parameter", "identified", "σ", "plant", "|e|/σ", "rel err"
    );
    // The position drives' friction columns are base parameters too: listed once, with
    // the friction.
    let inertial = r
        .base_parameters
        .iter()
        .filter(|e| !e.name.starts_with('#'));
    for e in inertial.chain(&r.friction) {
        let mut name = e.name.clone();
        if name.chars().count() > 44 {
            name = name.chars().take(43).collect::<String>() + "…";
        }
        println!(
            "{name:<44} {:>13.5e} {:>11.3e} {:>13.5e} {:>7.2} {:>9.2e}",
            e.value,
            e.standard_deviation,
            e.truth,
            e.sigmas(),
            e.relative_error()
        );
    }
    println!(
        "condition number: {:.4e} (excitation as planned: {:.4e})",
        r.condition_number, r.excitation_condition_number
    );
    println!(
        "residual RMS (J_rᵀ·f − W·θ̂): least-squares fit {:.4} N / N·m = {:.2} σ, consistent model {:.4} = {:.2} σ (the sensors' σ in the rows {:.4}); low-pass {:.1} Hz",
        r.fit_residual_rms,
        r.fit_residual_rms / r.noise_sigma,
        r.residual_rms,
        r.residual_rms / r.noise_sigma,
        r.noise_sigma,
        r.cutoff
    );
    if r.consistency.violations.is_empty() {
        println!(
            "physically consistent as identified (every pseudo-inertia PSD, drives' values > 0)"
        );
    } else {
        println!(
            "not consistent as identified: {}; projected onto the consistent set in {} alternating projections, base parameters moved by at most {:.2e} (relative)",
            r.consistency.violations.join("; "),
            r.consistency.projections,
            r.consistency.base_shift
        );
    }
    println!(
        "validation (second trajectory): joint RMS {:.4} ({:.2} %), force-drive motor torque RMS {:.3e} N·m ({:.2} %); nominal model: {:.4} ({:.2} %), {:.3e} N·m ({:.2} %)",
        r.validation.joint_rms,
        100.0 * r.validation.joint_relative,
        r.validation.force_drive_torque_rms,
        100.0 * r.validation.force_drive_torque_relative,
        r.validation_nominal.joint_rms,
        100.0 * r.validation_nominal.joint_relative,
        r.validation_nominal.force_drive_torque_rms,
        100.0 * r.validation_nominal.force_drive_torque_relative,
    );
    println!(
        "truth error (report only): base parameters max {:.2} σ, max relative {:.3e}; friction max relative {:.3e}",
        r.truth_error_sigmas, r.truth_error_base, r.truth_error_friction
    );
    println!(
        "time: identification from the recorded data {:.3} s; excitation design {:.3} s",
        r.identification_seconds, r.design_seconds
    );
    std::fs::create_dir_all(&args.out)
        .map_err(|e| CliError::Message(format!("cannot create {}: {e}", args.out.display())))?;
    let path = args.out.join("identification.json");
    let json =
        serde_json::to_string_pretty(&to_json(&r)).map_err(|e| CliError::Message(e.to_string()))?;
    parakin_atomic::write(&path, json + "\n").map_err(CliError::Message)?;
    let plot = args.out.join("identification_validation.png");
    let height = 300 * (r.validation_forces.drives.len() as u32 + 1) + 100;
    write_png(
        &plot,
        &validation_figure(&r.validation_forces),
        1200,
        height,
    )
    .map_err(|e| CliError::Message(format!("cannot write {}: {e}", plot.display())))?;
    println!("wrote {} and {}", path.display(), plot.display());
    Ok(())
}
