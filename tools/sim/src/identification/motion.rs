//! Step 3 of the identification: the motion from a record ([`estimate_motion`] →
//! [`EstimatedMotion`]): q from the drive positions by Gauss–Newton on L(q), then q, q̇,
//! q̈, the motor velocities and accelerations, the forces and the commands through one
//! zero-phase Fourier low-pass ([`super::signal`]) of the [`cutoff`] the data need.

use super::options::Options;
use super::recording::Record;
use super::regression;
use super::signal::{self, FourierSeries, LowPass};
use crate::error::IdentificationError;
use crate::trajectory::State;
use parakin_kernel::{Mechanism, Role};
use parakin_runtime::{DriveModel, DriveSet, Measurement};

/// The estimated motion and signals at the regression instants.
#[derive(Debug, Clone, PartialEq)]
pub struct EstimatedMotion<const N: usize, const A: usize> {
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
) -> Result<EstimatedMotion<N, A>, IdentificationError> {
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
    let mut motion = EstimatedMotion {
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
        let value = |series: &[FourierSeries]| evaluate::<A>(&low_pass, series, t).map(|x| x[0]);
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
fn evaluate<const C: usize>(low_pass: &LowPass, series: &[FourierSeries], t: f64) -> [[f64; 3]; C] {
    let mut out = [[0.0; 3]; C];
    for (out, series) in out.iter_mut().zip(series) {
        *out = low_pass.evaluate(series, t);
    }
    out
}

/// One instant of an [`EstimatedMotion`].
pub(super) struct Instant<'a, const N: usize, const A: usize> {
    pub(super) state: &'a State<N>,
    pub(super) motor_velocity: &'a [f64; A],
    pub(super) motor_acceleration: &'a [f64; A],
    pub(super) force: &'a [f64; A],
    pub(super) torque: &'a [f64; A],
    pub(super) coulomb: &'a [f64; A],
}

impl<const N: usize, const A: usize> EstimatedMotion<N, A> {
    /// Its instants in order, or an error if a series is not as long as `times`.
    pub(super) fn instants(
        &self,
    ) -> Result<impl Iterator<Item = Instant<'_, N, A>>, IdentificationError> {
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
