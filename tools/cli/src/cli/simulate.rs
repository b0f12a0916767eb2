//! `parakin simulate`: the paper's closed loop for any compiled mechanism — the plant with
//! the spec's drives and sensors under the five strategies, along the reference swing, a
//! trajectory file or the spec's default trajectory.
//!
//! The plant and the controllers are fixed-size code, specialised to a mechanism at
//! compile time; the mechanism is picked at run time from the registry of the generated
//! crate (`parakin_generated::visit_spec`, by the FNV-1a hash of the spec's text), and any
//! other spec is specialised at run time ([`crate::jit`]).

use super::compiled::Either;
use super::desired::Desired;
use super::runs::{Progress, run_jobs};
use super::shared::{CliError, SpecArg};
use crate::report;
use parakin_kernel::{Mechanism, MechanismVisitor};
use parakin_runtime::{ControlConfig, GuardCounts, Strategy};
use parakin_sim::experiment::{GainRule, RunOptions, RunResult, Scenario, run};
use parakin_sim::faults::Injected;
use parakin_sim::trajectory::{DescribedTrajectory, State, SwingTrajectory, Trajectory};
use serde_json::{Map, Value, json};
use std::path::PathBuf;

/// Arguments of `parakin simulate`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The spec.
    #[command(flatten)]
    pub spec: SpecArg,
    /// Trajectory file (TOML); default: the swing for the reference robot's coordinates,
    /// else the spec's default trajectory.
    #[arg(long, value_name = "PATH")]
    trajectory: Option<PathBuf>,
    /// A strategy's key (`force_position_hybrid`, `active_internal_force`,
    /// `nn_active_internal_force`, `synchronous_coordination`,
    /// `nn_synchronous_coordination`, `identified_model`) or `all`.
    #[arg(long, default_value = "all")]
    strategy: String,
    /// `nominal` (plant = model), `mismatch` (plant masses +15 %, a payload unknown to
    /// the controllers on the end effector — a quarter of its mass unless `--payload`
    /// says otherwise: 1.5 kg on the reference robot's 6 kg platform A — and friction
    /// unknown to them) or `faults` (the nominal plant with NaN readings, 100 σ spikes, a
    /// 50 ms force-sensor dropout and a request beyond a drive's limit injected between
    /// the plant and the controllers).
    #[arg(long, default_value = "nominal")]
    scenario: String,
    /// The mismatch payload, kg, at the end effector's origin (only with `--scenario
    /// mismatch`); default a quarter of the end effector's mass
    /// (`parakin_sim::experiment::MISMATCH_PAYLOAD_SHARE`).
    #[arg(long, value_name = "KG", allow_hyphen_values = true)]
    payload: Option<f64>,
    /// Directory for simulate.json, the CSV time series and the PNG plots.
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// The plant's integrator: `multirate` (the rigid terms once per period, extrapolated;
    /// the drivetrains and L(q) at every RK4 stage) or `rk4` (every term at every stage;
    /// with 10 substeps the reference the default is held to).
    #[arg(long, default_value = "multirate")]
    integrator: String,
    /// RK4 substeps per 1 ms control period; default 4 (0.25 ms) for `multirate`, 10
    /// (0.1 ms) for `rk4`.
    #[arg(long)]
    substeps: Option<usize>,
    /// Turn sensor noise and encoder quantisation off.
    #[arg(long)]
    no_noise: bool,
    /// The controllers' gains: `synthesised` from the spec (every loop placed by the rules
    /// of `parakin tune`) or `paper` (the rule tuned once on the reference robot, as
    /// `parakin paper` runs).
    #[arg(long, default_value = "synthesised")]
    gains: String,
}

/// The gain rule `--gains` names.
pub fn gain_rule(name: &str) -> Result<GainRule, CliError> {
    match name {
        "synthesised" => Ok(GainRule::Synthesised),
        "paper" => Ok(GainRule::Paper),
        other => Err(CliError::Message(format!(
            "unknown gains `{other}`: give `synthesised` or `paper`"
        ))),
    }
}

