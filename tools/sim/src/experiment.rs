//! The paper's Section 6 experiment in simulation: every strategy drives the plant along
//! the reference swing in two scenarios, and the internal force error of the force
//! drives and the drive error of all drives are measured against the plan.
//!
//! A run starts at t = −1 s exactly on the trajectory with the drives pre-loaded to the
//! desired force distribution; the metrics are taken over one cycle t ∈ [0, 16] s, so the
//! start transient stays out of them (it is reported separately). Errors are *true* plant
//! values against the plan: limb force (N) or joint torque (N·m) minus the desired force of
//! the distribution at the same instant.
//!
//! **The controllers' model.** The paper's five strategies plan with the spec's nominal
//! inertial parameters and feed forward the spec's drive model ([`ControllerModel::nominal`]);
//! [`Strategy::IdentifiedModel`] first identifies the plant of the same scenario from its
//! sensors ([`crate::identification::identified_model`]) and plans and feeds forward with
//! what was identified. Each strategy's errors are measured against the plan its own
//! controller follows.
//!
//! **Above the identification.** The plant run the experiment shares with the
//! identification — the [`Scenario`]s, the [`RunOptions`], the plant of a scenario and
//! the [`ControllerModel`] — is defined below both (`crate::scenario`, re-exported here),
//! as are the errors ([`ExperimentError`], which can carry an identification's); the
//! experiment runs the identification, never the reverse.

use crate::faults::{FaultInjector, Injected};
use crate::identification;
use crate::plant::Plant;
use crate::trajectory::Trajectory;
use parakin_kernel::{Mechanism, Role};
use parakin_runtime::distribution::linalg::Cholesky;
use parakin_runtime::{
    ControlConfig, Controller, GuardConfig, GuardCounts, PlanGuard, Planner, Strategy,
};

pub use crate::error::ExperimentError;
pub use crate::scenario::{
    ControllerModel, GainRule, MISMATCH_PAYLOAD_SHARE, RunOptions, Scenario, hybrid_controller,
    ideal_source_inertia, plant_parameters, scenario_plant,
};

/// Peak and RMS of the errors over the measured cycle.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Metrics {
    /// max over t ∈ [0, end] and the force drives of |F − F_des|.
    pub internal_force_error_peak: f64,
    /// RMS over t and the force drives.
    pub internal_force_error_rms: f64,
    /// max over t and all drives of |F − F_des| (N and N·m, as the paper).
    pub drive_error_peak: f64,
    /// RMS over t and all drives.
    pub drive_error_rms: f64,
    /// max over t of |P·e|, the least-squares floor of the drive error e
    /// ([`drive_error_floor`]): what no distribution of internal force can remove.
    pub drive_error_floor_peak: f64,
    /// RMS over t and all drives of P·e.
    pub drive_error_floor_rms: f64,
    /// Peak drive error during the start transient t ∈ [start, 0).
    pub start_transient_drive_error_peak: f64,
    /// Largest absolute network weight at the end (0 without networks).
    pub max_abs_weight: f64,
}

/// The drives' desired forces and force errors over one run, against time (every
/// `record_every` periods).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ForceSeries {
    /// Time, s.
    pub time: Vec<f64>,
    /// Desired forces of all drives.
    pub desired: Vec<Vec<f64>>,
    /// True minus desired force of all drives.
    pub error: Vec<Vec<f64>>,
}

/// Position tracking over the measured cycle: |q − q_d| per coordinate, in the
/// coordinate's unit (m or rad).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Tracking {
    /// max over t ∈ [0, end] of |q_i − q_d,i|.
    pub peak: Vec<f64>,
    /// RMS over t ∈ [0, end].
    pub rms: Vec<f64>,
}

/// Where and why a run stopped before its end.
#[derive(Debug, Clone, PartialEq)]
pub struct Divergence {
    /// Time of the failing period, s.
    pub t: f64,
    /// What failed (the plant's or the planner's error).
    pub reason: String,
}

