//! Identification of the plant from its sensors: the inertial parameters (as their
//! identifiable combinations, the base parameters) and the rotor inertia, viscous and
//! Coulomb friction of every drive.
//!
//! The steps, each in its own module:
//!
//! 1. [`excitation`]: a periodic finite Fourier trajectory inside the ranges whose
//!    coefficients minimise the condition number of the stacked base regressor;
//! 2. [`record`]: the excitation runs on the plant under the force–position hybrid
//!    controller, and only what its sensors report (the [`Measurement`]: encoder drive
//!    positions, force sensors, motor-current estimates, with their noise) and the
//!    controller's own commands are kept;
//! 3. [`estimate_motion`] ([`signal`]): q from the drive positions by Gauss–Newton on L(q),
//!    then q, q̇, q̈, the motor velocities and accelerations, the forces and the commands
//!    through one zero-phase Fourier low-pass with exact derivatives;
//! 4. [`identify`] ([`regression`]): the stacked least-squares problem solved with faer (QR
//!    with column pivoting for the base parameters and the estimate, the thin SVD for the
//!    standard deviations), weighted per coordinate by the residual of a first, unweighted
//!    solve;
//! 5. [`validate`]: the prediction error of the identified model on a second trajectory.
//!
//! **Correlated rows.** The rows are taken every `row_step` (10 ms), much closer than the
//! low-pass's independent samples (1/(2·f_c) apart), so the residual's noise is correlated
//! between neighbouring rows; the standard deviations are inflated by
//! √(1/(2·f_c·row_step)) to count the independent samples only.
//!
//! The plant's true parameters and state are never read here except by [`truth`], which
//! the report uses for its `truth_error` and nothing else.

pub mod excitation;
pub mod model;
pub mod regression;
pub mod report;
pub mod signal;

use crate::experiment::{ExperimentError, RunOptions, Scenario, scenario_plant};
use crate::plant::{Plant, PlantError};
use crate::trajectory::{State, Trajectory};
pub use excitation::{Excitation, ExcitationOptions, FourierTrajectory};
use faer::Mat;
pub use model::{PlantIdentification, identified_model, identify_plant};
use parakin_kernel::{Mechanism, Role};
use parakin_runtime::{
    ControlConfig, Controller, DriveModel, DriveSet, HybridController, Measurement, Planner,
    Strategy,
};
pub use regression::{ColumnLayout, Fit};
use signal::LowPass;

/// Why an identification failed.
#[derive(Debug, Clone, PartialEq)]
pub enum IdentificationError {
    /// The excitation search failed.
    Excitation {
        /// What went wrong.
        reason: &'static str,
    },
    /// The regressor has too few independent columns or rows.
    Rank {
        /// The rank found.
        rank: usize,
    },
    /// A faer decomposition failed.
    Solver(String),
    /// The measured signals could not be turned into a motion.
    Signal {
        /// What went wrong.
        reason: &'static str,
    },
    /// The closed-loop run failed.
    Experiment(ExperimentError),
}

impl std::fmt::Display for IdentificationError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            IdentificationError::Excitation { reason } => write!(f, "excitation: {reason}"),
            IdentificationError::Rank { rank } => {
                write!(f, "the regressor has rank {rank}, too low to solve")
            }
            IdentificationError::Solver(e) => write!(f, "faer: {e}"),
            IdentificationError::Signal { reason } => write!(f, "signals: {reason}"),
            IdentificationError::Experiment(e) => write!(f, "run: {e}"),
        }
    }
}

impl std::error::Error for IdentificationError {}

impl<E: Into<ExperimentError>> From<E> for IdentificationError {
    fn from(e: E) -> Self {
        IdentificationError::Experiment(e.into())
    }
}

