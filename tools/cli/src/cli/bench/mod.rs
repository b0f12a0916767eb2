//! `parakin bench`: a quick timing of the kernels, the kernel cycle, the controllers and the
//! plant, with the baselines beside them, as a Markdown table (the tables of
//! docs/performance.md) or JSON.
//!
//! Each figure is the median over batches of the mean time per call within a batch, with
//! the inputs cycling through seeded states and `std::hint::black_box` around inputs and
//! outputs. Without `--spec` the compiled reference kernels are timed, with the same
//! expression graph interpreted at run time (tapes with preallocated registers) and a
//! straightforward nalgebra + finite-difference implementation ([`parakin_sim::cycle::naive`])
//! as baselines. With `--spec` no compiled kernels exist for the spec in this binary, so the
//! interpreted tapes are timed (and the naive baseline beside them).

mod machine;
mod timer;
mod workspace_slice;

use super::{CliError, SpecArg};
use machine::Machine;
use parakin_codegen::derive::kernel_set;
use parakin_codegen::symbolic::Inputs;
use parakin_generated::Mechanism as _;
use parakin_generated::three_platform::{ACTUATORS, DOF, PARAMETERS, ThreePlatform};
use parakin_runtime::distribution::{
    Dims, DistributionSettings, minimum_norm_forces, non_redundant_and_coordination,
    synchronous_gain,
};
use parakin_runtime::{
    ControlConfig, Controller, FkOptions, ForwardKinematics, HybridController, Planner, RolesError,
    Strategy,
};
use parakin_sim::cycle::naive::NaiveModel;
use parakin_sim::cycle::{
    InterpretedCycle, ReferenceCycle, ReferencePlanner, TapeKernel, kernel_cycle, seeded_states,
};
use parakin_sim::experiment::{RunOptions, Scenario, run_reference};
use parakin_sim::plant::Plant;
use parakin_sim::trajectory::{State, SwingTrajectory, Trajectory};
use serde_json::{Map, Value, json};
use std::hint::black_box;
use std::time::Instant;
use timer::{Job, Timer, median};
use workspace_slice::WORKSPACE_GRID;

/// Arguments of `parakin bench`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    spec: SpecArg,
    /// Print one JSON object instead of the Markdown tables.
    #[arg(long)]
    json: bool,
    /// A much shorter budget (noisier figures), and no experiment run: for tests.
    #[arg(long)]
    quick: bool,
}

const R: usize = ACTUATORS - DOF;
/// Seed of the benchmark states.
const SEED: u64 = 0x5eed;
/// States the inputs cycle through (a power of two).
const STATES: usize = 8;

/// One row of the kernel table.
#[derive(Debug, Clone)]
struct Row {
    /// JSON key.
    key: &'static str,
    /// What the row times.
    label: String,
    /// Operations after CSE (sum over the row's kernels).
    operations: Option<usize>,
    /// The compiled kernels (reference only).
    generated: Option<f64>,
    /// The interpreted tapes.
    interpreted: Option<f64>,
    /// nalgebra + finite differences.
    naive: Option<f64>,
}

/// The kernels of a row, by their names in the kernel set.
fn row_kernels(key: &str, names: &[String]) -> Vec<String> {
    let single = |n: &str| vec![n.to_string()];
    match key {
        "poses" => names
            .iter()
            .filter(|n| n.starts_with("body_pose_") || n.starts_with("limb_pose_"))
            .cloned()
            .collect(),
        "L" => single("actuator_coordinates"),
        "J_r" => single("actuator_jacobian"),
        "Jdot_qd" => single("actuator_jacobian_rate_times_qd"),
        "M" => single("mass_matrix"),
        "c" => single("coriolis_forces"),
        "G" => single("gravity_forces"),
        "inverse_dynamics" => single("inverse_dynamics"),
        "dynamics_cycle" => single("dynamics_cycle"),
        "forward_dynamics_terms" => single("forward_dynamics_terms"),
        // The combined kernel where the set has one, else the five separate ones.
        "kernel_cycle" if names.iter().any(|n| n == "dynamics_cycle") => single("dynamics_cycle"),
        "kernel_cycle" => [
            "actuator_coordinates",
            "actuator_jacobian",
            "mass_matrix",
            "coriolis_forces",
            "gravity_forces",
        ]
        .map(String::from)
        .to_vec(),
        _ => Vec::new(),
    }
}

