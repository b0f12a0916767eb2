//! Identification of the plant from its sensors: the inertial parameters (as their
//! identifiable combinations, the base parameters) and the rotor inertia, viscous and
//! Coulomb friction of every drive.
//!
//! The steps (the functions here, the rest in the submodules named):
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
//!    solve, with the spec's base parameters as a prior of their own size
//!    ([`Options::prior_relative`]): the maximum a posteriori estimate, which keeps what
//!    the data determine and leaves what they barely see at the spec's values;
//! 5. [`consistency`]: the split of the base parameters into the column values nearest the
//!    spec's, checked for physical consistency and projected where they are not;
//! 6. [`prediction_error`]: the prediction error of the identified model on a second
//!    trajectory.
//!
//! [`model`] runs the steps end to end and builds the controllers' model from them
//! ([`identify_plant`], [`identified_model`]); [`report`] is one identification as
//! `parakin identify` reports it.
//!
//! **Correlated rows.** The rows are taken every `row_step` (10 ms), much closer than the
//! low-pass's independent samples (1/(2·f_c) apart), so the residual's noise is correlated
//! between neighbouring rows; the standard deviations are inflated by
//! √(1/(2·f_c·row_step)) to count the independent samples only.
//!
//! The plant's true parameters and state are never read here except by [`truth`], which
//! the report uses for its `truth_error` and nothing else.

pub mod consistency;
pub mod excitation;
pub mod model;
pub mod regression;
pub mod report;
pub mod signal;

pub use crate::error::IdentificationError;

use crate::dense::{self, Matrix};
use crate::error::ExperimentError;
use crate::plant::{Plant, PlantError};
use crate::scenario::{RunOptions, Scenario, scenario_plant};
use crate::trajectory::{State, Trajectory};
pub use excitation::{Excitation, ExcitationOptions, FourierTrajectory};
pub use model::{PlantIdentification, identified_model, identify_plant};
use parakin_kernel::{Mechanism, Role};
use parakin_runtime::{
    ControlConfig, Controller, DriveModel, DriveSet, HybridController, Measurement, Planner,
    Strategy,
};
pub use regression::{ColumnLayout, Fit};
use signal::{LowPass, Series};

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
    /// Least cut-off f_c of the low-pass, Hz (see [`cutoff`]).
    pub cutoff: f64,
    /// Largest cut-off, Hz.
    pub max_cutoff: f64,
    /// Fraction of the commands' variance (below `max_cutoff`) the band of the low-pass
    /// holds before its margin (see [`cutoff`]).
    pub band_fraction: f64,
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
    /// Instants at which any drive's motor turns slower than this (rad/s) are left out
    /// (0, the default: keep every instant). The Coulomb column is the low-passed tanh of
    /// the sampled velocity ([`Motion::coulomb`]), so a reversal needs no special care; an
    /// absolute threshold, 3 rad/s before, left out 95 % of the instants of a geared
    /// machine (its motors turn slowly through the gear, and any one of them reversing
    /// excluded the instant), and the reference robot's figures are the same without it.
    pub reversal_velocity: f64,
    /// ρ of the spec's values as the identification's prior: each base parameter's
    /// standard deviation a priori as a fraction of its spec value (1: the spec knows each
    /// to its own size; 0: no prior, the plain least squares). See `with_prior_rows`.
    pub prior_relative: f64,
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
            max_cutoff: 50.0,
            band_fraction: 0.99,
            edge: 0.5,
            row_step: 0.01,
            noise: true,
            seed: 7,
            coulomb_velocity: 0.1,
            layout_states: 64,
            reversal_velocity: 0.0,
            prior_relative: 1.0,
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
    Ok(crate::scenario::plant_parameters::<M, N, A, P>(scenario)?)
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
    .map_err(ExperimentError::Roles)?
    .with_ideal_source_inertia(&crate::scenario::ideal_source_inertia::<M, N, A, P>(
        &plan.state.q,
        &M::NOMINAL_PARAMETERS,
    )?);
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
    /// The cut-off of the low-pass the signals went through, Hz ([`cutoff`]).
    pub cutoff: f64,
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