/// The strategies `--strategy` names.
fn strategies(name: &str) -> Result<Vec<Strategy>, CliError> {
    if name == "all" {
        return Ok(Strategy::ALL.to_vec());
    }
    Strategy::ALL
        .iter()
        .find(|s| s.key() == name)
        .map(|&s| vec![s])
        .ok_or_else(|| {
            let keys: Vec<&str> = Strategy::ALL.iter().map(|s| s.key()).collect();
            CliError::Message(format!(
                "unknown strategy `{name}`: give one of {} or `all`",
                keys.join(", ")
            ))
        })
}

/// The scenario `name` for `mechanism`: the mismatch's payload `payload` kg, or
/// [`parakin_sim::experiment::MISMATCH_PAYLOAD_SHARE`] of the end effector's mass.
pub fn scenario(
    name: &str,
    mechanism: &parakin_model::Mechanism,
    payload: Option<f64>,
) -> Result<Scenario, CliError> {
    if let Some(kg) = payload {
        if name != "mismatch" {
            return Err(CliError::Message(format!(
                "--payload is the mismatch scenario's payload; the `{name}` scenario has none \
                 (give --scenario mismatch)"
            )));
        }
        if !(kg.is_finite() && kg >= 0.0) {
            return Err(CliError::Message(format!(
                "--payload must be a mass of 0 kg or more, got {kg}"
            )));
        }
    }
    match name {
        "nominal" => Ok(Scenario::NOMINAL),
        "mismatch" => {
            let rule = Scenario::mismatch_for(end_effector_mass(mechanism));
            Ok(Scenario {
                payload: payload.unwrap_or(rule.payload),
                ..rule
            })
        }
        "faults" => Ok(Scenario::FAULTS),
        other => Err(CliError::Message(format!(
            "unknown scenario `{other}`: give `nominal`, `mismatch` or `faults`"
        ))),
    }
}

/// The mass of the end effector (`[mechanism] end_effector`, or the deepest body), kg.
pub fn end_effector_mass(mechanism: &parakin_model::Mechanism) -> f64 {
    mechanism
        .bodies
        .get(mechanism.end_effector)
        .and_then(|b| b.inertia)
        .map_or(0.0, |i| i.mass)
}

/// The plan along `desired` (every 10 ms, at the nominal parameters: the minimum-norm
/// forces f_r the controllers distribute, before they are clipped to the limits) against
/// the actuators' limits and strokes, and the warning that the plan breaks a limit at the
/// start already, if it does.
fn check_plan(
    mechanism: &parakin_model::Mechanism,
    desired: &Desired,
) -> Result<(crate::limits::LimitScan, Option<String>), CliError> {
    let evaluator = parakin_sim::evaluator::Interpreted::new(mechanism.clone());
    let steps = (desired.duration() / 0.01).ceil().max(1.0) as usize;
    let table = super::swing::swing_table(&evaluator, mechanism, desired, steps)?;
    let start = table.limits.over_at_start().then(|| {
        format!(
            "the plan breaks an actuator's limit at the start already (t = 0 s, q = {}): \
             the controllers clip it to the limit from the first period, and the run cannot \
             track it",
            table.names.state(&desired.sample(0.0).q)
        )
    });
    Ok((table.limits, start))
}

/// Every 10 ms of `desired`, the dyads of `mechanism` within reach and away from their
/// folds ([`super::swing::check_dyads`]); the first time they are not is an error.
fn dyads_along(mechanism: &parakin_model::Mechanism, desired: &Desired) -> Result<(), CliError> {
    if mechanism.dyads.is_empty() {
        return Ok(());
    }
    let steps = (desired.duration() / 0.01).ceil().max(1.0) as usize;
    for k in 0..=steps {
        let t = desired.duration() * k as f64 / steps as f64;
        let q = desired.sample(t).q;
        super::swing::check_dyads(mechanism, &q).map_err(|why| {
            CliError::Message(format!("{} {why} at t = {t} s, q = {q:?}", desired.label()))
        })?;
    }
    Ok(())
}

