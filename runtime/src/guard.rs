//! Runtime guards: what the controllers, the planner and forward kinematics do when the
//! machine misbehaves — a NaN or spiking sensor, a dropout, a pose near a singularity, a
//! request beyond a drive's limits, a diverging network — and the counts of those events.
//!
//! Every guard is `no_std`, allocation-free and never panics. The defaults never act in
//! the paper's nominal and mismatch runs (the counts are zero there; the sim's tests check
//! it), so the guarded controllers compute bit-identically what the unguarded ones did.
//!
//! * **Measurements** ([`MeasurementScreen`]): a channel (position, velocity or force of a
//!   drive) that is NaN or infinite is rejected (`non_finite_measurement`); so is a sample
//!   whose change since the channel's last accepted one departs from the plan's change over
//!   the same interval by more than `spike_sigmas`·σ of the channel's noise (`spike`) —
//!   a spike, or a dropout to zero of a loaded force sensor. A drive with a rejected channel
//!   holds the feedback part of its command at its last safe value (its loops' integrators
//!   and networks are frozen), while the plan's feed-forward goes on; the coordination holds
//!   its correction. After `spike_hold_periods` rejected samples in a row, a finite reading
//!   is accepted again: the screen cannot tell a lasting real step from a fault for ever.
//! * **Limits**: each force set-point is saturated at the drive's force limit and each motor
//!   torque at its torque limit (`command_saturated`); a non-finite command is replaced by
//!   the drive's last safe one (`non_finite_command`). Every integrator has anti-windup
//!   (`integrator_clamped`): the position and velocity PI integrals and the force PID's
//!   output are not advanced in a period whose command saturated, and are clamped so that
//!   their own contribution never exceeds what the drive can deliver; the coordination's
//!   Δτ_R stays within its bound.
//! * **Networks**: a network whose weights become non-finite or exceed `weight_bound`, or
//!   whose error (exponential mean square, `divergence_error`) grows beyond the bound, is
//!   frozen with its weights clamped, and the strategy falls back to the fixed gains for
//!   good (`network_fallback`, once per network).
//! * **Plans** ([`crate::PlanGuard`]): a plan whose J_nr or J_r has its smallest singular
//!   value under the guard's threshold is refused (`singular_plan`); the last safe plan is
//!   held, brought to rest.
//! * **Forward kinematics** ([`crate::FkGuard`]): a non-finite or jumping measurement, a
//!   singular or unsolvable pose keep the last safe q (`non_finite_measurement`, `spike`,
//!   `singular_pose`, `fk_rejected`).

use crate::drive::DriveSet;
use crate::measurement::Measurement;
use parakin_kernel::math;

/// The counts of the events the guards handled, by kind. Each count saturates at
/// `u32::MAX`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash)]
pub struct GuardCounts {
    /// Measurement channels rejected for being NaN or infinite.
    pub non_finite_measurement: u32,
    /// Measurement channels rejected for an implausible jump (spikes).
    pub spike: u32,
    /// Noisy channels rejected for repeating their previous reading exactly: a frozen
    /// (stale) sensor, as a dropout on a fieldbus gives.
    pub stale_measurement: u32,
    /// Plans refused near a singularity (the last safe plan held).
    pub singular_plan: u32,
    /// Forward-kinematics solutions refused near a singularity (the last safe q held).
    pub singular_pose: u32,
    /// Forward-kinematics solutions refused as inconsistent or not converged.
    pub fk_rejected: u32,
    /// Force set-points or motor torques saturated at a drive's limit.
    pub command_saturated: u32,
    /// Commands that came out non-finite and were replaced by the last safe one.
    pub non_finite_command: u32,
    /// Integrator updates held or clamped (anti-windup).
    pub integrator_clamped: u32,
    /// Networks that diverged and were replaced by the fixed gains.
    pub network_fallback: u32,
    /// Watchdog trips: a drive's tracking error or saturation persisted, and the
    /// controller fell back to its safe law ([`crate::control`]).
    pub watchdog: u32,
}

impl GuardCounts {
    /// No events.
    pub const ZERO: GuardCounts = GuardCounts {
        non_finite_measurement: 0,
        spike: 0,
        stale_measurement: 0,
        singular_plan: 0,
        singular_pose: 0,
        fk_rejected: 0,
        command_saturated: 0,
        non_finite_command: 0,
        integrator_clamped: 0,
        network_fallback: 0,
        watchdog: 0,
    };