/// The drivetrain deflection x − L of every drive at every sample, from the limb force F
/// the sensors imply (0 for an ideal source, which reports L itself).
///
/// A force sensor reads F. A current estimate reads f = τm/K_f, which is F plus the motor's
/// own torque (J_m·θ̈m + B_m·θ̇m + τ_c)/K_f (the plant's motor equation); that torque is
/// taken out with the spec's drive values (the prior: the term is divided by the stiffness,
/// so its error barely moves q) and the motor motion from central differences of the
/// encoder. The current estimate holds the command of the period that ends at the sample,
/// the next one that of the period that starts there: F at the sample, where the command
/// steps, uses their mean. With the series damping d, F = k·δ + d·δ̇, so to first order in
/// d/k
///
/// ```text
///     δ = (F − (d/k)·Ḟ)/k,
/// ```
///
/// Ḟ by central differences too. Without the motor's torque and the damping, a limit cycle
/// of the closed loop (tens of hertz, the motor accelerating hard) puts a deflection error
/// into q that the rows then read as inertia.
fn deflections<M: Mechanism<N, A, P>, const N: usize, const A: usize, const P: usize>(
    record: &Record<A>,
    drives: &DriveSet<A>,
    coulomb_velocity: f64,
) -> Vec<[f64; A]> {
    let m = &record.measurements;
    let dt = record.dt;
    let at = |k: usize| m.get(k.min(m.len().saturating_sub(1)));
    let force = |k: usize| -> [f64; A] {
        let (Some(this), Some(before), Some(after)) = (at(k), at(k.saturating_sub(1)), at(k + 1))
        else {
            return [0.0; A];
        };
        let next = at(k + 1).map_or(this.force, |m| m.force);
        core::array::from_fn(|i| {
            let value = |v: &[f64; A]| v.get(i).copied().unwrap_or(0.0);
            let Some(model) = drives.model(i) else {
                return 0.0;
            };
            if M::ROLES.get(i) != Some(&Role::Position) {
                return value(&this.force);
            }
            let r = model.output_per_motor_radian;
            let velocity = (value(&after.position) - value(&before.position)) / (2.0 * dt * r);
            let acceleration = (value(&after.position) - 2.0 * value(&this.position)
                + value(&before.position))
                / (dt * dt * r);
            let own = [
                acceleration,
                velocity,
                DriveModel::friction_regressor(velocity, 0.0, coulomb_velocity)[2],
            ]
            .iter()
            .zip(model.friction_parameters())
            .map(|(a, b)| a * b)
            .sum::<f64>();
            0.5 * (value(&this.force) + value(&next)) - own / model.torque_per_force
        })
    };
    let forces: Vec<[f64; A]> = (0..m.len()).map(force).collect();
    (0..m.len())
        .map(|k| {
            let f = |j: usize| {
                forces
                    .get(j.min(forces.len().saturating_sub(1)))
                    .copied()
                    .unwrap_or([0.0; A])
            };
            let (this, before, after) = (f(k), f(k.saturating_sub(1)), f(k + 1));
            let span = dt * ((k + 1).min(m.len() - 1) - k.saturating_sub(1)).max(1) as f64;
            core::array::from_fn(|i| {
                let Some(model) = drives.model(i) else {
                    return 0.0;
                };
                let value = |v: &[f64; A]| v.get(i).copied().unwrap_or(0.0);
                let (k_s, d) = (model.drive.stiffness, model.drive.damping);
                let rate = (value(&after) - value(&before)) / span;
                (value(&this) - d / k_s * rate) / k_s
            })
        })
        .collect()
}