/// Everything an identification run is set up with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// The excitation search.
    pub excitation: ExcitationOptions,
    /// Control period and sampling interval, s (1 ms).
    pub dt: f64,
    /// RK4 substeps of the plant per period.
    pub substeps: usize,
    /// Start of the run, s (−1: one second on the trajectory before the data).
    pub start: f64,
    /// Length of the recorded data from t = 0, s (16).
    pub duration: f64,
    /// Cut-off f_c of the low-pass, Hz.
    pub cutoff: f64,
    /// Time left out at either end of the window, s.
    pub edge: f64,
    /// Interval between regression rows, s.
    pub row_step: f64,
    /// Sensor noise and encoder quantisation (off: exact sensors).
    pub noise: bool,
    /// Seed of the sensor noise.
    pub seed: u64,
    /// Smoothing velocity of the Coulomb friction in the model, rad/s (the plant's).
    pub coulomb_velocity: f64,
    /// Random states for the base parameters.
    pub layout_states: usize,
    /// Instants at which any drive's motor turns slower than this (rad/s) are left out:
    /// around a velocity reversal the low-passed Coulomb torque is not tanh of the
    /// low-passed velocity (0: keep every instant).
    pub reversal_velocity: f64,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            excitation: ExcitationOptions::default(),
            dt: 1e-3,
            substeps: 10,
            start: -1.0,
            duration: 16.0,
            cutoff: 4.0,
            edge: 0.5,
            row_step: 0.01,
            noise: true,
            seed: 7,
            coulomb_velocity: 0.1,
            layout_states: 64,
            reversal_velocity: 3.0,
        }
    }
}

/// What was recorded of one run: sample k at `first + k·dt`.
#[derive(Debug, Clone, PartialEq)]
pub struct Record<const A: usize> {
    /// Time of the first sample, s.
    pub first: f64,
    /// Sampling interval, s.
    pub dt: f64,
    /// The measurements.
    pub measurements: Vec<Measurement<A>>,
    /// The motor torque commands held over the period that ends at each sample, after the
    /// drives' saturation (what the controller knows it sent).
    pub torques: Vec<[f64; A]>,
}

/// The plant's own values, for the report's truth error only.
#[derive(Debug, Clone, PartialEq)]
pub struct Truth<const A: usize, const P: usize> {
    /// π_plant.
    pub parameters: [f64; P],
    /// The plant's drives.
    pub drives: DriveSet<A>,
}

/// The plant of `scenario`: π_plant as `experiment::run` builds it.
fn plant_parameters<M: Mechanism<N, A, P>, const N: usize, const A: usize, const P: usize>(
    scenario: &Scenario,
) -> Result<[f64; P], IdentificationError> {
    Ok(crate::experiment::plant_parameters::<M, N, A, P>(scenario)?)
}

/// The plant's values in `scenario` (for the report only).
pub fn truth<M: Mechanism<N, A, P>, const N: usize, const A: usize, const P: usize>(
    scenario: &Scenario,
) -> Result<Truth<A, P>, IdentificationError> {
    let config = Plant::<M, N, A, P>::default_config();
    Ok(Truth {
        parameters: plant_parameters::<M, N, A, P>(scenario)?,
        drives: DriveSet::<A>::of::<M, N, P>()
            .and_then(|d| d.with_drives(&config.drives))
            .map_err(PlantError::from)?,
    })
}

/// Runs `trajectory` on the plant of `scenario` under the force–position hybrid
/// controller from `options.start`, and records the samples of t ∈ (0, duration].
pub fn record<M, const N: usize, const A: usize, const P: usize, const R: usize>(
    trajectory: &impl Trajectory<N>,
    scenario: &Scenario,
    options: &Options,
) -> Result<Record<A>, IdentificationError>
where
    M: Mechanism<N, A, P>,
{
    let planner = Planner::<M, N, A, P, R>::new()?;
    let mut plan = planner.plan(&trajectory.sample(options.start))?;
    let run = RunOptions {
        dt: options.dt,
        substeps: options.substeps,
        start: options.start,
        end: options.duration,
        noise: options.noise,
        seed: options.seed,
        ..RunOptions::default()
    };
    let mut plant = scenario_plant::<M, N, A, P, R>(scenario, &run, &plan)?;
    let control = ControlConfig {
        known_friction: scenario.known_friction,
        ..ControlConfig::default()
    };
    // The controller's drive model is the spec's (what it knows), not the plant's.
    let drives = DriveSet::<A>::of::<M, N, P>().map_err(PlantError::from)?;
    let mut controller = HybridController::<N, A, R>::new(
        Strategy::ForcePositionHybrid,
        control,
        &drives,
        &M::ROLES,
    )
    .with_ideal_source_inertia(&crate::experiment::ideal_source_inertia::<M, N, A, P>(
        &plan.state.q,
        &M::NOMINAL_PARAMETERS,
    ));
    let mut measurement = *plant.measurement();
    let steps = ((options.duration - options.start) / options.dt).round() as usize;
    let mut out = Record {
        first: options.dt,
        dt: options.dt,
        measurements: Vec::new(),
        torques: Vec::new(),
    };
    for k in 0..steps {
        let torques = drives.saturate(&controller.update(&plan, &measurement, options.dt));
        measurement = plant.step(&torques, options.dt)?;
        let t = options.start + (k + 1) as f64 * options.dt;
        plan = planner.plan(&trajectory.sample(t))?;
        if t > 0.5 * options.dt {
            out.measurements.push(measurement);
            out.torques.push(torques);
        }
    }
    Ok(out)
}

