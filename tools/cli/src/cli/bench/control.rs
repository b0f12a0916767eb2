//! The control table of `parakin bench` (compiled reference robot only): what its jobs work
//! on ([`ControlData`]), what they time ([`ControlJob`]: every strategy's update and control
//! cycle, forward kinematics, the plant step of both integrators), and the figures
//! ([`Control`]) with the whole experiment run, the plants over the experiment
//! ([`super::plant`]) and the identification, timed on their own.

use super::states::{R, STATES};
use super::timer::{Job, cycling, median, thread_time};
use crate::cli::CliError;
use parakin_generated::Mechanism as _;
use parakin_generated::three_platform::{ACTUATORS, DOF, PARAMETERS, ThreePlatform};
use parakin_runtime::{
    ControlConfig, Controller, FkOptions, ForwardKinematics, HybridController, Plan, Planner,
    RolesError, Strategy,
};
use parakin_sim::experiment::{GainRule, RunOptions, Scenario, run_reference};
use parakin_sim::plant::{Integrator, Plant, PlantError};
use parakin_sim::trajectory::{State, SwingTrajectory, Trajectory};
use std::hint::black_box;

/// The plants whose step is timed, (integrator, substeps): the experiment's default, then
/// the reference it is held to, RK4 at 10 substeps (0.1 ms).
pub(super) fn timed_plants() -> [(Integrator, usize); 2] {
    let default = RunOptions::default();
    [
        (default.integrator, default.substeps),
        (Integrator::Rk4, 10),
    ]
}

type ReferencePlant = Plant<ThreePlatform, DOF, ACTUATORS, PARAMETERS>;

/// What the controller jobs work on: desired states along the swing, their plans, and the
/// [`timed_plants`] started on the first and stepped once (the multirate integrator's
/// second period onwards is its steady state).
pub(super) struct ControlData {
    planner: Planner<ThreePlatform, DOF, ACTUATORS, PARAMETERS, R>,
    samples: Vec<State<DOF>>,
    plans: Vec<Plan<DOF, ACTUATORS, R>>,
    plants: Vec<(Integrator, ReferencePlant)>,
    /// (L at a sample, the desired q 1 ms earlier): forward kinematics' inputs.
    fk_inputs: Vec<([f64; ACTUATORS], [f64; DOF])>,
    /// The forward kinematics solver, with the default options.
    fk: ForwardKinematics<ThreePlatform, DOF, ACTUATORS, PARAMETERS>,
}

impl ControlData {
    /// The data at [`STATES`] samples of the swing.
    pub(super) fn new() -> Result<Self, CliError> {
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
        let plant_with = |(integrator, substeps)| {
            let mut config = ReferencePlant::default_config();
            config.integrator = integrator;
            config.substeps = substeps;
            let mut plant =
                Plant::with_config(config, &first.state.q, &first.state.qd, &first.forces)?;
            let torques = *plant.applied_torques();
            plant.step(&torques, 1e-3)?;
            Ok::<_, PlantError>((integrator, plant))
        };
        let plants = timed_plants()
            .into_iter()
            .map(plant_with)
            .collect::<Result<Vec<_>, _>>()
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
            plants,
            fk_inputs,
            fk,
        })
    }
}

/// What a control job times.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum ControlJob {
    /// A strategy's update from a stored plan.
    Update(Strategy),
    /// `Planner::plan` and a strategy's update.
    Cycle(Strategy),
    /// One plant step with an integrator.
    PlantStep(Integrator),
    /// Forward kinematics from the previous period's q.
    ForwardKinematics,
}