/// P·e = J_r·(J_rᵀ·J_r)⁻¹·J_rᵀ·e at the configuration q: the least-squares floor of the
/// drive error e.
///
/// The true limb forces F deliver the generalised force the plant needs, J_rᵀ·F = τ, and
/// the plan's F_des the one the model predicts; so J_rᵀ·e = τ − τ_model is fixed by the
/// motion, and a controller can only add internal forces n (J_rᵀ·n = 0) to e. The smallest
/// error any distribution of internal force leaves is e's component in the range of J_r,
/// P·e (at each instant, in the Euclidean norm over the drives in their units). `None`
/// where J_rᵀ·J_r is not positive definite (a singular pose).
pub fn drive_error_floor<M, const N: usize, const A: usize, const P: usize>(
    q: &[f64; N],
    error: &[f64; A],
) -> Option<[f64; A]>
where
    M: Mechanism<N, A, P>,
{
    let mut jacobian = [[0.0; N]; A];
    M::actuator_jacobian(q, &mut jacobian);
    let mut columns = [[0.0; A]; N];
    for (r, row) in jacobian.iter().enumerate() {
        for (column, &v) in columns.iter_mut().zip(row) {
            if let Some(x) = column.get_mut(r) {
                *x = v;
            }
        }
    }
    let dot = |a: &[f64; A], b: &[f64; A]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
    let mut normal = [[0.0; N]; N];
    let mut rhs = [0.0; N];
    for ((ci, b), row) in columns.iter().zip(&mut rhs).zip(&mut normal) {
        *b = dot(ci, error);
        for (cj, entry) in columns.iter().zip(row) {
            *entry = dot(ci, cj);
        }
    }
    Cholesky::factor(normal).ok()?.solve_in_place(&mut rhs);
    let mut floor = [0.0; A];
    for (f, row) in floor.iter_mut().zip(&jacobian) {
        *f = row.iter().zip(&rhs).map(|(j, x)| j * x).sum();
    }
    Some(floor)
}

/// The outcome of one strategy in one scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct RunResult {
    /// Set when the run diverged: its metrics then cover only the periods before, and are
    /// not figures of the strategy.
    pub diverged: Option<Divergence>,
    /// Position tracking of every coordinate.
    pub tracking: Tracking,
    /// The strategy.
    pub strategy: Strategy,
    /// The scenario.
    pub scenario: Scenario,
    /// Metrics over the cycle.
    pub metrics: Metrics,
    /// Recorded time series.
    pub series: ForceSeries,
    /// The events the controller's and the planner's guards handled.
    pub guards: GuardCounts,
    /// The largest accepted change of a force reading against the plan's, in σ of its
    /// noise (how close the run came to the spike guard's bound).
    pub peak_innovation: f64,
    /// What the `faults` scenario injected (zero elsewhere).
    pub injected: Injected,
    /// Of those, what the guards handled in the period of the injection (counted by the
    /// guard of its kind).
    pub handled: Injected,
}

/// Runs `strategy` in `scenario` along `trajectory` for mechanism `M`: with the nominal
/// model, or for [`Strategy::IdentifiedModel`] with the model identified on the plant of
/// `scenario` (default identification options, `options`' sensor noise and gains).
pub fn run<M, const N: usize, const A: usize, const P: usize, const R: usize>(
    strategy: Strategy,
    scenario: Scenario,
    trajectory: &impl Trajectory<N>,
    control: ControlConfig,
    options: &RunOptions,
) -> Result<RunResult, ExperimentError>
where
    M: Mechanism<N, A, P>,
{
    let model = if strategy == Strategy::IdentifiedModel {
        let identification = identification::Options {
            noise: options.noise,
            gains: options.gains,
            ..identification::Options::default()
        };
        identification::identified_model::<M, N, A, P, R>(&scenario, &identification)
            .map_err(|e| ExperimentError::Identification(Box::new(e)))?
    } else {
        ControllerModel::nominal::<M, N>(&scenario)?
    };
    run_with_model::<M, N, A, P, R>(strategy, scenario, trajectory, control, options, &model)
}