/// The estimated motion and signals at the regression instants.
#[derive(Debug, Clone, PartialEq)]
pub struct Motion<const N: usize, const A: usize> {
    /// The instants, s.
    pub times: Vec<f64>,
    /// q, q̇, q̈.
    pub states: Vec<State<N>>,
    /// Motor velocities θ̇m, rad/s.
    pub motor_velocity: Vec<[f64; A]>,
    /// Motor accelerations θ̈m, rad/s².
    pub motor_acceleration: Vec<[f64; A]>,
    /// Measured forces (force sensor or current estimate), low-passed.
    pub force: Vec<[f64; A]>,
    /// Motor torque commands, low-passed.
    pub torque: Vec<[f64; A]>,
    /// The Coulomb column of every drive: tanh(θ̇m/v_c) of the encoder-derived motor
    /// velocity at every sample, low-passed like the torques. The friction torque steps at
    /// each reversal, and the low-passed torque and current signals carry that step smeared
    /// over ≈ 1/(2·f_c); tanh of the low-passed velocity would not (it stays a step), and
    /// the Coulomb friction would come out 5–20 % low. Filtering the column as the signals
    /// it explains are keeps the regression consistent.
    pub coulomb: Vec<[f64; A]>,
}

/// The motion from a record (see the module doc of [`signal`]); `guess` starts the first
/// Gauss–Newton solve (the desired configuration at the first sample — only a starting
/// point).
pub fn estimate_motion<M: Mechanism<N, A, P>, const N: usize, const A: usize, const P: usize>(
    record: &Record<A>,
    drives: &DriveSet<A>,
    guess: &[f64; N],
    options: &Options,
) -> Result<Motion<N, A>, IdentificationError> {
    let n = record.measurements.len();
    let stiffness: [f64; A] =
        core::array::from_fn(|i| drives.model(i).map_or(f64::INFINITY, |m| m.drive.stiffness));
    let mut q = *guess;
    let mut coordinates: Vec<Vec<f64>> = vec![Vec::with_capacity(n); N];
    for m in &record.measurements {
        let lengths: [f64; A] = core::array::from_fn(|i| m.position[i] - m.force[i] / stiffness[i]);
        q = signal::configuration::<M, N, A, P>(&lengths, &q)?;
        for j in 0..N {
            coordinates[j].push(q[j]);
        }
    }
    let channel = |f: &dyn Fn(usize) -> Vec<f64>| -> Vec<Vec<f64>> { (0..A).map(f).collect() };
    let positions = channel(&|i| record.measurements.iter().map(|m| m.position[i]).collect());
    let forces = channel(&|i| record.measurements.iter().map(|m| m.force[i]).collect());
    let torques = channel(&|i| record.torques.iter().map(|t| t[i]).collect());
    let r = drives.output_per_motor_radian();
    let coulomb_samples = channel(&|i| {
        record
            .measurements
            .iter()
            .map(|m| {
                let motor_velocity = m.velocity[i] / r[i];
                DriveModel::friction_regressor(motor_velocity, 0.0, options.coulomb_velocity)[2]
            })
            .collect()
    });
    let low_pass = LowPass::new(record.first, record.dt, n, options.cutoff)?;
    let q_series = low_pass.project(&coordinates, 0.0);
    let x_series = low_pass.project(&positions, 0.0);
    let f_series = low_pass.project(&forces, 0.0);
    // The command of the period ending at sample k is held over (t_k − dt, t_k]; the
    // encoder velocity is the mean over the same period.
    let u_series = low_pass.project(&torques, -0.5);
    let c_series = low_pass.project(&coulomb_samples, -0.5);
    let mut motion = Motion {
        times: Vec::new(),
        states: Vec::new(),
        motor_velocity: Vec::new(),
        motor_acceleration: Vec::new(),
        force: Vec::new(),
        torque: Vec::new(),
        coulomb: Vec::new(),
    };
    let end = record.first + (n as f64 - 1.0) * record.dt - options.edge;
    let mut t = record.first + options.edge;
    while t <= end {
        let xs: Vec<[f64; 3]> = x_series.iter().map(|s| low_pass.evaluate(s, t)).collect();
        let reversing = (0..A).any(|i| {
            drives.model(i).is_some() && (xs[i][1] / r[i]).abs() < options.reversal_velocity
        });
        if reversing {
            t += options.row_step;
            continue;
        }
        let qs: Vec<[f64; 3]> = q_series.iter().map(|s| low_pass.evaluate(s, t)).collect();
        motion.states.push(State {
            q: core::array::from_fn(|j| qs[j][0]),
            qd: core::array::from_fn(|j| qs[j][1]),
            qdd: core::array::from_fn(|j| qs[j][2]),
        });
        let xs: Vec<[f64; 3]> = x_series.iter().map(|s| low_pass.evaluate(s, t)).collect();
        motion
            .motor_velocity
            .push(core::array::from_fn(|i| xs[i][1] / r[i]));
        motion
            .motor_acceleration
            .push(core::array::from_fn(|i| xs[i][2] / r[i]));
        motion.force.push(core::array::from_fn(|i| {
            low_pass.evaluate(&f_series[i], t)[0]
        }));
        motion.torque.push(core::array::from_fn(|i| {
            low_pass.evaluate(&u_series[i], t)[0]
        }));
        motion.coulomb.push(core::array::from_fn(|i| {
            low_pass.evaluate(&c_series[i], t)[0]
        }));
        motion.times.push(t);
        t += options.row_step;
    }
    if motion.times.is_empty() {
        return Err(IdentificationError::Signal {
            reason: "no regression instant inside the window",
        });
    }
    Ok(motion)
}