/// The controller updates, the control cycles (Planner::plan + update), forward kinematics
/// and the plant steps.
pub(super) fn jobs(data: &ControlData) -> Result<Vec<(ControlJob, Job<'_>)>, RolesError> {
    const DT: f64 = 1e-3;
    let Some((_, plant)) = data.plants.first() else {
        return Ok(Vec::new());
    };
    let measurement = *plant.measurement();
    let mut jobs: Vec<(ControlJob, Job<'_>)> = Vec::new();
    for strategy in Strategy::ALL {
        let fresh = || {
            HybridController::<DOF, ACTUATORS, R>::new(
                strategy,
                ControlConfig::default(),
                plant.drives(),
                &ThreePlatform::ROLES,
            )
        };
        let mut controller = fresh()?;
        jobs.push((
            ControlJob::Update(strategy),
            cycling(&data.plans, move |plan| {
                black_box(controller.update(plan, black_box(&measurement), DT));
            }),
        ));
        let mut controller = fresh()?;
        jobs.push((
            ControlJob::Cycle(strategy),
            cycling(&data.samples, move |s| {
                if let Ok(plan) = data.planner.plan(s) {
                    black_box(controller.update(&plan, black_box(&measurement), DT));
                }
            }),
        ));
    }
    // Forward kinematics from the previous period's q: the measured L at each sample of the
    // swing, solved from the desired q 1 ms earlier.
    let fk = &data.fk;
    jobs.push((
        ControlJob::ForwardKinematics,
        cycling(&data.fk_inputs, move |(measured, previous)| {
            let _ = black_box(fk.solve(measured, previous));
        }),
    ));
    for (integrator, plant) in &data.plants {
        let torques = *plant.applied_torques();
        jobs.push((
            ControlJob::PlantStep(*integrator),
            Box::new(move || {
                // Each step from the same state: a fresh copy (a memcpy) per step.
                let mut p = plant.clone();
                let _ = black_box(p.step(black_box(&torques), DT));
                black_box(&p);
            }),
        ));
    }
    Ok(jobs)
}

/// The control table's figures: controllers, the control cycle, forward kinematics, the
/// plant step and (unless quick) one experiment run and one identification.
#[derive(Debug, Clone)]
pub(super) struct Control {
    /// Each strategy's update, ns.
    pub(super) updates: Vec<(Strategy, f64)>,
    /// Each strategy's control cycle, ns.
    pub(super) cycles: Vec<(Strategy, f64)>,
    /// One plant step of each of [`timed_plants`], ns: (integrator, substeps, time).
    pub(super) plant_steps: Vec<(Integrator, usize, f64)>,
    /// The plants over the experiment (unless quick).
    pub(super) plant: Option<super::plant::PlantFigures>,
    /// Forward kinematics, ns.
    pub(super) forward_kinematics: f64,
    /// The strategy of the experiment run and its median time, s.
    pub(super) experiment: Option<(Strategy, f64)>,
    /// The identification's median time, s.
    pub(super) identification: Option<f64>,
    /// The gain synthesis's median time, s.
    pub(super) synthesis: Option<f64>,
}

impl Control {
    /// The control jobs' figures that `time` gives (ns, where timed), and unless `quick`
    /// the experiment run, the plants over the experiment and the identification, timed
    /// now.
    pub(super) fn new(
        time: impl Fn(ControlJob) -> Option<f64>,
        quick: bool,
    ) -> Result<Self, CliError> {
        let per = |f: fn(Strategy) -> ControlJob| -> Vec<(Strategy, f64)> {
            Strategy::ALL
                .iter()
                .filter_map(|s| time(f(*s)).map(|t| (*s, t)))
                .collect()
        };
        Ok(Self {
            updates: per(ControlJob::Update),
            cycles: per(ControlJob::Cycle),
            plant_steps: timed_plants()
                .into_iter()
                .map(|(i, n)| (i, n, time(ControlJob::PlantStep(i)).unwrap_or(f64::NAN)))
                .collect(),
            plant: if quick {
                None
            } else {
                Some(super::plant::figures()?)
            },
            forward_kinematics: time(ControlJob::ForwardKinematics).unwrap_or(f64::NAN),
            experiment: if quick { None } else { Some(experiment_run()?) },
            identification: if quick {
                None
            } else {
                Some(identification_run()?)
            },
            synthesis: if quick { None } else { Some(synthesis_run()?) },
        })
    }
}

/// Runs timed of the experiment; the figure is their median.
pub(super) const EXPERIMENT_RUNS: usize = 5;

/// One run of the paper's experiment (its gains, one strategy, t = −1…16 s, the default
/// plant): the median of [`EXPERIMENT_RUNS`]
/// timed runs, in s of the thread's CPU time ([`super::timer::CLOCK`]).
fn experiment_run() -> Result<(Strategy, f64), CliError> {
    let strategy = Strategy::ForcePositionHybrid;
    let mut seconds = [0.0; EXPERIMENT_RUNS];
    for s in &mut seconds {
        let start = thread_time();
        run_reference(
            strategy,
            Scenario::NOMINAL,
            ControlConfig::default(),
            &RunOptions {
                gains: GainRule::Paper,
                ..RunOptions::default()
            },
        )
        .map_err(|e| CliError::Message(e.to_string()))?;
        *s = thread_time().saturating_sub(start).as_secs_f64();
    }
    Ok((strategy, median(&mut seconds)))
}

/// Timed identifications; the figure is their median.
pub(super) const IDENTIFICATION_RUNS: usize = 3;

/// The identification of the reference robot's mismatch plant from 16 s of 1 kHz data:
/// the motion estimation from the sensors' record and the least-squares solves, as
/// [`identify_plant`](parakin_sim::identification::identify_plant) times them (the
/// excitation design and its simulated run are not counted); the median of
/// [`IDENTIFICATION_RUNS`], in s.
fn identification_run() -> Result<f64, CliError> {
    use parakin_sim::identification::{Options, identify_plant};
    let mut seconds = [0.0; IDENTIFICATION_RUNS];
    for s in &mut seconds {
        let identified = identify_plant::<ThreePlatform, DOF, ACTUATORS, PARAMETERS, R>(
            &Scenario::MISMATCH,
            &Options::default(),
        )
        .map_err(|e| CliError::Message(format!("identification: {e}")))?;
        *s = identified.identification_seconds;
    }
    Ok(median(&mut seconds))
}

/// Timed gain syntheses; the figure is their median.
pub(super) const SYNTHESIS_RUNS: usize = 3;

/// The reference robot's gains synthesised from its spec
/// ([`ControlConfig::synthesise`](parakin_runtime::ControlConfig::synthesise): every loop
/// of every drive placed on its sampled loop's margins, as `parakin tune`, `simulate` and
/// every synthesised run do once): the median of [`SYNTHESIS_RUNS`], in s of the thread's
/// CPU time.
fn synthesis_run() -> Result<f64, CliError> {
    use parakin_runtime::tuning::reflected_inertia;
    let drives = parakin_runtime::DriveSet::new(
        &ThreePlatform::DRIVES,
        &ThreePlatform::LIMITS,
        &[0.0; ACTUATORS],
    )
    .map_err(|e| CliError::Message(format!("drives: {e}")))?;
    let reflected = reflected_inertia::<ThreePlatform, DOF, ACTUATORS, PARAMETERS>(
        &ThreePlatform::HOME,
        &ThreePlatform::NOMINAL_PARAMETERS,
    );
    let mut seconds = [0.0; SYNTHESIS_RUNS];
    for s in &mut seconds {
        let start = thread_time();
        black_box(ControlConfig::default().synthesise(
            &drives,
            &ThreePlatform::ROLES,
            &reflected,
            1e-3,
        ));
        *s = thread_time().saturating_sub(start).as_secs_f64();
    }
    Ok(median(&mut seconds))
}