    /// The event names, in the order of [`GuardCounts::entries`].
    pub const NAMES: [&'static str; 11] = [
        "non_finite_measurement",
        "spike",
        "stale_measurement",
        "singular_plan",
        "singular_pose",
        "fk_rejected",
        "command_saturated",
        "non_finite_command",
        "integrator_clamped",
        "network_fallback",
        "watchdog",
    ];

    /// (name, count) of every event.
    pub fn entries(&self) -> [(&'static str, u32); 11] {
        let values = [
            self.non_finite_measurement,
            self.spike,
            self.stale_measurement,
            self.singular_plan,
            self.singular_pose,
            self.fk_rejected,
            self.command_saturated,
            self.non_finite_command,
            self.integrator_clamped,
            self.network_fallback,
            self.watchdog,
        ];
        let mut out = [("", 0); 11];
        for (o, (name, value)) in out.iter_mut().zip(Self::NAMES.iter().zip(values)) {
            *o = (name, value);
        }
        out
    }

    /// The sum of all counts.
    pub fn total(&self) -> u64 {
        self.entries().iter().map(|(_, c)| u64::from(*c)).sum()
    }

    /// Adds `other`'s counts (saturating).
    pub fn add(&mut self, other: &GuardCounts) {
        let fields = [
            (
                &mut self.non_finite_measurement,
                other.non_finite_measurement,
            ),
            (&mut self.spike, other.spike),
            (&mut self.stale_measurement, other.stale_measurement),
            (&mut self.singular_plan, other.singular_plan),
            (&mut self.singular_pose, other.singular_pose),
            (&mut self.fk_rejected, other.fk_rejected),
            (&mut self.command_saturated, other.command_saturated),
            (&mut self.non_finite_command, other.non_finite_command),
            (&mut self.integrator_clamped, other.integrator_clamped),
            (&mut self.network_fallback, other.network_fallback),
            (&mut self.watchdog, other.watchdog),
        ];
        for (mine, theirs) in fields {
            *mine = mine.saturating_add(theirs);
        }
    }
}

/// Increments a count, saturating.
#[inline]
pub(crate) fn bump(count: &mut u32) {
    *count = count.saturating_add(1);
}

/// The settings of a controller's guards, per drive where the drives differ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GuardConfig<const A: usize> {
    /// σ of each drive's encoder position noise (m or rad); infinite: no spike check.
    pub position_sigma: [f64; A],
    /// σ of each drive's velocity noise (m/s or rad/s); infinite: no spike check.
    pub velocity_sigma: [f64; A],
    /// σ of each drive's force reading (force sensor or current estimate, N or N·m);
    /// infinite: no spike check.
    pub force_sigma: [f64; A],
    /// k: a sample whose change since the channel's last accepted sample departs from the
    /// plan's change (the innovation) by more than k·σ_eff is a spike, σ_eff the larger of
    /// σ and the channel's recent innovation scale (typ. 25).
    pub spike_sigmas: f64,
    /// Samples of a channel accepted unchecked at the start while the innovation scale is
    /// learnt (typ. 500: a start transient is not a fault).
    pub spike_warm_up: u32,
    /// Rejected samples in a row after which a finite reading is accepted again (typ. 200,
    /// 0.2 s at 1 kHz).
    pub spike_hold_periods: u32,
    /// |F_set| ≤ this per drive (N or N·m): the spec's limits by default.
    pub force_limit: [f64; A],
    /// |τm| ≤ this per drive (N·m): K_f·limit by default.
    pub torque_limit: [f64; A],
    /// |w| ≤ this for every network weight (typ. 20; the initial ones are ≤ 0.5).
    pub weight_bound: f64,
    /// The networks' error, as the square root of its exponential mean square over about
    /// 100 periods, beyond which a network counts as diverging (N or N·m, typ. 200).
    pub divergence_error: f64,
    /// The watchdog's tracking bound, as a factor on each position drive's saturating
    /// error (the position error whose proportional path alone asks for the drive's whole
    /// torque, r·τ_max/(K_pv·K_pp); typ. 5; infinite: no tracking check).
    pub watchdog_tracking: f64,
    /// Periods in a row a drive's tracking error stays beyond its bound, or its command
    /// saturated, before the watchdog trips (typ. 20).
    pub watchdog_periods: u32,
}

