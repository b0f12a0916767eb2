//! `parakin tune`: the gains synthesised from the spec for every actuator, with the
//! bandwidths, the drivetrain mode, the reflected inertia and the margins of each drive's
//! sampled loops (the period and one period of delay included, linearised at home), and
//! the paper's rule's gains with their margins beside them. The synthesis reads the inertia
//! reflected along each actuator off the mechanism's compiled kernels: the built-in ones,
//! or a new spec's specialised at run time ([`crate::jit`]), by the same
//! [`Tuning::of`].

use super::compiled::Either;
use super::shared::{CliError, SpecArg};
use crate::jit::abi::Tuning;
use parakin_kernel::{Mechanism, MechanismVisitor, Role};
use parakin_runtime::AxisGains;
use parakin_runtime::tuning::{
    self, AxisTuning, LoopMargins, margins::Margins, response::Sampling,
};
use serde_json::{Map, Value, json};

/// Arguments of `parakin tune`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The spec.
    #[command(flatten)]
    pub spec: SpecArg,
    /// The control period, s.
    #[arg(long, default_value_t = 1e-3)]
    period: f64,
    /// The computation delay of the drives' controller, in periods (0: the command
    /// computed from a sample applies from that sample on).
    #[arg(long, default_value_t = 0.0)]
    delay: f64,
}

/// `parakin tune`'s report for spec `text` (read under `name`) with control period
/// `period` (s) and a computation delay of `delay` periods, on the compiled kernels of `R`
/// or of the reference mechanisms, else on the spec's kernels specialised at run time
/// (`progress`: how a build shows).
pub fn tuning<R: super::registry::Registry>(
    text: &str,
    name: &str,
    period: f64,
    delay: f64,
    progress: crate::jit::Progress,
) -> Result<Value, CliError> {
    if !(delay.is_finite() && delay >= 0.0) {
        return Err(CliError::Message(format!(
            "--delay {delay} is not a number of periods >= 0"
        )));
    }
    if !(period.is_finite() && period > 0.0) {
        return Err(CliError::Message(format!(
            "--period {period} is not a positive number of seconds"
        )));
    }
    super::shared::load(text, name)?;
    let hash = parakin_codegen::emit::spec_hash(text);
    let tuning = match Either::<R>::visit(hash, Tune { period, delay }) {
        Some(tuning) => tuning?,
        None => crate::jit::specialise(text, name, progress)
            .map_err(|e| CliError::Message(e.to_string()))?
            .tune(period, delay)?,
    };
    Ok(report(&tuning, period, delay))
}

/// Runs the command.
pub fn run<R: super::registry::Registry>(args: &Args) -> Result<(), CliError> {
    let (text, name) = args.spec.source()?;
    let report = tuning::<R>(
        &text,
        &name,
        args.period,
        args.delay,
        crate::jit::Progress::Stderr,
    )?;
    let text =
        serde_json::to_string_pretty(&report).map_err(|e| CliError::Message(e.to_string()))?;
    println!("{text}");
    Ok(())
}

/// The report of `tuning`, synthesised for `period` and `delay`.
fn report(tuning: &Tuning, period: f64, delay: f64) -> Value {
    let sampling = Sampling { period, delay };
    let actuators: Vec<Value> = tuning
        .axes
        .iter()
        .zip(&tuning.paper)
        .zip(&tuning.actuator_names)
        .enumerate()
        .map(|(i, ((axis, paper), name))| actuator_json(i + 1, name, axis, paper, &sampling))
        .collect();
    json!({
        "mechanism": tuning.mechanism,
        "period": period,
        "delay_periods": delay,
        "coordination": {
            "rate": tuning.config.coordination_rate,
            "regularisation": tuning.config.coordination_regularisation,
        },
        "actuators": actuators,
    })
}

/// A finite number, or null (an infinite margin: the loop never crosses).
fn number(v: f64) -> Value {
    if v.is_finite() { json!(v) } else { Value::Null }
}

fn margins_json(m: &Margins) -> Value {
    json!({
        "phase_margin_deg": number(m.phase_margin_deg),
        "gain_margin_db": number(m.gain_margin_db),
        "crossover": number(m.crossover),
    })
}

fn loops_json(loops: &LoopMargins) -> Value {
    Value::Object(
        loops
            .entries()
            .iter()
            .filter_map(|(name, m)| m.map(|m| (name.to_string(), margins_json(&m))))
            .collect::<Map<_, _>>(),
    )
}

fn gains_json(g: &AxisGains, role: Role) -> Value {
    match role {
        Role::Position => json!({
            "position_kp": g.position_kp,
            "position_ki": g.position_ki,
            "velocity_kp": g.velocity_kp,
            "velocity_ki": g.velocity_ki,
        }),
        Role::Force => json!({
            "servo_damping": g.servo_damping,
            "force_kp": g.force_pid[0] * g.force_gain_scale,
            "force_ki": g.force_pid[1] * g.force_gain_scale,
            "force_kd": g.force_pid[2] * g.force_gain_scale,
        }),
    }
}

fn role_name(role: Role) -> &'static str {
    match role {
        Role::Position => "position",
        Role::Force => "force",
    }
}

/// The report of one actuator: the synthesised gains and their margins, then the
/// paper's rule's.
fn actuator_json(
    number_1based: usize,
    name: &str,
    axis: &AxisTuning,
    paper: &AxisGains,
    sampling: &Sampling,
) -> Value {
    let worst = axis.margins.worst();
    let paper_margins = tuning::loop_margins(&axis.plant, axis.role, paper, sampling);
    let paper_worst = paper_margins.worst();
    json!({
        "number": number_1based,
        "name": name,
        "role": role_name(axis.role),
        "gains": gains_json(&axis.gains, axis.role),
        "bandwidths": {
            "velocity": axis.bandwidths.velocity,
            "position": axis.bandwidths.position,
            "force": axis.bandwidths.force,
        },
        "drivetrain_mode": number(axis.plant.drivetrain_mode()),
        "reflected_inertia": axis.reflected_inertia,
        "phase_margin_deg": number(worst.phase_margin_deg),
        "gain_margin_db": number(worst.gain_margin_db),
        "loops": loops_json(&axis.margins),
        "paper": {
            "gains": gains_json(paper, axis.role),
            "phase_margin_deg": number(paper_worst.phase_margin_deg),
            "gain_margin_db": number(paper_worst.gain_margin_db),
            "loops": loops_json(&paper_margins),
        },
    })
}

/// The synthesis on the compiled mechanism the registry hands over.
struct Tune {
    period: f64,
    delay: f64,
}

impl MechanismVisitor for Tune {
    type Output = Result<Tuning, String>;

    fn visit<
        M: Mechanism<N, A, P>,
        const N: usize,
        const A: usize,
        const P: usize,
        const R: usize,
    >(
        self,
    ) -> Self::Output {
        Tuning::of::<M, N, A, P>(self.period, self.delay)
    }
}