/// Runs `strategy` in `scenario` along `trajectory` with the controllers' model `model`.
pub fn run_with_model<M, const N: usize, const A: usize, const P: usize, const R: usize>(
    strategy: Strategy,
    scenario: Scenario,
    trajectory: &impl Trajectory<N>,
    control: ControlConfig,
    options: &RunOptions,
    model: &ControllerModel<A, P>,
) -> Result<RunResult, ExperimentError>
where
    M: Mechanism<N, A, P>,
{
    let mut planner = Planner::<M, N, A, P, R>::new()?;
    planner.parameters = model.parameters;
    let control = ControlConfig {
        known_friction: model.known_friction && control.known_friction,
        ..control
    };
    let mut plan_guard = PlanGuard::<N, A, R>::default();
    let mut plan = planner.plan_guarded(&trajectory.sample(options.start), &mut plan_guard)?;
    let mut plant = scenario_plant::<M, N, A, P, R>(&scenario, options, &plan)?;
    let guards = guard_config::<M, N, A, P>(&plant);
    let mut controller = hybrid_controller::<M, N, A, P, R>(
        options.gains,
        strategy,
        control,
        &model.drives,
        &mut planner,
        &plan.state.q,
        options.dt,
    )?
    .with_guards(guards);
    if options.gains == GainRule::Synthesised {
        // The synthesis set the planner's W_u.
        plan = planner.plan_guarded(&trajectory.sample(options.start), &mut plan_guard)?;
    }
    let force_drives: Vec<usize> = M::ROLES
        .iter()
        .enumerate()
        .filter_map(|(i, role)| (*role == Role::Force).then_some(i))
        .collect();
    let mut faults = scenario.faults.then(|| {
        FaultInjector::new(
            &M::ROLES,
            &guards.force_sigma,
            plant.drives().limits(),
            options.dt,
        )
    });

    let mut measurement = *plant.measurement();
    let mut handled = Injected::default();
    let steps = ((options.end - options.start) / options.dt).round() as usize;
    let mut m = Metrics::default();
    let (mut internal_sq, mut internal_n, mut drive_sq, mut drive_n) = (0.0, 0usize, 0.0, 0usize);
    let mut floor_sq = 0.0;
    let mut tracking_sq = [0.0; N];
    let mut tracking = Tracking {
        peak: vec![0.0; N],
        rms: vec![0.0; N],
    };
    let mut tracked = 0usize;
    let mut series = ForceSeries::default();
    let mut diverged = None;
    for k in 0..steps {
        let mut request = plan;
        let mut injected = Injected::default();
        if let Some(f) = faults.as_mut() {
            injected = f.measurement(&mut measurement);
            injected.add(&f.plan(measurement.time, &mut request));
        }
        let before = controller.guard_counts();
        let torques = controller.update(&request, &measurement, options.dt);
        handled.add(&injected.handled(&before, &controller.guard_counts()));
        let t = options.start + (k + 1) as f64 * options.dt;
        measurement = match plant.step(&torques, options.dt) {
            Ok(m) => m,
            Err(e) => {
                diverged = Some(Divergence {
                    t,
                    reason: format!("plant: {e}"),
                });
                break;
            }
        };
        let desired = trajectory.sample(t);
        plan = match planner.plan_guarded(&desired, &mut plan_guard) {
            Ok(p) => p,
            Err(e) => {
                diverged = Some(Divergence {
                    t,
                    reason: format!("plan: {e}"),
                });
                break;
            }
        };
        let true_forces = plant.limb_forces();
        let mut error = *true_forces;
        for (e, desired) in error.iter_mut().zip(&plan.forces) {
            *e -= desired;
        }
        if t < -1e-12 {
            let peak = error.iter().fold(0.0f64, |a, e| a.max(e.abs()));
            m.start_transient_drive_error_peak = m.start_transient_drive_error_peak.max(peak);
        } else {
            for (i, e) in error.iter().enumerate() {
                m.drive_error_peak = m.drive_error_peak.max(e.abs());
                drive_sq += e * e;
                drive_n += 1;
                if force_drives.contains(&i) {
                    m.internal_force_error_peak = m.internal_force_error_peak.max(e.abs());
                    internal_sq += e * e;
                    internal_n += 1;
                }
            }
            if let Some(floor) = drive_error_floor::<M, N, A, P>(plant.q(), &error) {
                for f in floor {
                    m.drive_error_floor_peak = m.drive_error_floor_peak.max(f.abs());
                    floor_sq += f * f;
                }
            }
            let coordinates = plant.q().iter().zip(&desired.q);
            for ((peak, sq), (q, q_d)) in tracking
                .peak
                .iter_mut()
                .zip(&mut tracking_sq)
                .zip(coordinates)
            {
                let e = q - q_d;
                *peak = peak.max(e.abs());
                *sq += e * e;
            }
            tracked += 1;
        }
        if (k + 1) % options.record_every.max(1) == 0 {
            series.time.push(t);
            series.desired.push(plan.forces.to_vec());
            series.error.push(error.to_vec());
        }
    }
    for (rms, sq) in tracking.rms.iter_mut().zip(&tracking_sq) {
        *rms = (sq / tracked.max(1) as f64).sqrt();
    }
    m.internal_force_error_rms = (internal_sq / internal_n.max(1) as f64).sqrt();
    m.drive_error_rms = (drive_sq / drive_n.max(1) as f64).sqrt();
    m.drive_error_floor_rms = (floor_sq / drive_n.max(1) as f64).sqrt();
    m.max_abs_weight = controller.max_abs_weight();
    let mut guards = controller.guard_counts();
    guards.add(&plan_guard.counts());
    Ok(RunResult {
        diverged,
        tracking,
        strategy,
        scenario,
        metrics: m,
        series,
        guards,
        peak_innovation: controller.peak_innovation(),
        injected: faults.map(|f| f.injected()).unwrap_or_default(),
        handled,
    })
}