/// What a simulation is asked for, besides the spec: `parakin simulate`'s options.
#[derive(Debug, Clone, PartialEq)]
pub struct Request {
    /// A trajectory file; `None` for the swing (the reference robot's coordinates) or the
    /// spec's default trajectory.
    pub trajectory: Option<PathBuf>,
    /// Strategies' keys, or `all`.
    pub strategies: Vec<String>,
    /// `nominal`, `mismatch` or `faults`.
    pub scenario: String,
    /// The mismatch payload, kg (`--payload`); `None` for the rule's.
    pub payload: Option<f64>,
    /// The controllers' gains: `synthesised` or `paper` (`--gains`).
    pub gains: String,
    /// The plant's integrator: `multirate` or `rk4` (`--integrator`).
    pub integrator: String,
    /// RK4 substeps per 1 ms control period; `None` for the integrator's default.
    pub substeps: Option<usize>,
    /// Sensor noise and encoder quantisation on.
    pub noise: bool,
    /// Progress on stderr (the command line: the runs' on a terminal, a run-time
    /// specialisation's) or none (a library caller).
    pub progress: bool,
}

impl Request {
    /// `parakin simulate`'s defaults: every strategy along the default trajectory in the
    /// nominal scenario, synthesised gains, the multirate plant at its default substeps, noise on, no progress.
    pub fn new() -> Self {
        Self {
            trajectory: None,
            strategies: vec!["all".into()],
            scenario: "nominal".into(),
            payload: None,
            gains: "synthesised".into(),
            integrator: "multirate".into(),
            substeps: None,
            noise: true,
            progress: false,
        }
    }
}

impl Default for Request {
    fn default() -> Self {
        Self::new()
    }
}

/// A simulation's outcome: the runs in the order of the strategies asked for.
#[derive(Debug, Clone)]
pub struct Simulated {
    /// The mechanism simulated.
    pub mechanism: parakin_model::Mechanism,
    /// Its coordinates and drives by number and name.
    pub names: parakin_model::names::Names,
    /// What the trajectory is called (`the swing`, `trajectory FILE`, …).
    pub trajectory: String,
    /// The trajectory's duration, s.
    pub duration: f64,
    /// The scenario (its payload included).
    pub scenario: Scenario,
    /// One run per strategy.
    pub results: Vec<RunResult>,
    /// The plan against the actuators' limits and strokes.
    pub limits: crate::limits::LimitScan,
    /// The warning that the plan breaks a limit at its start already, if it does.
    pub over_at_start: Option<String>,
    /// Whether the paper's figures apply (the reference robot along the swing, with the
    /// paper's payload or none).
    pub reference: bool,
    /// Whether the runs were on kernels specialised at run time ([`crate::jit`]) rather
    /// than built in.
    pub specialised: bool,
}

impl Simulated {
    /// `simulate.json`: [`summary`] with the payload, the names and the plan's warnings.
    pub fn to_json(&self) -> Value {
        let mut json = summary(&self.mechanism.name, self.scenario, &self.results);
        if let Value::Object(map) = &mut json {
            map.insert("payload_kg".into(), json!(self.scenario.payload));
            map.insert("names".into(), names_json(&self.names));
            map.insert("warnings".into(), self.limits.warnings_json());
        }
        json
    }

    /// The strategies that diverged, each `KEY at t = T s (REASON)`.
    pub fn diverged(&self) -> Vec<String> {
        self.results
            .iter()
            .filter_map(|r| {
                r.diverged
                    .as_ref()
                    .map(|d| format!("{} at t = {:.3} s ({})", r.strategy.key(), d.t, d.reason))
            })
            .collect()
    }
}