/// The joint-space rows of `motion`'s instant `k` and J_r there.
fn instant<M: Mechanism<N, A, P>, const N: usize, const A: usize, const P: usize>(
    motion: &Motion<N, A>,
    k: usize,
    layout: &ColumnLayout,
    drives: &DriveSet<A>,
) -> (Vec<Vec<f64>>, [[f64; N]; A]) {
    let s = &motion.states[k];
    let rows = regression::joint_rows::<M, N, A, P>(
        s,
        &motion.motor_velocity[k],
        &motion.motor_acceleration[k],
        &motion.coulomb[k],
        drives,
        layout,
    );
    let mut jacobian = [[0.0; N]; A];
    M::actuator_jacobian(&s.q, &mut jacobian);
    (rows, jacobian)
}

/// The joint-space problem over `motion`: all columns of the layout (rows N per instant)
/// and the right-hand side J_rᵀ·f.
fn joint_problem<M: Mechanism<N, A, P>, const N: usize, const A: usize, const P: usize>(
    motion: &Motion<N, A>,
    layout: &ColumnLayout,
    drives: &DriveSet<A>,
) -> (Vec<Vec<f64>>, Vec<f64>) {
    let mut w = Vec::with_capacity(motion.times.len() * N);
    let mut b = Vec::with_capacity(motion.times.len() * N);
    for k in 0..motion.times.len() {
        let (rows, jacobian) = instant::<M, N, A, P>(motion, k, layout, drives);
        w.extend(rows);
        for r in 0..N {
            b.push((0..A).map(|i| jacobian[i][r] * motion.force[k][i]).sum());
        }
    }
    (w, b)
}