const ROWS: [(&str, &str); 12] = [
    ("poses", "poses (every body_pose + limb_pose)"),
    ("L", "L — actuator_coordinates"),
    ("J_r", "J_r — actuator_jacobian"),
    ("Jdot_qd", "J̇_r·q̇ — actuator_jacobian_rate_times_qd"),
    ("M", "M — mass_matrix"),
    ("c", "c — coriolis_forces"),
    ("G", "G — gravity_forces"),
    ("inverse_dynamics", "τ = M·q̈ + c + G — inverse_dynamics"),
    (
        "dynamics_cycle",
        "L, J_r, M, c, G, τ in one call — dynamics_cycle",
    ),
    (
        "forward_dynamics_terms",
        "L, J_r, M, c + G for the plant's RK4 stages — forward_dynamics_terms",
    ),
    (
        "distribution",
        "distribution: f_nr + K_c, f_r, K_sync from J_r, τ_req",
    ),
    (
        "kernel_cycle",
        "**kernel cycle**: L, J_r, M, c, G, τ_req, f_nr, f_r, K_c, K_sync",
    ),
];

/// The states as vectors (the interpreted and naive columns' inputs).
type DynamicStates = [(Vec<f64>, Vec<f64>, Vec<f64>)];

/// The interpreted column: the tapes of `mechanism`'s kernels and its interpreted cycle.
fn interpreted_jobs<'a>(
    mechanism: &parakin_model::Mechanism,
    set: &parakin_codegen::derive::KernelSet,
    states: &'a DynamicStates,
) -> Result<Vec<(&'static str, Job<'a>)>, CliError> {
    let params: Vec<f64> = set.parameters.iter().map(|p| p.nominal).collect();
    let names: Vec<String> = set.kernels.iter().map(|k| k.name.clone()).collect();
    let mut jobs: Vec<(&'static str, Job<'a>)> = Vec::new();
    for (key, _) in ROWS {
        match key {
            "distribution" => {}
            "kernel_cycle" => {
                let mut cycle = InterpretedCycle::new(mechanism, set);
                let (q, qd, qdd) = states
                    .first()
                    .ok_or_else(|| CliError::Message("no benchmark states".into()))?;
                cycle
                    .run(q, qd, qdd)
                    .map_err(|e| CliError::Message(format!("interpreted kernel cycle: {e}")))?;
                let mut inputs = states.iter().cycle();
                jobs.push((
                    key,
                    Box::new(move || {
                        let Some((q, qd, qdd)) = inputs.next() else {
                            return;
                        };
                        let _ = black_box(cycle.run(black_box(q), black_box(qd), black_box(qdd)));
                        black_box(cycle.f_r());
                    }),
                ));
            }
            _ => {
                let mut tapes: Vec<TapeKernel> = row_kernels(key, &names)
                    .iter()
                    .filter_map(|n| TapeKernel::new(set, n))
                    .collect();
                if tapes.is_empty() {
                    continue;
                }
                let params = params.clone();
                let mut states = states.iter().cycle();
                jobs.push((
                    key,
                    Box::new(move || {
                        let Some((q, qd, qdd)) = states.next() else {
                            return;
                        };
                        let inputs = Inputs {
                            q: black_box(q),
                            qd: black_box(qd),
                            qdd: black_box(qdd),
                            params: black_box(&params),
                        };
                        for t in tapes.iter_mut() {
                            black_box(t.eval(&inputs));
                        }
                    }),
                ));
            }
        }
    }
    Ok(jobs)
}