/// The cut-off of the low-pass for `record`: twice the frequency f_b below which
/// `band_fraction` of the motor commands' variance up to `max_cutoff` lies (the largest
/// over the drives, each drive's variance its own), within [`cutoff`, `max_cutoff`]
/// (`Options`).
///
/// Along a smooth excitation f_b is that of its harmonics (below 1 Hz) and the least
/// cut-off holds. Under a closed loop that rings or chatters (a limit cycle of tens of
/// hertz, saturated commands) the motion has content far above the excitation's, and the
/// rows are nonlinear in it (q̇² in c, tanh in the Coulomb column): a low-pass below that
/// content leaves the low-passed rows inconsistent with the low-passed forces, and the
/// residual and the parameters err by far more than the noise. The band then follows the
/// data.
pub fn cutoff<const A: usize>(
    record: &Record<A>,
    options: &Options,
) -> Result<f64, IdentificationError> {
    let n = record.torques.len();
    let widest = LowPass::new(record.first, record.dt, n, options.max_cutoff)?;
    let series = widest.project(
        &channels(record.torques.iter().copied()),
        -0.5,
        "the torque commands (one per measurement)",
    )?;
    let mut band = 0usize;
    for s in &series {
        let power: Vec<f64> = s.harmonic_power().collect();
        let total: f64 = power.iter().sum();
        if !(total > 0.0) {
            continue;
        }
        let mut sum = 0.0;
        let needed = power
            .iter()
            .position(|p| {
                sum += p;
                sum >= options.band_fraction * total
            })
            .map_or(power.len(), |m| m + 1);
        band = band.max(needed);
    }
    let f_band = band as f64 / widest.window;
    Ok((2.0 * f_band).clamp(options.cutoff, options.max_cutoff.max(options.cutoff)))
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
    let deflections = deflections::<M, N, A, P>(record, drives, options.coulomb_velocity);
    let mut q = *guess;
    let mut coordinates: Vec<[f64; N]> = Vec::with_capacity(n);
    for (m, deflection) in record.measurements.iter().zip(&deflections) {
        let mut lengths = [0.0; A];
        for ((l, x), d) in lengths.iter_mut().zip(&m.position).zip(deflection) {
            *l = x - d;
        }
        q = signal::configuration::<M, N, A, P>(&lengths, &q)?;
        coordinates.push(q);
    }
    let r = drives.output_per_motor_radian();
    let motor_velocity = |m: &Measurement<A>| {
        let mut v = [0.0; A];
        for ((v, x), r) in v.iter_mut().zip(&m.velocity).zip(r) {
            *v = x / r;
        }
        v
    };
    let cutoff = cutoff(record, options)?;
    let low_pass = LowPass::new(record.first, record.dt, n, cutoff)?;
    let measurements = record.measurements.iter();
    let q_series = low_pass.project(
        &channels(coordinates.into_iter()),
        0.0,
        "the configurations",
    )?;
    let x_series = low_pass.project(
        &channels(measurements.clone().map(|m| m.position)),
        0.0,
        "the drive positions",
    )?;
    // A force sensor reads the limb force at the sample; a current estimate τm/K_f reads
    // the command held over the period that ends there, so it sits half a period earlier.
    let mut f_series = Vec::with_capacity(A);
    for (i, channel) in channels(measurements.clone().map(|m| m.force))
        .into_iter()
        .enumerate()
    {
        let offset = match M::ROLES.get(i) {
            Some(Role::Position) if drives.model(i).is_some() => -0.5,
            _ => 0.0,
        };
        f_series.extend(low_pass.project(&[channel], offset, "the forces")?);
    }
    // The command of the period ending at sample k is held over (t_k − dt, t_k]; the
    // encoder velocity is the mean over the same period.
    let u_series = low_pass.project(
        &channels(record.torques.iter().copied()),
        -0.5,
        "the torque commands (one per measurement)",
    )?;
    let coulomb = measurements
        .map(|m| regression::coulomb_column(&motor_velocity(m), options.coulomb_velocity));
    let c_series = low_pass.project(&channels(coulomb), -0.5, "the Coulomb columns")?;
    let mut motion = Motion {
        cutoff,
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
        let xs: [[f64; 3]; A] = evaluate(&low_pass, &x_series, t);
        let reversing = xs.iter().zip(r).enumerate().any(|(i, (x, r))| {
            drives.model(i).is_some() && (x[1] / r).abs() < options.reversal_velocity
        });
        if reversing {
            t += options.row_step;
            continue;
        }
        let qs: [[f64; 3]; N] = evaluate(&low_pass, &q_series, t);
        motion.states.push(State {
            q: qs.map(|q| q[0]),
            qd: qs.map(|q| q[1]),
            qdd: qs.map(|q| q[2]),
        });
        let mut velocity = [0.0; A];
        let mut acceleration = [0.0; A];
        let motor = velocity.iter_mut().zip(&mut acceleration);
        for ((v, a), (x, r)) in motor.zip(xs.iter().zip(r)) {
            *v = x[1] / r;
            *a = x[2] / r;
        }
        motion.motor_velocity.push(velocity);
        motion.motor_acceleration.push(acceleration);
        let value = |series: &[Series]| evaluate::<A>(&low_pass, series, t).map(|x| x[0]);
        motion.force.push(value(&f_series));
        motion.torque.push(value(&u_series));
        motion.coulomb.push(value(&c_series));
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

/// C channels of the low-pass from samples of C values each: channel c holds value c of
/// every sample.
fn channels<const C: usize>(samples: impl ExactSizeIterator<Item = [f64; C]>) -> Vec<Vec<f64>> {
    let mut out = vec![Vec::with_capacity(samples.len()); C];
    for sample in samples {
        for (channel, x) in out.iter_mut().zip(sample) {
            channel.push(x);
        }
    }
    out
}

/// [`LowPass::evaluate`] of each of C channels' series at `t` (zero past the series).
fn evaluate<const C: usize>(low_pass: &LowPass, series: &[Series], t: f64) -> [[f64; 3]; C] {
    let mut out = [[0.0; 3]; C];
    for (out, series) in out.iter_mut().zip(series) {
        *out = low_pass.evaluate(series, t);
    }
    out
}

/// One instant of a [`Motion`].
struct Instant<'a, const N: usize, const A: usize> {
    state: &'a State<N>,
    motor_velocity: &'a [f64; A],
    motor_acceleration: &'a [f64; A],
    force: &'a [f64; A],
    torque: &'a [f64; A],
    coulomb: &'a [f64; A],
}

impl<const N: usize, const A: usize> Motion<N, A> {
    /// Its instants in order, or an error if a series is not as long as `times`.
    fn instants(&self) -> Result<impl Iterator<Item = Instant<'_, N, A>>, IdentificationError> {
        let expected = self.times.len();
        for (what, found) in [
            ("the motion's states", self.states.len()),
            ("the motion's motor velocities", self.motor_velocity.len()),
            (
                "the motion's motor accelerations",
                self.motor_acceleration.len(),
            ),
            ("the motion's forces", self.force.len()),
            ("the motion's torques", self.torque.len()),
            ("the motion's Coulomb columns", self.coulomb.len()),
        ] {
            if found != expected {
                return Err(IdentificationError::Length {
                    what,
                    expected,
                    found,
                });
            }
        }
        let motor = self.motor_velocity.iter().zip(&self.motor_acceleration);
        let measured = self.force.iter().zip(&self.torque).zip(&self.coulomb);
        Ok(self.states.iter().zip(motor).zip(measured).map(
            |((state, (motor_velocity, motor_acceleration)), ((force, torque), coulomb))| Instant {
                state,
                motor_velocity,
                motor_acceleration,
                force,
                torque,
                coulomb,
            },
        ))
    }
}