/// The motor-equation problem of force drive `i`: rows φ_i, right-hand side τm − K_f·f.
fn motor_problem<const N: usize, const A: usize>(
    motion: &Motion<N, A>,
    i: usize,
    drives: &DriveSet<A>,
) -> (Vec<Vec<f64>>, Vec<f64>) {
    let kf = drives.torque_per_force()[i];
    let rows = (0..motion.times.len())
        .map(|k| {
            vec![
                motion.motor_acceleration[k][i],
                motion.motor_velocity[k][i],
                motion.coulomb[k][i],
            ]
        })
        .collect();
    let b = (0..motion.times.len())
        .map(|k| motion.torque[k][i] - kf * motion.force[k][i])
        .collect();
    (rows, b)
}

/// The identified model.
#[derive(Debug, Clone, PartialEq)]
pub struct Identified {
    /// The joint-space fit: the base parameters, in the layout's base order.
    pub base: Fit,
    /// Per force drive (actuator index), the fit of (J_m, B_m, F_c).
    pub force_drive_friction: Vec<(usize, Fit)>,
    /// The weight of the rows of each coordinate (1/σ of the first solve's residual).
    pub weights: Vec<f64>,
}

fn matrix(rows: &[Vec<f64>], columns: &[usize], weights: &dyn Fn(usize) -> f64) -> Mat<f64> {
    Mat::from_fn(rows.len(), columns.len(), |r, c| {
        rows[r][columns[c]] * weights(r)
    })
}

/// Solves the identification over `motion` (see the module doc).
pub fn identify<M: Mechanism<N, A, P>, const N: usize, const A: usize, const P: usize>(
    motion: &Motion<N, A>,
    layout: &ColumnLayout,
    drives: &DriveSet<A>,
    options: &Options,
) -> Result<Identified, IdentificationError> {
    let inflation = (1.0 / (2.0 * options.cutoff * options.row_step)).max(1.0);
    let (w, b) = joint_problem::<M, N, A, P>(motion, layout, drives);
    let first = regression::solve(matrix(&w, &layout.base, &|_| 1.0).as_ref(), &b, inflation)?;
    let weights: Vec<f64> = (0..N)
        .map(|j| {
            let (sum, count) = first
                .residual
                .iter()
                .skip(j)
                .step_by(N)
                .fold((0.0, 0usize), |(s, c), r| (s + r * r, c + 1));
            let sigma = (sum / count.max(1) as f64).sqrt();
            if sigma > 0.0 { 1.0 / sigma } else { 1.0 }
        })
        .collect();
    let weighted_b: Vec<f64> = b
        .iter()
        .enumerate()
        .map(|(r, v)| v * weights[r % N])
        .collect();
    let base = regression::solve(
        matrix(&w, &layout.base, &|r| weights[r % N]).as_ref(),
        &weighted_b,
        inflation,
    )?;
    let mut force_drive_friction = Vec::new();
    for &i in &layout.force_drives {
        let (rows, rhs) = motor_problem(motion, i, drives);
        let fit = regression::solve(
            matrix(&rows, &[0, 1, 2], &|_| 1.0).as_ref(),
            &rhs,
            inflation,
        )?;
        force_drive_friction.push((i, fit));
    }
    Ok(Identified {
        base,
        force_drive_friction,
        weights,
    })
}

/// A full π (and joint-space drive columns) consistent with the identified base
/// parameters: the dependent columns at `prior` (the spec's values), the base columns
/// β̂ − K·θ_prior,dependent. Y·π̂ + friction = W_base·β̂ at every motion.
pub fn full_parameters(layout: &ColumnLayout, identified: &Identified, prior: &[f64]) -> Vec<f64> {
    let mut theta = prior.to_vec();
    for (b, &column) in layout.base.iter().enumerate() {
        theta[column] = identified.base.values[b]
            - layout
                .dependent
                .iter()
                .enumerate()
                .map(|(d, &dep)| layout.combination[b][d] * prior[dep])
                .sum::<f64>();
    }
    theta
}

/// The columns' values of a model: π, then (J_m, B_m, F_c) of each friction drive.
pub fn column_values<const A: usize, const P: usize>(
    layout: &ColumnLayout,
    parameters: &[f64; P],
    drives: &DriveSet<A>,
) -> Vec<f64> {
    let mut theta = parameters.to_vec();
    for &i in &layout.friction_drives {
        theta.extend(
            drives
                .model(i)
                .map_or([0.0; 3], |m| m.friction_parameters()),
        );
    }
    theta
}