/// The controllers' guards for `plant`'s drives and sensors: the spike check on the force
/// readings scaled by their noise σ (force sensors, current estimates; off without noise),
/// none on the encoders (quantised, not noisy); the drives' limits.
pub fn guard_config<M, const N: usize, const A: usize, const P: usize>(
    plant: &Plant<M, N, A, P>,
) -> GuardConfig<A>
where
    M: Mechanism<N, A, P>,
{
    let sensors = plant.sensors();
    let mut guards = GuardConfig::for_drives(plant.drives());
    if sensors.noise {
        let sigmas = sensors
            .force_sensor_sigma
            .iter()
            .zip(&sensors.current_estimate_sigma);
        for ((bound, role), (force_sensor, current_estimate)) in
            guards.force_sigma.iter_mut().zip(&M::ROLES).zip(sigmas)
        {
            let sigma = match role {
                Role::Force => *force_sensor,
                Role::Position => *current_estimate,
            };
            // A noiseless reading has no scale for a bound: no check.
            *bound = if sigma > 0.0 { sigma } else { f64::INFINITY };
        }
    }
    guards
}

/// The reference robot's run: `run` with the three-platform kernels and the swing.
#[cfg(feature = "host")]
pub fn run_reference(
    strategy: Strategy,
    scenario: Scenario,
    control: ControlConfig,
    options: &RunOptions,
) -> Result<RunResult, ExperimentError> {
    use crate::trajectory::SwingTrajectory;
    use parakin_generated::three_platform::{ACTUATORS, DOF, PARAMETERS, ThreePlatform};
    run::<ThreePlatform, DOF, ACTUATORS, PARAMETERS, { ACTUATORS - DOF }>(
        strategy,
        scenario,
        &SwingTrajectory::default(),
        control,
        options,
    )
}