/// The joint-space rows of one instant (N, all columns of the layout) and J_r there.
type InstantRows<const N: usize, const A: usize> = (Vec<Vec<f64>>, [[f64; N]; A]);

/// The joint-space rows of one instant and J_r there.
fn instant<M: Mechanism<N, A, P>, const N: usize, const A: usize, const P: usize>(
    at: &Instant<'_, N, A>,
    layout: &ColumnLayout,
    drives: &DriveSet<A>,
) -> Result<InstantRows<N, A>, IdentificationError> {
    let s = at.state;
    let rows = regression::joint_rows::<M, N, A, P>(
        s,
        at.motor_velocity,
        at.motor_acceleration,
        at.coulomb,
        drives,
        layout,
    )?;
    let mut jacobian = [[0.0; N]; A];
    M::actuator_jacobian(&s.q, &mut jacobian);
    Ok((rows, jacobian))
}

/// J_rᵀ·f over the actuators i that `include` accepts: Σ_i J_r,i·f_i, each coordinate
/// summed in actuator order from −0.0 as [`Iterator::sum`] does.
fn transposed_times<const N: usize, const A: usize>(
    jacobian: &[[f64; N]; A],
    force: &[f64; A],
    include: impl Fn(usize) -> bool,
) -> [f64; N] {
    let mut out = [-0.0; N];
    for (i, (row, f)) in jacobian.iter().zip(force).enumerate() {
        if include(i) {
            for (out, j) in out.iter_mut().zip(row) {
                *out += j * f;
            }
        }
    }
    out
}