/// The naive column.
fn naive_jobs<'a>(
    model: &'a NaiveModel,
    states: &'a DynamicStates,
) -> Result<Vec<(&'static str, Job<'a>)>, CliError> {
    let (q, qd, qdd) = states
        .first()
        .ok_or_else(|| CliError::Message("no benchmark states".into()))?;
    model
        .kernel_cycle(q, qd, qdd)
        .map_err(|e| CliError::Message(format!("naive kernel cycle: {e}")))?;
    let mut jobs: Vec<(&'static str, Job<'a>)> = Vec::new();
    for (key, _) in ROWS {
        // The plant's kernel has no counterpart there: the plant runs only on generated or
        // interpreted kernels.
        if key == "distribution" || key == "forward_dynamics_terms" {
            continue;
        }
        let mut states = states.iter().cycle();
        jobs.push((
            key,
            Box::new(move || {
                let Some((q, qd, qdd)) = states.next() else {
                    return;
                };
                let (q, qd, qdd) = (black_box(&q[..]), black_box(&qd[..]), black_box(&qdd[..]));
                match key {
                    "poses" => {
                        let k = model.kinematics(q);
                        let axes: Vec<_> =
                            k.limbs.iter().map(|(f, t)| (t - f).normalize()).collect();
                        black_box((k, axes));
                    }
                    "L" => {
                        black_box(model.actuator_coordinates(q));
                    }
                    "J_r" => {
                        black_box(model.actuator_jacobian(q));
                    }
                    "Jdot_qd" => {
                        black_box(model.actuator_jacobian_rate_times_qd(q, qd));
                    }
                    "M" => {
                        black_box(model.mass_matrix(q));
                    }
                    "c" => {
                        black_box(model.coriolis_forces(q, qd));
                    }
                    "G" => {
                        black_box(model.gravity_forces(q));
                    }
                    "inverse_dynamics" => {
                        black_box(model.inverse_dynamics(q, qd, qdd));
                    }
                    "dynamics_cycle" => {
                        black_box(model.dynamics(q, qd, qdd));
                    }
                    _ => {
                        let _ = black_box(model.kernel_cycle(q, qd, qdd));
                    }
                }
            }),
        ));
    }
    Ok(jobs)
}

/// The compiled reference kernels; `cycles` are kernel cycles at `states` (the
/// distribution row's inputs).
fn generated_jobs<'a>(
    states: &'a [State<DOF>],
    cycles: &'a [ReferenceCycle],
    planner: &'a ReferencePlanner,
) -> Vec<(&'static str, Job<'a>)> {
    type K = ThreePlatform;
    let p = K::NOMINAL_PARAMETERS;
    let mut jobs: Vec<(&'static str, Job<'a>)> = Vec::new();
    let Some(first) = states.first() else {
        return jobs;
    };
    for (key, _) in ROWS {
        let mut inputs = states.iter().cycle();
        let mut next = move || black_box(inputs.next().unwrap_or(first));
        let job: Job<'a> = match key {
            "poses" => Box::new(move || {
                let s = next();
                for b in 0..K::BODY_NAMES.len() {
                    black_box(K::body_pose(&s.q, b));
                }
                for l in 0..K::LIMB_NAMES.len() {
                    black_box(K::limb_pose(&s.q, l));
                }
            }),
            "L" => Box::new(move || {
                let mut o = [0.0; ACTUATORS];
                K::actuator_coordinates(&next().q, &mut o);
                black_box(o);
            }),
            "J_r" => Box::new(move || {
                let mut o = [[0.0; DOF]; ACTUATORS];
                K::actuator_jacobian(&next().q, &mut o);
                black_box(o);
            }),
            "Jdot_qd" => Box::new(move || {
                let s = next();
                let mut o = [0.0; ACTUATORS];
                K::actuator_jacobian_rate_times_qd(&s.q, &s.qd, &mut o);
                black_box(o);
            }),
            "M" => Box::new(move || {
                let mut o = [[0.0; DOF]; DOF];
                K::mass_matrix(&next().q, black_box(&p), &mut o);
                black_box(o);
            }),
            "c" => Box::new(move || {
                let s = next();
                let mut o = [0.0; DOF];
                K::coriolis_forces(&s.q, &s.qd, black_box(&p), &mut o);
                black_box(o);
            }),
            "G" => Box::new(move || {
                let mut o = [0.0; DOF];
                K::gravity_forces(&next().q, black_box(&p), &mut o);
                black_box(o);
            }),
            "inverse_dynamics" => Box::new(move || {
                let s = next();
                let mut o = [0.0; DOF];
                K::inverse_dynamics(&s.q, &s.qd, &s.qdd, black_box(&p), &mut o);
                black_box(o);
            }),
            "dynamics_cycle" => Box::new(move || {
                let s = next();
                let mut o = (
                    [0.0; ACTUATORS],
                    [[0.0; DOF]; ACTUATORS],
                    [[0.0; DOF]; DOF],
                    [0.0; DOF],
                    [0.0; DOF],
                    [0.0; DOF],
                );
                K::dynamics_cycle(
                    &s.q,
                    &s.qd,
                    &s.qdd,
                    black_box(&p),
                    &mut o.0,
                    &mut o.1,
                    &mut o.2,
                    &mut o.3,
                    &mut o.4,
                    &mut o.5,
                );
                black_box(o);
            }),
            "forward_dynamics_terms" => Box::new(move || {
                let s = next();
                let mut o = (
                    [0.0; ACTUATORS],
                    [[0.0; DOF]; ACTUATORS],
                    [[0.0; DOF]; DOF],
                    [0.0; DOF],
                );
                K::forward_dynamics_terms(
                    &s.q,
                    &s.qd,
                    black_box(&p),
                    &mut o.0,
                    &mut o.1,
                    &mut o.2,
                    &mut o.3,
                );
                black_box(o);
            }),
            "distribution" => {
                let partition = planner.distributor.partition;
                let settings = DistributionSettings::default();
                let mut cycles = cycles.iter().cycle();
                Box::new(move || {
                    let Some(c) = cycles.next() else {
                        return;
                    };
                    let c = black_box(c);
                    let dims = Dims {
                        actuators: ACTUATORS,
                        dof: DOF,
                        position: &partition.position,
                        force: &partition.force,
                    };
                    let (mut f_nr, mut kc, mut f_r, mut ks) =
                        ([0.0; DOF], [0.0; DOF * R], [0.0; ACTUATORS], [0.0; R * DOF]);
                    let jr = c.jr.as_flattened();
                    let _ = non_redundant_and_coordination(
                        jr, &dims, &c.tau_req, &settings, &mut f_nr, &mut kc,
                    );
                    let _ = minimum_norm_forces(jr, &dims, &c.tau_req, &settings, &mut f_r);
                    let _ = synchronous_gain(&kc, &planner.we, &planner.wu, &mut ks);
                    black_box((f_nr, kc, f_r, ks));
                })
            }
            _ => {
                let mut c = ReferenceCycle::zeros();
                Box::new(move || {
                    let _ = black_box(kernel_cycle(planner, next(), &mut c));
                    black_box(&c);
                })
            }
        };
        jobs.push((key, job));
    }
    jobs
}