/// Simulates spec `text` (read under `name`) as `parakin simulate` does: on the compiled
/// kernels of `R` or of the reference mechanisms, else on the spec's kernels specialised
/// at run time ([`crate::jit`]). A diverged run is a result (its `diverged` says where),
/// not an error.
pub fn simulate<R: super::registry::Registry>(
    text: &str,
    name: &str,
    request: &Request,
) -> Result<Simulated, CliError> {
    let (integrator, substeps) =
        super::shared::plant_integrator(&request.integrator, request.substeps)?;
    let mut chosen: Vec<Strategy> = Vec::new();
    for key in &request.strategies {
        for s in strategies(key)? {
            if !chosen.contains(&s) {
                chosen.push(s);
            }
        }
    }
    let mechanism = super::shared::load(text, name)?;
    let scenario = scenario(&request.scenario, &mechanism, request.payload)?;
    let names = parakin_model::names::Names::of(&mechanism);
    let desired = Desired::choose(&mechanism, request.trajectory.as_deref())?;
    dyads_along(&mechanism, &desired)?;
    let (limits, over_at_start) = check_plan(&mechanism, &desired)?;
    if request.progress {
        if let Some(warning) = &over_at_start {
            eprintln!("warning: {warning}");
        }
        limits.print();
    }
    let options = RunOptions {
        gains: gain_rule(&request.gains)?,
        substeps,
        integrator,
        noise: request.noise,
        end: desired.duration(),
        ..RunOptions::default()
    };
    // The paper's figures beside the reference robot's, along its swing, with its payload.
    let reference = text == parakin_model::REFERENCE_SPEC
        && matches!(desired, Desired::Swing(_))
        && (scenario.payload == 0.0 || scenario.payload == Scenario::MISMATCH.payload);
    let progress = if request.progress {
        Progress::OnTerminal
    } else {
        Progress::Never
    };
    let jobs: Vec<(Scenario, Strategy)> = chosen.iter().map(|&s| (scenario, s)).collect();
    let visitor = Simulation {
        desired: &desired,
        jobs: jobs.clone(),
        options,
        progress,
    };
    let hash = parakin_codegen::emit::spec_hash(text);
    let (outcome, specialised) = match Either::<R>::visit(hash, visitor) {
        Some(outcome) => (outcome?, false),
        None => (
            self::specialised(text, name, &desired, &jobs, &options, progress)?,
            true,
        ),
    };
    Ok(Simulated {
        trajectory: desired.label().to_string(),
        duration: desired.duration(),
        mechanism,
        names,
        scenario,
        results: outcome.results,
        limits,
        over_at_start,
        reference,
        specialised,
    })
}