/// The joint-space problem over `motion`: all columns of the layout (rows N per instant)
/// and the right-hand side J_rᵀ·f.
fn joint_problem<M: Mechanism<N, A, P>, const N: usize, const A: usize, const P: usize>(
    motion: &Motion<N, A>,
    layout: &ColumnLayout,
    drives: &DriveSet<A>,
) -> Result<(Vec<Vec<f64>>, Vec<f64>), IdentificationError> {
    let mut w = Vec::with_capacity(motion.times.len() * N);
    let mut b = Vec::with_capacity(motion.times.len() * N);
    for k in motion.instants()? {
        let (rows, jacobian) = instant::<M, N, A, P>(&k, layout, drives)?;
        w.extend(rows);
        b.extend(transposed_times(&jacobian, k.force, |_| true));
    }
    Ok((w, b))
}

/// The motor-equation problem of force drive `i`: rows φ_i, right-hand side τm − K_f·f.
fn motor_problem<const N: usize, const A: usize>(
    motion: &Motion<N, A>,
    i: usize,
    drives: &DriveSet<A>,
) -> Result<(Vec<Vec<f64>>, Vec<f64>), IdentificationError> {
    let outside = IdentificationError::Index {
        what: "the layout's force drive",
        index: i,
        len: A,
    };
    let kf = *drives
        .torque_per_force()
        .get(i)
        .ok_or_else(|| outside.clone())?;
    let mut rows = Vec::with_capacity(motion.times.len());
    let mut b = Vec::with_capacity(motion.times.len());
    for k in motion.instants()? {
        let at = |v: &[f64; A]| v.get(i).copied().ok_or_else(|| outside.clone());
        rows.push(vec![
            at(k.motor_acceleration)?,
            at(k.motor_velocity)?,
            at(k.coulomb)?,
        ]);
        b.push(at(k.torque)? - kf * at(k.force)?);
    }
    Ok((rows, b))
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
    /// The information of the base parameters, W_bᵀ·W_b of the weighted base regressor
    /// (base × base, row-major): how much a change δβ costs the fit, δβᵀ·(W_bᵀ·W_b)·δβ.
    pub information: Vec<Vec<f64>>,
}

/// The matrix of `rows` (all columns of a problem) restricted to `columns`, row r weighted
/// by the r-th of `weights`.
fn matrix(
    rows: &[Vec<f64>],
    columns: &[usize],
    weights: impl IntoIterator<Item = f64>,
) -> Result<Matrix, IdentificationError> {
    // w is rows × columns: r < rows.len(), c < columns.len().
    let mut w = Matrix::zeros(rows.len(), columns.len());
    let mut weights = weights.into_iter();
    for (r, row) in rows.iter().enumerate() {
        let weight = weights.next().ok_or(IdentificationError::Length {
            what: "the row weights",
            expected: rows.len(),
            found: r,
        })?;
        for (c, &column) in columns.iter().enumerate() {
            w[(r, c)] = regression::value(row, column, "a column of a regressor row")? * weight;
        }
    }
    Ok(w)
}