impl<const A: usize> GuardConfig<A> {
    /// The defaults for `drives`: their force and torque limits, no spike check (the
    /// controller does not know the sensors' noise: set the σ's to enable it), k = 25,
    /// weights bounded by 20, divergence at an error of 200.
    pub fn for_drives(drives: &DriveSet<A>) -> Self {
        Self {
            position_sigma: [f64::INFINITY; A],
            velocity_sigma: [f64::INFINITY; A],
            force_sigma: [f64::INFINITY; A],
            spike_sigmas: 25.0,
            spike_warm_up: 500,
            spike_hold_periods: 200,
            force_limit: *drives.limits(),
            torque_limit: drives.torque_limits(),
            weight_bound: 20.0,
            divergence_error: 200.0,
            watchdog_tracking: 5.0,
            watchdog_periods: 20,
        }
    }
}

/// Which measurement channels a [`MeasurementScreen`] accepted this period, per drive.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Screened<const A: usize> {
    /// Whether every channel of drive i was accepted.
    pub valid: [bool; A],
}

impl<const A: usize> Screened<A> {
    /// Whether every drive's channels were accepted.
    pub fn all_valid(&self) -> bool {
        self.valid.iter().all(|v| *v)
    }
}

/// The reference a channel's change is compared with: the plan's value of that channel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChannelReference<const A: usize> {
    /// The planned drive positions.
    pub position: [f64; A],
    /// The planned rates.
    pub velocity: [f64; A],
    /// The planned forces.
    pub force: [f64; A],
}

/// The weight of the newest innovation in a channel's innovation scale (≈ 100 periods).
const SCALE_RATE: f64 = 0.01;

/// The state of the measurement checks: per channel (position, velocity, force of each
/// drive) the last accepted sample and the plan's value then, the previous raw sample, the
/// innovation scale, and how many samples in a row it has rejected.
///
/// The innovation of a sample is its change since the last accepted one minus the plan's
/// change over the same interval. The scale s² is the mean square of the innovations (a
/// running mean over the warm-up, then an exponential mean over ≈ 100 periods, into which
/// a rejected innovation enters clipped to the bound, so that a lasting real change opens
/// the bound within a few samples while an isolated spike does not).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeasurementScreen<const A: usize> {
    /// Per kind (position, velocity, force), per drive.
    channels: [[Channel; A]; 3],
    peak_innovation: f64,
}

/// The screen's state of one channel.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Channel {
    /// The last accepted sample, and the plan's value then.
    last: f64,
    last_reference: f64,
    /// The previous raw sample (NaN before the first).
    previous: f64,
    /// s², the innovation scale.
    scale2: f64,
    rejected_in_a_row: u32,
    /// Accepted samples.
    seen: u32,
}

impl Channel {
    const NEW: Channel = Channel {
        last: 0.0,
        last_reference: 0.0,
        previous: f64::NAN,
        scale2: 0.0,
        rejected_in_a_row: 0,
        seen: 0,
    };

    /// Checks sample `x` against the plan's value `p` with noise σ = `s`: true when
    /// accepted; the rejections are counted into `counts`, an accepted innovation raises
    /// `peak_innovation`.
    fn check<const A: usize>(
        &mut self,
        (x, p, s): (f64, f64, f64),
        config: &GuardConfig<A>,
        counts: &mut GuardCounts,
        peak_innovation: &mut f64,
    ) -> bool {
        if !x.is_finite() {
            bump(&mut counts.non_finite_measurement);
            return false;
        }
        let previous = self.previous;
        self.previous = x;
        let noisy = s > 0.0 && s.is_finite();
        if !noisy || !p.is_finite() {
            self.accept(x, if p.is_finite() { p } else { x });
            return true;
        }
        // A noisy reading never repeats exactly: a repeat is a frozen sensor.
        if x == previous {
            bump(&mut counts.stale_measurement);
            return false;
        }
        let seen = self.seen;
        if seen == 0 {
            self.accept(x, p);
            return true;
        }
        let innovation = (x - self.last) - (p - self.last_reference);
        let square = innovation * innovation;
        if seen <= config.spike_warm_up {
            self.scale2 += (square - self.scale2) / f64::from(seen);
            self.accept(x, p);
            return true;
        }
        let sigma_eff = math::sqrt(self.scale2.max(s * s));
        let bound = config.spike_sigmas * sigma_eff;
        let held_long = self.rejected_in_a_row >= config.spike_hold_periods;
        if !(innovation.abs() <= bound) && !held_long {
            bump(&mut counts.spike);
            let clipped = bound * bound;
            if clipped.is_finite() {
                self.scale2 += SCALE_RATE * (clipped - self.scale2);
            }
            self.rejected_in_a_row = self.rejected_in_a_row.saturating_add(1);
            return false;
        }
        if !held_long {
            *peak_innovation = peak_innovation.max(innovation.abs() / sigma_eff);
        }
        self.scale2 += SCALE_RATE * (square - self.scale2);
        self.accept(x, p);
        true
    }