/// Runs the command.
pub fn run_command<R: super::registry::Registry>(args: &Args) -> Result<(), CliError> {
    let (text, name) = args.spec.source()?;
    let request = Request {
        trajectory: args.trajectory.clone(),
        strategies: vec![args.strategy.clone()],
        scenario: args.scenario.clone(),
        payload: args.payload,
        gains: args.gains.clone(),
        integrator: args.integrator.clone(),
        substeps: args.substeps,
        noise: !args.no_noise,
        progress: true,
    };
    let simulated = simulate::<R>(&text, &name, &request)?;
    let Simulated {
        mechanism,
        names,
        scenario,
        results,
        ..
    } = &simulated;
    // The reference robot by default (no --spec): its payload rule's figures.
    let reference = simulated.reference
        || args.spec.spec.is_none()
            && (scenario.payload == 0.0 || scenario.payload == Scenario::MISMATCH.payload);
    std::fs::create_dir_all(&args.out)
        .map_err(|e| CliError::Message(format!("cannot create {}: {e}", args.out.display())))?;
    let rows: Vec<&RunResult> = results.iter().collect();
    println!(
        "mechanism: {} ({} DOF, {} actuators), along {} over {} s",
        mechanism.name,
        mechanism.dof(),
        mechanism.actuators.len(),
        simulated.trajectory,
        simulated.duration
    );
    if scenario.payload > 0.0 {
        let body = mechanism
            .bodies
            .get(mechanism.end_effector)
            .map_or("?", |b| b.name.as_str());
        println!(
            "payload: {} kg on `{body}`, unknown to the controllers",
            parakin_model::names::short(scenario.payload)
        );
    }
    println!(
        "{}",
        // The paper has no figures of the faults.
        report::table_for(scenario.name, &rows, names, reference && !scenario.faults)
    );
    println!("{}", floor_line(results));
    println!("{}", guards_table(results, scenario.faults));
    for result in results {
        let path = args.out.join(format!(
            "{}_{}.csv",
            result.scenario.name,
            result.strategy.key()
        ));
        parakin_atomic::write(&path, report::csv(result, names)).map_err(CliError::Message)?;
    }
    report::strategy_plots(
        &args.out,
        scenario.name,
        &rows,
        names,
        &simulated.trajectory,
    )
    .map_err(CliError::Message)?;
    let json = serde_json::to_string_pretty(&simulated.to_json())
        .map_err(|e| CliError::Message(e.to_string()))?;
    let path = args.out.join("simulate.json");
    parakin_atomic::write(&path, json + "\n").map_err(CliError::Message)?;
    println!(
        "errors: true plant force − desired force of the distribution, over t ∈ [0, {}] s; \
         wrote {}",
        simulated.duration,
        args.out.display()
    );
    let diverged = simulated.diverged();
    if diverged.is_empty() {
        Ok(())
    } else {
        Err(CliError::Diverged(format!(
            "{} diverged: {}",
            if diverged.len() == 1 {
                "a strategy"
            } else {
                "strategies"
            },
            diverged.join("; ")
        )))
    }
}

/// Per coordinate, `values` as a JSON array (non-finite values as null).
fn per_coordinate(values: &[f64]) -> Value {
    Value::Array(values.iter().map(|v| finite(*v)).collect())
}

/// A finite number, or null.
fn finite(v: f64) -> Value {
    if v.is_finite() { json!(v) } else { Value::Null }
}

/// The runs on the kernels of a spec that is not built in, specialised at run time
/// ([`crate::jit`]).
fn specialised(
    text: &str,
    name: &str,
    desired: &Desired,
    jobs: &[(Scenario, Strategy)],
    options: &RunOptions,
    progress: Progress,
) -> Result<Outcome, CliError> {
    let shown = match progress {
        Progress::Never => crate::jit::Progress::Silent,
        Progress::Always | Progress::OnTerminal => crate::jit::Progress::Stderr,
    };
    let library =
        crate::jit::specialise(text, name, shown).map_err(|e| CliError::Message(e.to_string()))?;
    let trajectory: &dyn crate::jit::Sampler = match desired {
        Desired::Swing(swing) => swing,
        Desired::Described { trajectory, .. } => trajectory,
    };
    let control = ControlConfig::default();
    let results = run_jobs(
        jobs,
        |scenario, strategy| library.run(strategy, scenario, trajectory, control, options),
        progress,
    )?;
    Ok(Outcome { results })
}

/// The events the guards handled per strategy (`parakin_runtime::GuardCounts`), and in
/// the `faults` scenario what was injected and how much of it its guard handled.
fn guards_table(results: &[RunResult], faults: bool) -> String {
    use std::fmt::Write as _;
    let mut out = String::from("guards: events handled\n");
    let names = GuardCounts::NAMES;
    let _ = write!(out, "{:<28} |", "strategy");
    for name in names {
        let _ = write!(out, " {name:>w$}", w = name.len().max(5));
    }
    if faults {
        let _ = write!(out, " | handled/injected: nan spike dropout over_limit");
    }
    out.push('\n');
    for r in results {
        let _ = write!(out, "{:<28} |", r.strategy.key());
        for (name, count) in r.guards.entries() {
            let _ = write!(out, " {count:>w$}", w = name.len().max(5));
        }
        if faults {
            let (h, i) = (r.handled, r.injected);
            let _ = write!(
                out,
                " | {}/{} {}/{} {}/{} {}/{}",
                h.nan, i.nan, h.spike, i.spike, h.dropout, i.dropout, h.over_limit, i.over_limit
            );
        }
        out.push('\n');
    }
    out
}