/// The weighted rows `weighted`·β ≈ `b` with one row per base parameter appended,
/// √ν/s_b·β_b = √ν/s_b·β₀,b: the spec's values β₀ = `prior` as a Gaussian prior of standard
/// deviation s_b = ρ·max(|β₀,b|, f) (ρ = `relative`, f = `regression::relative_floor` of
/// β₀), the data's information divided by the rows' variance inflation ν.
///
/// The estimate is then the maximum a posteriori one, argmin ‖W·β − y‖²/ν + Σ_b
/// ((β_b − β₀,b)/s_b)²: a parameter the data determine to much better than s_b keeps the
/// data's value, one they barely see (the first moments of a slender leg along its axis,
/// σ ≈ 10× the value on the hexapod) stays near the spec's, which a body can have, where
/// the plain least squares left it at noise that no body can have and the projection onto
/// the consistent set then had to move the well-determined ones too. ρ = 0: no prior.
fn with_prior_rows(
    weighted: &Matrix,
    b: &[f64],
    prior: &[f64],
    relative: f64,
    inflation: f64,
) -> Result<(Matrix, Vec<f64>), IdentificationError> {
    let (m, n) = (weighted.nrows(), weighted.ncols());
    if !(relative > 0.0) {
        return Ok((weighted.clone(), b.to_vec()));
    }
    if prior.len() != n {
        return Err(IdentificationError::Length {
            what: "the prior base parameters",
            expected: n,
            found: prior.len(),
        });
    }
    let floor = regression::relative_floor(prior);
    let mut rows = weighted.as_row_major().to_vec();
    let mut rhs = b.to_vec();
    for (c, &value) in prior.iter().enumerate() {
        let sigma = relative * value.abs().max(floor);
        let weight = inflation.max(1.0).sqrt() / sigma;
        rows.extend((0..n).map(|k| if k == c { weight } else { 0.0 }));
        rhs.push(weight * value);
    }
    let augmented = Matrix::from_row_major(m + n, n, rows).ok_or(IdentificationError::Length {
        what: "the rows with the prior's",
        expected: (m + n) * n,
        found: weighted.as_row_major().len() + n * n,
    })?;
    Ok((augmented, rhs))
}

/// Solves the identification over `motion` (see the module doc), with the spec's base
/// parameters `prior` as the prior of [`Options::prior_relative`].
pub fn identify<M: Mechanism<N, A, P>, const N: usize, const A: usize, const P: usize>(
    motion: &Motion<N, A>,
    layout: &ColumnLayout,
    drives: &DriveSet<A>,
    prior: &[f64],
    options: &Options,
) -> Result<Identified, IdentificationError> {
    let inflation = (1.0 / (2.0 * motion.cutoff * options.row_step)).max(1.0);
    let (w, b) = joint_problem::<M, N, A, P>(motion, layout, drives)?;
    let unweighted = || std::iter::repeat(1.0);
    let first = regression::solve(&matrix(&w, &layout.base, unweighted())?, &b, inflation)?;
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
    // Row r is of coordinate r mod N.
    let row_weights = || weights.iter().copied().cycle();
    let weighted_b: Vec<f64> = b.iter().zip(row_weights()).map(|(v, w)| v * w).collect();
    let weighted = matrix(&w, &layout.base, row_weights())?;
    let (with_prior, with_prior_b) = with_prior_rows(
        &weighted,
        &weighted_b,
        prior,
        options.prior_relative,
        inflation,
    )?;
    let mut base = regression::solve(&with_prior, &with_prior_b, inflation)?;
    // The data's own conditioning, which the prior's rows would hide.
    base.condition_number = regression::condition_number(&weighted)?;
    let gram = dense::gram(&weighted).map_err(IdentificationError::Solver)?;
    let information = (0..gram.nrows())
        .map(|r| (0..gram.ncols()).map(|c| gram[(r, c)]).collect())
        .collect();
    let mut force_drive_friction = Vec::new();
    for &i in &layout.force_drives {
        let (rows, rhs) = motor_problem(motion, i, drives)?;
        let fit = regression::solve(&matrix(&rows, &[0, 1, 2], unweighted())?, &rhs, inflation)?;
        force_drive_friction.push((i, fit));
    }
    Ok(Identified {
        base,
        force_drive_friction,
        weights,
        information,
    })
}

