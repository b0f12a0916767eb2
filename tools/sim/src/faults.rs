//! The `faults` scenario's injections, between the plant and the controller: a filter on
//! the measurement the controller reads and a hook on the plan (the request) it is given.
//! The plant itself, and the embeddable crates, know nothing of them.
//!
//! The schedule (times of the samples and periods, s; the swing's cycle is t ∈ [0, 16]):
//!
//! | t | injection | the guard that handles it |
//! |---|---|---|
//! | 1.0 | NaN on the encoder position of the first position drive | `non_finite_measurement` |
//! | 1.5 | NaN on the velocity of the second position drive | `non_finite_measurement` |
//! | 2.0 | NaN on the first force sensor | `non_finite_measurement` |
//! | 4.0 | +100 σ_s on the first force sensor | `spike` |
//! | 4.5 | −100 σ_s on the second force sensor | `spike` |
//! | 5.0 | +100 σ_c on the current estimate of the first position drive | `spike` |
//! | [7.0, 7.05) | 50 ms dropout of the first force sensor: its reading freezes | `stale_measurement` (50 samples) |
//! | 9.0 | a request of twice the force limit on the second force drive, for one period | `command_saturated` |
//!
//! **The dropout holds the last reading.** A force sensor read over a fieldbus (EtherCAT,
//! CANopen) that stops answering, or whose frames are lost, leaves the master's process
//! image as it was: the controller reads the last value again, period after period, and
//! only a working counter or a timeout says so — which an application may not check. A
//! NaN is what a driver that does check would report (the injection at t = 2.0); a zero
//! is what an analogue load cell with a cut supply gives, and a jump to it is a spike.

use parakin_kernel::Role;
use parakin_runtime::{GuardCounts, Measurement, Plan};

/// Times of the single-sample injections and the windows, s.
const NAN_POSITION: f64 = 1.0;
const NAN_VELOCITY: f64 = 1.5;
const NAN_FORCE: f64 = 2.0;
const SPIKE_FORCE_UP: f64 = 4.0;
const SPIKE_FORCE_DOWN: f64 = 4.5;
const SPIKE_CURRENT: f64 = 5.0;
const DROPOUT: (f64, f64) = (7.0, 7.05);
const OVER_LIMIT: f64 = 9.0;

/// What was injected, by kind (the counts the guards must match).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Injected {
    /// NaN readings.
    pub nan: u32,
    /// 100 σ spikes.
    pub spike: u32,
    /// Samples of the force-sensor dropout.
    pub dropout: u32,
    /// Periods of a request beyond a limit.
    pub over_limit: u32,
}

impl Injected {
    /// The injections after `before`.
    fn since(&self, before: &Injected) -> Injected {
        Injected {
            nan: self.nan - before.nan,
            spike: self.spike - before.spike,
            dropout: self.dropout - before.dropout,
            over_limit: self.over_limit - before.over_limit,
        }
    }

    /// The injections of a period that the guards handled in that period, from their
    /// counts before and after the controller's update: each kind up to the increase of
    /// its guard's count.
    pub fn handled(&self, before: &GuardCounts, after: &GuardCounts) -> Injected {
        let delta = |a: u32, b: u32| a.saturating_sub(b);
        Injected {
            nan: self.nan.min(delta(
                after.non_finite_measurement,
                before.non_finite_measurement,
            )),
            spike: self.spike.min(delta(after.spike, before.spike)),
            dropout: self
                .dropout
                .min(delta(after.stale_measurement, before.stale_measurement)),
            over_limit: self
                .over_limit
                .min(delta(after.command_saturated, before.command_saturated)),
        }
    }

    /// Adds `other`.
    pub fn add(&mut self, other: &Injected) {
        self.nan += other.nan;
        self.spike += other.spike;
        self.dropout += other.dropout;
        self.over_limit += other.over_limit;
    }
}