/// What the controller jobs work on: desired states along the swing, their plans, and a
/// plant started on the first.
struct ControlData {
    planner: Planner<ThreePlatform, DOF, ACTUATORS, PARAMETERS, R>,
    samples: Vec<State<DOF>>,
    plans: Vec<parakin_runtime::Plan<DOF, ACTUATORS, R>>,
    plant: Plant<ThreePlatform, DOF, ACTUATORS, PARAMETERS>,
    /// (L at a sample, the desired q 1 ms earlier): forward kinematics' inputs.
    fk_inputs: Vec<([f64; ACTUATORS], [f64; DOF])>,
    /// The forward kinematics solver, with the default options.
    fk: ForwardKinematics<ThreePlatform, DOF, ACTUATORS, PARAMETERS>,
}

impl ControlData {
    fn new() -> Result<Self, CliError> {
        let failed = |e: &dyn std::fmt::Display| CliError::Message(e.to_string());
        let planner = Planner::new().map_err(|e| failed(&e))?;
        let trajectory = SwingTrajectory::default();
        let samples: Vec<State<DOF>> = (0..STATES)
            .map(|k| trajectory.sample(0.37 + 1.93 * k as f64))
            .collect();
        let plans = samples
            .iter()
            .map(|s| planner.plan(s))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| failed(&e))?;
        let first = plans.first().ok_or_else(|| failed(&"no plans"))?;
        let plant = Plant::new_at(&first.state.q, &first.state.qd, &first.forces)
            .map_err(|e| failed(&e))?;
        let fk_inputs = (0..STATES)
            .map(|k| {
                let t = 0.37 + 1.93 * k as f64;
                let previous = trajectory.sample(t - 1e-3).q;
                let mut measured = [0.0; ACTUATORS];
                ThreePlatform::actuator_coordinates(&trajectory.sample(t).q, &mut measured);
                (measured, previous)
            })
            .collect::<Vec<_>>();
        // The timed solves are real ones: each input converges.
        let fk = ForwardKinematics::<ThreePlatform, DOF, ACTUATORS, PARAMETERS>::new(
            FkOptions::default(),
        )
        .map_err(|e| failed(&e))?;
        for (measured, previous) in &fk_inputs {
            fk.solve(measured, previous).map_err(|e| failed(&e))?;
        }
        Ok(Self {
            planner,
            samples,
            plans,
            plant,
            fk_inputs,
            fk,
        })
    }
}

/// What the control jobs time.
#[derive(Debug, Clone, Copy, PartialEq)]
enum ControlJob {
    Update(Strategy),
    Cycle(Strategy),
    PlantStep,
    ForwardKinematics,
}