/// A full π (and joint-space drive columns) consistent with the identified base
/// parameters: the dependent columns at `prior` (the spec's values), the base columns
/// β̂ − K·θ_prior,dependent. Y·π̂ + friction = W_base·β̂ at every motion.
pub fn full_parameters(
    layout: &ColumnLayout,
    identified: &Identified,
    prior: &[f64],
) -> Result<Vec<f64>, IdentificationError> {
    let values = &identified.base.values;
    if values.len() != layout.base.len() {
        return Err(IdentificationError::Length {
            what: "the identified base parameters (one per base column)",
            expected: layout.base.len(),
            found: values.len(),
        });
    }
    let mut theta = prior.to_vec();
    for (b, (&column, value)) in layout.base.iter().zip(values).enumerate() {
        let absorbed = layout.absorbed(b, prior)?;
        let len = theta.len();
        *theta.get_mut(column).ok_or(IdentificationError::Index {
            what: "the layout's base column in the prior values",
            index: column,
            len,
        })? = value - absorbed;
    }
    Ok(theta)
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
) -> Result<Vec<Option<[f64; A]>>, IdentificationError> {
    let is_position = |i: usize| M::ROLES.get(i) == Some(&Role::Position);
    let positions = (0..A).filter(|&i| is_position(i)).count();
    if positions != N {
        return Err(IdentificationError::Length {
            what: "the position drives (J_nr is square)",
            expected: N,
            found: positions,
        });
    }
    motion
        .instants()?
        .map(|k| {
            let (rows, jacobian) = instant::<M, N, A, P>(&k, layout, drives)?;
            let redundant = transposed_times(&jacobian, k.force, |i| !is_position(i));
            let rhs: Vec<f64> = rows
                .iter()
                .zip(&redundant)
                .map(|(row, redundant)| {
                    row.iter().zip(theta).map(|(w, t)| w * t).sum::<f64>() - redundant
                })
                .collect();
            // J_nrᵀ, N × N: column c the row of J_r of the c-th position drive.
            let mut jnr_t = Matrix::zeros(N, N);
            let position_rows = jacobian.iter().enumerate().filter(|&(i, _)| is_position(i));
            for (c, (_, row)) in position_rows.enumerate() {
                for (r, &x) in row.iter().enumerate() {
                    jnr_t[(r, c)] = x;
                }
            }
            let Some(forces) =
                dense::lu_solve(&jnr_t, &rhs).map_err(IdentificationError::Solver)?
            else {
                return Ok(None);
            };
            let mut out = *k.force;
            let position_drives = out.iter_mut().enumerate().filter(|&(i, _)| is_position(i));
            for ((_, out), force) in position_drives.zip(forces.iter()) {
                *out = *force;
            }
            Ok(Some(out))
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
) -> Result<PredictionError, IdentificationError> {
    let rms = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len().max(1) as f64).sqrt();
    let (w, b) = joint_problem::<M, N, A, P>(motion, layout, drives)?;
    let error: Vec<f64> = w
        .iter()
        .zip(&b)
        .map(|(row, v)| v - row.iter().zip(theta).map(|(a, t)| a * t).sum::<f64>())
        .collect();
    let mut torque_error = Vec::new();
    let mut torque = Vec::new();
    for (&i, values) in layout.force_drives.iter().zip(force_drive) {
        let (rows, rhs) = motor_problem(motion, i, drives)?;
        for (row, v) in rows.iter().zip(&rhs) {
            torque_error.push(v - row.iter().zip(values).map(|(a, t)| a * t).sum::<f64>());
        }
        // motor_problem checked i < A.
        torque.extend(motion.torque.iter().filter_map(|t| t.get(i)));
    }
    Ok(PredictionError {
        joint_rms: rms(&error),
        joint_relative: rms(&error) / rms(&b),
        force_drive_torque_rms: rms(&torque_error),
        force_drive_torque_relative: rms(&torque_error) / rms(&torque),
    })
}