/// The injections of the `faults` scenario for a mechanism with roles `roles` and the
/// sensors' noise σ (force sensor on force drives, current estimate on position drives).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FaultInjector<const A: usize> {
    position_drives: [Option<usize>; 2],
    force_drives: [Option<usize>; 2],
    force_sigma: [f64; A],
    limits: [f64; A],
    dt: f64,
    /// The first force sensor's last reading before the dropout.
    held: f64,
    injected: Injected,
}

impl<const A: usize> FaultInjector<A> {
    /// Injections for drives with `roles`, reading noise σ `force_sigma`, force limits
    /// `limits`, control period `dt`. With fewer than two drives of a role, the
    /// injections on the missing ones are skipped.
    pub fn new(roles: &[Role; A], force_sigma: &[f64; A], limits: &[f64; A], dt: f64) -> Self {
        let drives = |role: Role| {
            roles
                .iter()
                .enumerate()
                .filter(move |(_, r)| **r == role)
                .map(|(i, _)| i)
        };
        let mut position = drives(Role::Position);
        let mut force = drives(Role::Force);
        Self {
            position_drives: [position.next(), position.next()],
            force_drives: [force.next(), force.next()],
            force_sigma: *force_sigma,
            limits: *limits,
            dt,
            held: f64::NAN,
            injected: Injected::default(),
        }
    }

    /// What has been injected so far.
    pub fn injected(&self) -> Injected {
        self.injected
    }

    fn at(&self, t: f64, event: f64) -> bool {
        (t - event).abs() < 0.5 * self.dt
    }

    fn within(&self, t: f64, (from, to): (f64, f64)) -> bool {
        t > from - 0.5 * self.dt && t < to - 0.5 * self.dt
    }

    /// The measurement filter: the faults of the sample taken at `m.time`; returns what it
    /// injected into this sample.
    pub fn measurement(&mut self, m: &mut Measurement<A>) -> Injected {
        let before = self.injected;
        let t = m.time;
        let [p0, p1] = self.position_drives;
        let [f0, f1] = self.force_drives;
        let (nan_position, nan_velocity, nan_force) = (
            self.at(t, NAN_POSITION),
            self.at(t, NAN_VELOCITY),
            self.at(t, NAN_FORCE),
        );
        let mut nan = |slot: Option<&mut f64>| {
            if let Some(v) = slot {
                *v = f64::NAN;
                self.injected.nan += 1;
            }
        };
        if nan_position {
            nan(p0.and_then(|i| m.position.get_mut(i)));
        }
        if nan_velocity {
            nan(p1.and_then(|i| m.velocity.get_mut(i)));
        }
        if nan_force {
            nan(f0.and_then(|i| m.force.get_mut(i)));
        }
        for (event, drive, sign) in [
            (SPIKE_FORCE_UP, f0, 1.0),
            (SPIKE_FORCE_DOWN, f1, -1.0),
            (SPIKE_CURRENT, p0, 1.0),
        ] {
            let slot = drive
                .filter(|_| self.at(t, event))
                .and_then(|i| Some((m.force.get_mut(i)?, self.force_sigma.get(i)?)));
            if let Some((force, sigma)) = slot {
                *force += sign * 100.0 * sigma;
                self.injected.spike += 1;
            }
        }
        if let Some(force) = f0.and_then(|i| m.force.get_mut(i)) {
            if self.within(t, DROPOUT) {
                *force = self.held;
                self.injected.dropout += 1;
            } else {
                self.held = *force;
            }
        }
        self.injected.since(&before)
    }

    /// The command hook: the request of the period starting at `t`; returns what it
    /// injected into it.
    pub fn plan<const N: usize, const R: usize>(
        &mut self,
        t: f64,
        plan: &mut Plan<N, A, R>,
    ) -> Injected {
        let before = self.injected;
        let [_, f1] = self.force_drives;
        let slot = f1
            .filter(|_| self.at(t, OVER_LIMIT))
            .and_then(|i| Some((plan.forces.get_mut(i)?, self.limits.get(i)?)));
        if let Some((force, limit)) = slot {
            *force = 2.0 * limit;
            self.injected.over_limit += 1;
        }
        self.injected.since(&before)
    }
}