/// The drives by number and name: all, the redundant ones (the internal force error's),
/// and the coordinates, with units.
fn names_json(names: &parakin_model::names::Names) -> Value {
    json!({
        "q": names.coordinates,
        "actuators": names.all().iter().map(|&i| names.actuator(i)).collect::<Vec<_>>(),
        "force_units": names.actuators.iter().map(|a| a.force_unit).collect::<Vec<_>>(),
        "redundant": names.redundant().iter().map(|&i| names.actuator(i)).collect::<Vec<_>>(),
    })
}

fn counts_json(entries: impl IntoIterator<Item = (&'static str, u32)>) -> Value {
    Value::Object(
        entries
            .into_iter()
            .map(|(name, count)| (name.to_string(), json!(count)))
            .collect(),
    )
}

fn injected_json(i: &Injected) -> Value {
    counts_json([
        ("nan", i.nan),
        ("spike", i.spike),
        ("dropout", i.dropout),
        ("over_limit", i.over_limit),
    ])
}

/// The least-squares floor of each strategy's drive error
/// (`parakin_sim::experiment::drive_error_floor`), peak and RMS: how far any distribution
/// of internal force could have brought its drive error.
fn floor_line(results: &[RunResult]) -> String {
    let figures = results
        .iter()
        .filter(|r| r.diverged.is_none())
        .map(|r| {
            format!(
                "{} {:.4}/{:.4}",
                r.strategy.key(),
                r.metrics.drive_error_floor_peak,
                r.metrics.drive_error_floor_rms
            )
        })
        .collect::<Vec<_>>()
        .join(", ");
    format!("drive error floor (its part no internal force can remove), peak/rms: {figures}\n")
}

/// `simulate.json`: `{"mechanism", "scenario", "strategies": {KEY: {metric: value, …,
/// "guards": {EVENT: COUNT}}}}`; in the `faults` scenario each strategy also has
/// `"faults": {"injected": {KIND: N}, "handled": {KIND: N}}`.
pub fn summary(mechanism: &str, scenario: Scenario, results: &[RunResult]) -> Value {
    let mut strategies = Map::new();
    for r in results {
        let mut entry = report::metrics_json(&r.metrics);
        if let Value::Object(map) = &mut entry {
            match &r.diverged {
                // A diverged run's figures are not the strategy's: null.
                Some(d) => {
                    for value in map.values_mut() {
                        *value = Value::Null;
                    }
                    map.insert("diverged".into(), json!({"t": d.t, "reason": d.reason}));
                    map.insert("tracking_error_peak".into(), Value::Null);
                    map.insert("tracking_error_rms".into(), Value::Null);
                }
                None => {
                    map.insert(
                        "drive_error_floor_peak".into(),
                        json!(r.metrics.drive_error_floor_peak),
                    );
                    map.insert(
                        "drive_error_floor_rms".into(),
                        json!(r.metrics.drive_error_floor_rms),
                    );
                    map.insert(
                        "tracking_error_peak".into(),
                        per_coordinate(&r.tracking.peak),
                    );
                    map.insert("tracking_error_rms".into(), per_coordinate(&r.tracking.rms));
                }
            }
            map.insert("guards".into(), counts_json(r.guards.entries()));
            if scenario.faults {
                map.insert(
                    "faults".into(),
                    json!({
                        "injected": injected_json(&r.injected),
                        "handled": injected_json(&r.handled),
                    }),
                );
            }
        }
        strategies.insert(r.strategy.key().to_string(), entry);
    }
    json!({
        "mechanism": mechanism,
        "scenario": scenario.name,
        "strategies": strategies,
    })
}

/// The swing (defined in the reference robot's five coordinates) as a trajectory of a
/// mechanism of `N` coordinates, which must be five.
struct SwingIn<const N: usize>(SwingTrajectory);

impl<const N: usize> SwingIn<N> {
    fn new(swing: SwingTrajectory) -> Result<Self, CliError> {
        if N == SwingTrajectory::DOF {
            Ok(Self(swing))
        } else {
            Err(CliError::Message(format!(
                "the swing moves {} coordinates, the mechanism has {N}",
                SwingTrajectory::DOF
            )))
        }
    }
}

impl<const N: usize> Trajectory<N> for SwingIn<N> {
    fn sample(&self, t: f64) -> State<N> {
        let s = self.0.sample(t);
        // N = 5, checked in `new`.
        let copy = |v: [f64; 5]| core::array::from_fn(|i| v.get(i).copied().unwrap_or(0.0));
        State {
            q: copy(s.q),
            qd: copy(s.qd),
            qdd: copy(s.qdd),
        }
    }
}

/// What a simulation returns: the runs.
struct Outcome {
    results: Vec<RunResult>,
}

/// The runs of one command, for the mechanism the registry hands over.
struct Simulation<'a> {
    desired: &'a Desired,
    jobs: Vec<(Scenario, Strategy)>,
    options: RunOptions,
    progress: Progress,
}