/// The controller updates, the control cycles (Planner::plan + update) and the plant step.
fn control_jobs(data: &ControlData) -> Result<Vec<(ControlJob, Job<'_>)>, RolesError> {
    const DT: f64 = 1e-3;
    let measurement = *data.plant.measurement();
    let mut jobs: Vec<(ControlJob, Job<'_>)> = Vec::new();
    for strategy in Strategy::ALL {
        let fresh = || {
            HybridController::<DOF, ACTUATORS, R>::new(
                strategy,
                ControlConfig::default(),
                data.plant.drives(),
                &ThreePlatform::ROLES,
            )
        };
        let mut controller = fresh()?;
        let mut plans = data.plans.iter().cycle();
        jobs.push((
            ControlJob::Update(strategy),
            Box::new(move || {
                let Some(plan) = plans.next() else {
                    return;
                };
                let plan = black_box(plan);
                black_box(controller.update(plan, black_box(&measurement), DT));
            }),
        ));
        let mut controller = fresh()?;
        let mut samples = data.samples.iter().cycle();
        jobs.push((
            ControlJob::Cycle(strategy),
            Box::new(move || {
                let Some(s) = samples.next() else {
                    return;
                };
                let s = black_box(s);
                if let Ok(plan) = data.planner.plan(s) {
                    black_box(controller.update(&plan, black_box(&measurement), DT));
                }
            }),
        ));
    }
    // Forward kinematics from the previous period's q: the measured L at each sample of the
    // swing, solved from the desired q 1 ms earlier.
    let fk = &data.fk;
    let mut inputs = data.fk_inputs.iter().cycle();
    jobs.push((
        ControlJob::ForwardKinematics,
        Box::new(move || {
            let Some(input) = inputs.next() else {
                return;
            };
            let (measured, previous) = black_box(input);
            let _ = black_box(fk.solve(measured, previous));
        }),
    ));
    let torques = *data.plant.applied_torques();
    jobs.push((
        ControlJob::PlantStep,
        Box::new(move || {
            // Each step from the same state: a fresh copy (a memcpy) per step.
            let mut p = data.plant.clone();
            let _ = black_box(p.step(black_box(&torques), DT));
            black_box(&p);
        }),
    ));
    Ok(jobs)
}

/// Controllers, the control cycle, the plant step and (unless quick) one experiment run.
struct Control {
    updates: Vec<(Strategy, f64)>,
    cycles: Vec<(Strategy, f64)>,
    plant_step: f64,
    forward_kinematics: f64,
    experiment: Option<(Strategy, f64)>,
    identification: Option<f64>,
}

/// Runs timed of the experiment; the figure is their median.
const EXPERIMENT_RUNS: usize = 5;

/// One experiment run of one strategy (t = −1…16 s): the median of [`EXPERIMENT_RUNS`]
/// timed runs, in s.
fn experiment_run() -> Result<(Strategy, f64), CliError> {
    let strategy = Strategy::ForcePositionHybrid;
    let mut seconds = [0.0; EXPERIMENT_RUNS];
    for s in &mut seconds {
        let start = Instant::now();
        run_reference(
            strategy,
            Scenario::NOMINAL,
            ControlConfig::default(),
            &RunOptions::default(),
        )
        .map_err(|e| CliError::Message(e.to_string()))?;
        *s = start.elapsed().as_secs_f64();
    }
    Ok((strategy, median(&mut seconds)))
}

/// Timed identifications; the figure is their median.
const IDENTIFICATION_RUNS: usize = 3;

/// The identification of the reference robot's mismatch plant from 16 s of 1 kHz data:
/// the motion estimation from the sensors' record and the least-squares solves, as
/// [`identify_plant`](parakin_sim::identification::identify_plant) times them (the
/// excitation design and its simulated run are not counted); the median of
/// [`IDENTIFICATION_RUNS`], in s.
fn identification_run() -> Result<f64, CliError> {
    use parakin_sim::identification::{Options, identify_plant};
    let mut seconds = [0.0; IDENTIFICATION_RUNS];
    for s in &mut seconds {
        let identified =
            identify_plant::<ThreePlatform, DOF, ACTUATORS, PARAMETERS, { ACTUATORS - DOF }>(
                &Scenario::MISMATCH,
                &Options::default(),
            )
            .map_err(|e| CliError::Message(format!("identification: {e}")))?;
        *s = identified.identification_seconds;
    }
    Ok(median(&mut seconds))
}

fn ns_text(ns: Option<f64>) -> String {
    match ns {
        None => "—".into(),
        Some(v) if v >= 1e6 => format!("{:.2} ms", v / 1e6),
        Some(v) if v >= 1e4 => format!("{:.1} µs", v / 1e3),
        Some(v) => format!("{v:.0} ns"),
    }
}

fn ratio(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    Some(a? / b?)
}

fn ratio_text(r: Option<f64>) -> String {
    r.map_or("—".into(), |r| format!("{r:.1}×"))
}

fn met(ok: bool) -> &'static str {
    if ok { "met" } else { "missed" }
}