/// The forces of every drive a model predicts along `motion`: the force drives' as
/// measured, and the position drives' as their current estimates should read them,
///
/// ```text
///     f̂_nr = J_nrᵀ⁻¹·(W·θ − J_Rᵀ·f_R),
/// ```
///
/// W the joint-space rows (Y, then the position drives' own motor columns, which the
/// current estimate includes), θ the model's column values, J_nr and J_R the rows of J_r of
/// the position and force drives. `None` at an instant where J_nr is singular.
pub fn predicted_drive_forces<
    M: Mechanism<N, A, P>,
    const N: usize,
    const A: usize,
    const P: usize,
>(
    motion: &Motion<N, A>,
    layout: &ColumnLayout,
    drives: &DriveSet<A>,
    theta: &[f64],
) -> Vec<Option<[f64; A]>> {
    let position: Vec<usize> = (0..A).filter(|&i| M::ROLES[i] == Role::Position).collect();
    (0..motion.times.len())
        .map(|k| {
            let (rows, jacobian) = instant::<M, N, A, P>(motion, k, layout, drives);
            let measured = motion.force[k];
            let rhs = nalgebra::DVector::from_fn(N, |r, _| {
                let model: f64 = rows[r].iter().zip(theta).map(|(w, t)| w * t).sum();
                let redundant: f64 = (0..A)
                    .filter(|i| !position.contains(i))
                    .map(|i| jacobian[i][r] * measured[i])
                    .sum();
                model - redundant
            });
            let jnr_t =
                nalgebra::DMatrix::from_fn(N, position.len(), |r, c| jacobian[position[c]][r]);
            let forces = jnr_t.lu().solve(&rhs)?;
            let mut out = measured;
            for (c, &i) in position.iter().enumerate() {
                out[i] = forces[c];
            }
            Some(out)
        })
        .collect()
}

/// Prediction errors of a model on a motion.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PredictionError {
    /// RMS of J_rᵀ·f − (Y·π + drive terms) over instants and coordinates (N and N·m).
    pub joint_rms: f64,
    /// That RMS over the RMS of J_rᵀ·f.
    pub joint_relative: f64,
    /// RMS of the motor torque of the force drives, τm − (K_f·f + φ·θ), N·m.
    pub force_drive_torque_rms: f64,
    /// That RMS over the RMS of τm.
    pub force_drive_torque_relative: f64,
}

/// The prediction error of the model with column values `theta` (all columns of the
/// layout) and force-drive values `force_drive` ((J_m, B_m, F_c) per force drive) on
/// `motion`.
pub fn prediction_error<M: Mechanism<N, A, P>, const N: usize, const A: usize, const P: usize>(
    motion: &Motion<N, A>,
    layout: &ColumnLayout,
    drives: &DriveSet<A>,
    theta: &[f64],
    force_drive: &[[f64; 3]],
) -> PredictionError {
    let rms = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len().max(1) as f64).sqrt();
    let (w, b) = joint_problem::<M, N, A, P>(motion, layout, drives);
    let error: Vec<f64> = w
        .iter()
        .zip(&b)
        .map(|(row, v)| v - row.iter().zip(theta).map(|(a, t)| a * t).sum::<f64>())
        .collect();
    let mut torque_error = Vec::new();
    let mut torque = Vec::new();
    for (&i, values) in layout.force_drives.iter().zip(force_drive) {
        let (rows, rhs) = motor_problem(motion, i, drives);
        for (row, v) in rows.iter().zip(&rhs) {
            torque_error.push(v - row.iter().zip(values).map(|(a, t)| a * t).sum::<f64>());
        }
        torque.extend((0..motion.times.len()).map(|k| motion.torque[k][i]));
    }
    PredictionError {
        joint_rms: rms(&error),
        joint_relative: rms(&error) / rms(&b),
        force_drive_torque_rms: rms(&torque_error),
        force_drive_torque_relative: rms(&torque_error) / rms(&torque),
    }
}