impl MechanismVisitor for Simulation<'_> {
    type Output = Result<Outcome, CliError>;

    fn visit<
        M: Mechanism<N, A, P>,
        const N: usize,
        const A: usize,
        const P: usize,
        const R: usize,
    >(
        self,
    ) -> Self::Output {
        let control = ControlConfig::default();
        let options = &self.options;
        let results = match self.desired {
            Desired::Swing(swing) => {
                let swing = SwingIn::<N>::new(*swing)?;
                run_jobs(
                    &self.jobs,
                    |scenario, strategy| {
                        run::<M, N, A, P, R>(strategy, scenario, &swing, control, options)
                    },
                    self.progress,
                )?
            }
            Desired::Described { trajectory, .. } => {
                let trajectory = DescribedTrajectory::<N>::new(trajectory.clone())
                    .map_err(|e| CliError::Message(e.to_string()))?;
                run_jobs(
                    &self.jobs,
                    |scenario, strategy| {
                        run::<M, N, A, P, R>(strategy, scenario, &trajectory, control, options)
                    },
                    self.progress,
                )?
            }
        };
        Ok(Outcome { results })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The mismatch payload is a quarter of the end effector's mass: the paper's 1.5 kg on
    /// the reference robot (so its tables do not change), 0.625 kg on the 2.5 kg platform
    /// of the planar 3-RPR; `--payload` sets it, and only in the mismatch scenario.
    #[test]
    fn the_mismatch_payload_fits_the_machine() {
        let reference = parakin_model::reference();
        assert_eq!(
            scenario("mismatch", &reference, None).ok(),
            Some(Scenario::MISMATCH)
        );
        let planar = parakin_model::parse(
            include_str!("../../../../model/specs/planar_3rpr.toml"),
            "planar_3rpr.toml",
        )
        .expect("spec");
        let s = scenario("mismatch", &planar, None).expect("scenario");
        assert_eq!((s.payload, s.mass_scale), (0.625, 1.15));
        assert_eq!(
            scenario("mismatch", &planar, Some(0.4))
                .map(|s| s.payload)
                .ok(),
            Some(0.4)
        );
        assert!(scenario("nominal", &planar, Some(0.4)).is_err());
        assert!(scenario("mismatch", &planar, Some(-1.0)).is_err());
        assert_eq!(
            scenario("nominal", &planar, None).ok(),
            Some(Scenario::NOMINAL)
        );
    }
}