    fn accept(&mut self, x: f64, reference: f64) {
        self.seen = self.seen.saturating_add(1);
        self.last = x;
        self.last_reference = reference;
        self.rejected_in_a_row = 0;
    }
}

impl<const A: usize> Default for MeasurementScreen<A> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const A: usize> MeasurementScreen<A> {
    /// A screen that has seen nothing yet.
    pub const fn new() -> Self {
        Self {
            channels: [[Channel::NEW; A]; 3],
            peak_innovation: 0.0,
        }
    }

    /// The largest |innovation|/σ_eff of an accepted sample after the warm-up (how close
    /// the run came to [`GuardConfig::spike_sigmas`]; 0 where every σ is infinite).
    pub fn peak_innovation(&self) -> f64 {
        self.peak_innovation
    }

    /// Checks `m` against the last accepted samples and the plan's change, counting the
    /// rejections into `counts`.
    pub fn screen(
        &mut self,
        m: &Measurement<A>,
        reference: &ChannelReference<A>,
        config: &GuardConfig<A>,
        counts: &mut GuardCounts,
    ) -> Screened<A> {
        let mut valid = [true; A];
        let channels = [
            (&m.position, &reference.position, &config.position_sigma),
            (&m.velocity, &reference.velocity, &config.velocity_sigma),
            (&m.force, &reference.force, &config.force_sigma),
        ];
        for (states, (values, planned, sigma)) in self.channels.iter_mut().zip(channels) {
            let samples = values.iter().zip(planned).zip(sigma);
            for ((state, ok), ((&x, &p), &s)) in states.iter_mut().zip(&mut valid).zip(samples) {
                if !state.check((x, p, s), config, counts, &mut self.peak_innovation) {
                    *ok = false;
                }
            }
        }
        Screened { valid }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn config() -> GuardConfig<2> {
        GuardConfig {
            position_sigma: [f64::INFINITY; 2],
            velocity_sigma: [f64::INFINITY; 2],
            force_sigma: [0.1; 2],
            spike_sigmas: 30.0,
            spike_warm_up: 2,
            spike_hold_periods: 5,
            force_limit: [100.0; 2],
            torque_limit: [1.0; 2],
            weight_bound: 20.0,
            divergence_error: 200.0,
            watchdog_tracking: 5.0,
            watchdog_periods: 20,
        }
    }

    fn sample(force: [f64; 2]) -> Measurement<2> {
        Measurement {
            time: 0.0,
            position: [0.0; 2],
            velocity: [0.0; 2],
            force,
        }
    }

    fn reference(force: [f64; 2]) -> ChannelReference<2> {
        ChannelReference {
            position: [0.0; 2],
            velocity: [0.0; 2],
            force,
        }
    }

    /// A screen past its warm-up on noisy readings around (10, 20): returns it and the
    /// sample index to go on from.
    fn warmed(counts: &mut GuardCounts) -> (MeasurementScreen<2>, usize) {
        let mut screen = MeasurementScreen::new();
        for k in 0..10 {
            let s = screen.screen(
                &sample(jitter(k, [10.0, 20.0])),
                &reference([10.0, 20.0]),
                &config(),
                counts,
            );
            assert!(s.all_valid());
        }
        (screen, 10)
    }

    /// `x` plus a deterministic jitter of ±0.01·(1 + k/100): never repeats, ≪ σ = 0.1.
    fn jitter(k: usize, x: [f64; 2]) -> [f64; 2] {
        let d = 0.01 * (1.0 + k as f64 / 100.0) * if k.is_multiple_of(2) { 1.0 } else { -1.0 };
        [x[0] + d, x[1] - d]
    }

    #[test]
    fn a_nan_channel_is_rejected_and_counted() {
        let mut counts = GuardCounts::default();
        let (mut screen, k) = warmed(&mut counts);
        let c = config();
        let mut x = jitter(k, [10.0, 20.0]);
        x[0] = f64::NAN;
        let s = screen.screen(&sample(x), &reference([10.0, 20.0]), &c, &mut counts);
        assert_eq!(s.valid, [false, true]);
        let mut x = jitter(k + 1, [10.0, 20.0]);
        x[1] = f64::INFINITY;
        let s = screen.screen(&sample(x), &reference([10.0, 20.0]), &c, &mut counts);
        assert_eq!(s.valid, [true, false]);
        assert_eq!(counts.non_finite_measurement, 2);
        assert_eq!(counts.total(), 2);
    }

    #[test]
    fn a_jump_beyond_k_sigma_of_the_plans_change_is_a_spike() {
        let mut counts = GuardCounts::default();
        let (mut screen, k) = warmed(&mut counts);
        let c = config();
        // The plan moves by 5 N and the reading with it: not a spike.
        let s = screen.screen(
            &sample(jitter(k, [15.0, 20.0])),
            &reference([15.0, 20.0]),
            &c,
            &mut counts,
        );
        assert!(s.all_valid());
        // 100 σ off the plan's change: a spike (bound 30·σ_eff = 3 N).
        let s = screen.screen(
            &sample(jitter(k + 1, [25.0, 20.0])),
            &reference([15.0, 20.0]),
            &c,
            &mut counts,
        );
        assert_eq!(s.valid, [false, true]);
        assert_eq!(counts.spike, 1);
        // The next sample is back on the plan: accepted, against the last accepted one.
        let s = screen.screen(
            &sample(jitter(k + 2, [15.0, 20.0])),
            &reference([15.0, 20.0]),
            &c,
            &mut counts,
        );
        assert!(s.all_valid());
        assert_eq!(counts.total(), 1);
        assert!(screen.peak_innovation() > 0.0 && screen.peak_innovation() < 30.0);
    }

    #[test]
    fn a_frozen_reading_is_stale() {
        let mut counts = GuardCounts::default();
        let (mut screen, k) = warmed(&mut counts);
        let c = config();
        let x = jitter(k, [10.0, 20.0]);
        screen.screen(&sample(x), &reference([10.0, 20.0]), &c, &mut counts);
        for _ in 0..4 {
            let s = screen.screen(&sample(x), &reference([10.0, 20.0]), &c, &mut counts);
            assert_eq!(s.valid, [false, false]);
        }
        assert_eq!(counts.stale_measurement, 8);
        assert_eq!(counts.total(), 8);
    }

    #[test]
    fn a_lasting_step_is_accepted_within_the_hold() {
        // A reading that steps by 40 N off the plan and stays there: rejected at first, then
        // accepted once the scale has opened or the hold (5 samples) has run out.
        let mut counts = GuardCounts::default();
        let (mut screen, k) = warmed(&mut counts);
        let c = config();
        let mut accepted_after = None;
        for j in 0..10 {
            let s = screen.screen(
                &sample(jitter(k + j, [50.0, 20.0])),
                &reference([10.0, 20.0]),
                &c,
                &mut counts,
            );
            if s.valid[0] {
                accepted_after = Some(j);
                break;
            }
        }
        let after = accepted_after.expect("accepted again");
        assert!((1..=5).contains(&after), "{after}");
        assert_eq!(counts.spike as usize, after);
    }

    #[test]
    fn counts_add_and_name_every_event() {
        let mut a = GuardCounts {
            spike: u32::MAX,
            ..Default::default()
        };
        let b = GuardCounts {
            spike: 3,
            network_fallback: 1,
            watchdog: 2,
            ..Default::default()
        };
        a.add(&b);
        assert_eq!((a.spike, a.network_fallback, a.watchdog), (u32::MAX, 1, 2));
        assert_eq!(a.total(), u64::from(u32::MAX) + 3);
        let names: [&str; 11] = a.entries().map(|(n, _)| n);
        assert_eq!(names, GuardCounts::NAMES);
    }
}