/// Runs the command.
pub fn run(args: &Args) -> Result<(), CliError> {
    let timer = Timer::new(args.quick);
    let compiled = args.spec.spec.is_none();
    let (text, name) = args.spec.source()?;
    let codegen_start = Instant::now();
    let mechanism = parakin_model::parse(&text, &name)?;
    let set = kernel_set(&mechanism);
    let module = parakin_codegen::emit::generate_from(&mechanism, &set, &text, &name)
        .map_err(|e| CliError::Message(e.to_string()))?;
    let codegen_s = codegen_start.elapsed().as_secs_f64();
    let workspace_s = workspace_slice::seconds(&mechanism, compiled, args.quick)?;
    let operations = |key: &str| -> Option<usize> {
        let names: Vec<String> = module
            .operation_counts
            .iter()
            .map(|(n, _)| n.clone())
            .collect();
        let wanted = row_kernels(key, &names);
        if wanted.is_empty() {
            return None;
        }
        Some(
            module
                .operation_counts
                .iter()
                .filter(|(n, _)| wanted.contains(n))
                .map(|(_, c)| c.total())
                .sum(),
        )
    };

    let ranges: Vec<[f64; 2]> = mechanism.coordinates.iter().map(|c| c.range).collect();
    let dynamic_states: Vec<(Vec<f64>, Vec<f64>, Vec<f64>)> = {
        let mut rng = parakin_sim::plant::SplitMix64::new(SEED);
        (0..STATES)
            .map(|_| {
                let q = ranges
                    .iter()
                    .map(|[lo, hi]| lo + (hi - lo) * rng.uniform())
                    .collect();
                let qd = ranges.iter().map(|_| rng.uniform() - 0.5).collect();
                let qdd = ranges.iter().map(|_| 2.0 * rng.uniform() - 1.0).collect();
                (q, qd, qdd)
            })
            .collect()
    };

    // Every job of every column and the control jobs, measured together round-robin.
    let states = seeded_states(&ThreePlatform::RANGES, SEED, STATES);
    let planner = ReferencePlanner::new().map_err(|e| CliError::Message(e.to_string()))?;
    let cycles: Vec<ReferenceCycle> = if compiled {
        states
            .iter()
            .map(|s| {
                let mut c = ReferenceCycle::zeros();
                kernel_cycle(&planner, s, &mut c).map(|()| c)
            })
            .collect::<Result<_, _>>()
            .map_err(|e| CliError::Message(format!("kernel cycle: {e}")))?
    } else {
        Vec::new()
    };
    let model = NaiveModel::new(&mechanism);
    let control_data = if compiled {
        Some(ControlData::new()?)
    } else {
        None
    };
    #[derive(Clone, Copy, PartialEq)]
    enum Tag {
        Generated(&'static str),
        Interpreted(&'static str),
        Naive(&'static str),
        Control(ControlJob),
    }
    let mut tags = Vec::new();
    let mut jobs: Vec<Job<'_>> = Vec::new();
    if compiled {
        for (k, j) in generated_jobs(&states, &cycles, &planner) {
            tags.push(Tag::Generated(k));
            jobs.push(j);
        }
    }
    for (k, j) in interpreted_jobs(&mechanism, &set, &dynamic_states)? {
        tags.push(Tag::Interpreted(k));
        jobs.push(j);
    }
    for (k, j) in naive_jobs(&model, &dynamic_states)? {
        tags.push(Tag::Naive(k));
        jobs.push(j);
    }
    if let Some(data) = &control_data {
        for (k, j) in control_jobs(data).map_err(|e| format!("controller: {e}"))? {
            tags.push(Tag::Control(k));
            jobs.push(j);
        }
    }
    let times = timer.measure(&mut jobs);
    drop(jobs);
    let time_of = |tag: Tag| {
        tags.iter()
            .position(|t| *t == tag)
            .and_then(|i| times.get(i).copied())
    };
    let rows: Vec<Row> = ROWS
        .iter()
        .map(|(key, label)| Row {
            key,
            label: label.to_string(),
            operations: operations(key),
            generated: time_of(Tag::Generated(key)),
            interpreted: time_of(Tag::Interpreted(key)),
            naive: time_of(Tag::Naive(key)),
        })
        .collect();
    let control = match &control_data {
        None => None,
        Some(_) => {
            let per = |f: fn(Strategy) -> ControlJob| -> Vec<(Strategy, f64)> {
                Strategy::ALL
                    .iter()
                    .filter_map(|s| time_of(Tag::Control(f(*s))).map(|t| (*s, t)))
                    .collect()
            };
            Some(Control {
                updates: per(ControlJob::Update),
                cycles: per(ControlJob::Cycle),
                plant_step: time_of(Tag::Control(ControlJob::PlantStep)).unwrap_or(f64::NAN),
                forward_kinematics: time_of(Tag::Control(ControlJob::ForwardKinematics))
                    .unwrap_or(f64::NAN),
                experiment: if args.quick {
                    None
                } else {
                    Some(experiment_run()?)
                },
                identification: if args.quick {
                    None
                } else {
                    Some(identification_run()?)
                },
            })
        }
    };

    let primary = |r: &Row| if compiled { r.generated } else { r.interpreted };
    let cycle = rows
        .iter()
        .find(|r| r.key == "kernel_cycle")
        .ok_or_else(|| CliError::Message("no kernel cycle row".into()))?;
    let Machine { cpu, cpus, date } = Machine::this();
    if args.json {
        let column = |f: &dyn Fn(&Row) -> Option<f64>| -> Value {
            let mut m = Map::new();
            for r in &rows {
                if r.key != "kernel_cycle"
                    && let Some(v) = f(r)
                {
                    m.insert(r.key.into(), json!(v));
                }
            }
            Value::Object(m)
        };
        let mut ops = Map::new();
        for r in &rows {
            if let Some(o) = r.operations {
                ops.insert(r.key.into(), json!(o));
            }
        }
        let mut value = json!({
            "mechanism": mechanism.name,
            "spec": name,
            "implementation": if compiled { "compiled" } else { "interpreted" },
            "kernel_cycle_ns": primary(cycle),
            "kernels": column(&primary),
            "operation_counts": Value::Object(ops),
            "interpreted": {
                "kernel_cycle_ns": cycle.interpreted,
                "kernels": column(&|r: &Row| r.interpreted),
            },
            "naive": {
                "kernel_cycle_ns": cycle.naive,
                "kernels": column(&|r: &Row| r.naive),
            },
            "codegen_s": codegen_s,
            "workspace_slice_s": workspace_s,
            "quick": args.quick,
            "machine": { "cpu": cpu, "cpus": cpus, "date": date },
        });
        let object = value
            .as_object_mut()
            .ok_or_else(|| CliError::Message("the JSON report is not an object".into()))?;
        if compiled {
            object.insert("ratios".into(), json!({
                "interpreted_over_generated": column(&|r: &Row| ratio(r.interpreted, r.generated)),
                "naive_over_generated": column(&|r: &Row| ratio(r.naive, r.generated)),
                "kernel_cycle": {
                    "interpreted_over_generated": ratio(cycle.interpreted, cycle.generated),
                    "naive_over_generated": ratio(cycle.naive, cycle.generated),
                },
            }));
        }
        if let Some(c) = &control {
            let per = |v: &[(Strategy, f64)]| -> Value {
                Value::Object(
                    v.iter()
                        .map(|(s, ns)| (s.key().to_string(), json!(ns)))
                        .collect(),
                )
            };
            object.insert(
                "control".into(),
                json!({
                    "update_ns": per(&c.updates),
                    "control_cycle_ns": per(&c.cycles),
                    "plant_step_ns": c.plant_step,
                    "forward_kinematics_ns": c.forward_kinematics,
                    "experiment_run_s": c.experiment.map(|(_, s)| s),
                    "identification_s": c.identification,
                }),
            );
        }
        println!("{value:#}");
        return Ok(());
    }

    let what = if compiled {
        "the compiled reference kernels, with the interpreted tapes and nalgebra + finite differences as baselines"
    } else {
        "the INTERPRETED tapes (no compiled kernels exist for this spec in this binary), with nalgebra + finite differences beside them"
    };
    println!("parakin bench — `{}` from {name}: {what}.", mechanism.name);
    println!(
        "Measured on {date} on this machine ({cpus} CPUs, {cpu}){}; median of {} batches of ≈{} ms, inputs cycling through {STATES} seeded states.",
        if args.quick { ", --quick (noisy)" } else { "" },
        timer.batches,
        timer.batch.as_secs_f64() * 1e3
    );
    println!();
    println!(
        "| kernel | ops after CSE | generated | interpreted | nalgebra + FD | interpreted / generated | nalgebra + FD / generated |"
    );
    println!("|---|---:|---:|---:|---:|---:|---:|");
    for r in &rows {
        println!(
            "| {} | {} | {} | {} | {} | {} | {} |",
            r.label,
            r.operations.map_or("—".into(), |o| o.to_string()),
            ns_text(r.generated),
            ns_text(r.interpreted),
            ns_text(r.naive),
            ratio_text(ratio(r.interpreted, r.generated)),
            ratio_text(ratio(r.naive, r.generated)),
        );
    }
    println!();
    if let Some(c) = &control {
        println!("| control (reference robot) | time |");
        println!("|---|---:|");
        for (s, ns) in &c.updates {
            println!(
                "| controller update: {} | {} |",
                s.key(),
                ns_text(Some(*ns))
            );
        }
        for (s, ns) in &c.cycles {
            println!(
                "| control cycle (Planner::plan + update): {} | {} |",
                s.key(),
                ns_text(Some(*ns))
            );
        }
        println!(
            "| plant step (1 ms = 10 RK4 substeps) | {} |",
            ns_text(Some(c.plant_step))
        );
        println!(
            "| forward kinematics (all 7 L → q, from the previous 1 ms period's q) | {} |",
            ns_text(Some(c.forward_kinematics))
        );
        match c.experiment {
            Some((s, secs)) => println!(
                "| experiment run ({}, nominal, t = −1…16 s; median of {EXPERIMENT_RUNS} runs) | {secs:.3} s |",
                s.key()
            ),
            None => println!("| experiment run | skipped (--quick) |"),
        }
        match c.identification {
            Some(secs) => println!(
                "| identification from 16 s of 1 kHz data (mismatch plant; motion estimation + solves; median of {IDENTIFICATION_RUNS}) | {secs:.3} s |"
            ),
            None => println!("| identification | skipped (--quick) |"),
        }
        println!();
    }
    println!("| target | measured | |");
    println!("|---|---:|---|");
    if let Some(ns) = cycle.generated {
        println!(
            "| kernel cycle ≤ 0.9 µs | {} | {} |",
            ns_text(Some(ns)),
            met(ns <= 900.0)
        );
    }
    if compiled {
        let worst = rows
            .iter()
            .filter_map(|r| ratio(r.interpreted, r.generated).map(|x| (x, r.key)))
            .min_by(|a, b| a.0.total_cmp(&b.0));
        if let Some(r) = ratio(cycle.interpreted, cycle.generated) {
            println!(
                "| generated ≥ 50× faster than interpreted | kernel cycle {r:.1}×{} | {} |",
                worst.map_or(String::new(), |(w, k)| format!(", lowest {w:.1}× ({k})")),
                met(r >= 50.0 && worst.is_none_or(|(w, _)| w >= 50.0))
            );
        }
    }
    if let Some(c) = &control {
        println!(
            "| forward kinematics ≤ 2 µs | {} | {} |",
            ns_text(Some(c.forward_kinematics)),
            met(c.forward_kinematics <= 2000.0)
        );
    }
    println!(
        "| spec → formatted source ≤ 0.5 s | {codegen_s:.3} s | {} |",
        met(codegen_s <= 0.5)
    );
    println!(
        "| one {WORKSPACE_GRID}×{WORKSPACE_GRID} workspace slice ≤ 0.5 s ({}, {} threads) | {workspace_s:.3} s | {} |",
        if compiled { "compiled" } else { "interpreted" },
        rayon::current_num_threads(),
        met(workspace_s <= 0.5)
    );
    if let Some((_, secs)) = control.as_ref().and_then(|c| c.experiment) {
        println!(
            "| one strategy's 16 s experiment ≤ 0.2 s | {secs:.3} s | {} |",
            met(secs <= 0.2)
        );
    }
    if let Some(secs) = control.as_ref().and_then(|c| c.identification) {
        println!(
            "| identification from 16 s of 1 kHz data ≤ 1 s | {secs:.3} s | {} |",
            met(secs <= 1.0)
        );
    }
    Ok(())
}
