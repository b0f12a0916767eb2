//! The force branch of a redundant drive: its force PID (fixed gains or a network's) and
//! the network's divergence guard.
//!
//! The PID runs in one of two forms ([`ForcePidForm`]; e₁, e₂ the errors of the last two
//! periods, s the gains' scale [`AxisGains::force_gain_scale`]):
//! * the paper's incremental form u(k) = u(k−1) + s·[K_p·(e − e₁) + K_i·dt·e +
//!   K_d·(e − 2e₁ + e₂)/dt];
//! * the positional form u(k) = s·[K_p·e + K_d·(e − e₁)/dt] + I(k), I(k) = I(k−1) +
//!   s·K_i·dt·e.
//!
//! Both are the same PID for constant gains, and neither jumps by K_i·∫e when the network
//! changes K_i. They differ when K_p moves with the error, as the network's does (its
//! inputs hold e): the increments K_p(k)·(e_k − e_{k−1}) then no longer telescope, and on a
//! noisy force sensor their sum drifts by the correlation of K_p with e, a bias that only
//! the integral removes (on the geared 4-RRR in `nominal`, a steady −0.046 N·m against the
//! error's own spread of 0.011 N·m, the network's internal peak at 484 % of the baseline's;
//! 168 % in the positional form). The positional form has no such sum.
//!
//! The output u (N) is added to the force set-point of the drive's feed-forward,
//! τ = K_f·(F_set + u) + …, so the loop's plant is the force per unit set-point: unity
//! below the drivetrain mode, whatever the stiffness. Where the drive model does not know
//! the drive's Coulomb friction, an estimate of it is fed forward with the measured
//! velocity's sign (`friction::CoulombEstimate::cancel`, and
//! `Branch::transfer_friction`), so that a reversal's friction step does not wait for
//! the integral.

use super::config::ForcePidForm;
use super::friction::CoulombEstimate;
use super::gains::AxisGains;
use crate::guard::{GuardConfig, GuardCounts, bump};
use crate::network::Network;
use crate::rng::SplitMix64;
use parakin_kernel::math;

/// The weight of the newest sample in the networks' exponential mean square error.
pub(super) const ERROR_MEAN_RATE: f64 = 0.01;

/// The state of one force branch: a force-controlled actuator and its force loop.
#[derive(Debug, Clone, Copy)]
pub(super) struct Branch {
    /// The actuator (< A: [`super::HybridController::new`] takes it from the roles).
    pub actuator: usize,
    /// The force PID's output (N), and its errors of the last two periods.
    pub output: f64,
    /// I, the positional form's integral (N; moved with the output by the changes from
    /// outside the loop, unused by the incremental form).
    integral: f64,
    previous_error: f64,
    older_error: f64,
    /// The network of the PID's gains, and the terms the gains multiplied last period.
    network: Network<3, 4, 3>,
    gradient: [f64; 3],
    /// Whether the network fell back to the fixed gains.
    pub fallback: bool,
    /// The exponential mean square of the network's error (divergence guard).
    error_ms: f64,
    /// The feed-forward of the drive's Coulomb friction where the model does not know it.
    pub friction: CoulombEstimate,
}

/// The state the branch saves before a period and restores when its command is refused.
pub(super) type Saved = (f64, f64, f64, f64, [f64; 3]);

impl Branch {
    /// The branch of `actuator`, its network drawn from `rng`.
    pub fn new(actuator: usize, rng: &mut SplitMix64, learning_rate: f64, momentum: f64) -> Self {
        Self {
            actuator,
            output: 0.0,
            integral: 0.0,
            previous_error: 0.0,
            older_error: 0.0,
            network: Network::new(rng, learning_rate, momentum),
            gradient: [0.0; 3],
            fallback: false,
            error_ms: 0.0,
            friction: CoulombEstimate::default(),
        }
    }

    /// The integrator state, to restore with [`Branch::restore`].
    pub fn save(&self) -> Saved {
        (
            self.output,
            self.integral,
            self.previous_error,
            self.older_error,
            self.gradient,
        )
    }

    /// Restores a [`Branch::save`]d state.
    pub fn restore(&mut self, saved: Saved) {
        (
            self.output,
            self.integral,
            self.previous_error,
            self.older_error,
            self.gradient,
        ) = saved;
    }

    /// The largest absolute weight of the branch's network.
    pub fn max_abs_weight(&self) -> f64 {
        self.network.max_abs_weight()
    }

    /// The force loop's output (N) at set-point `set` and measured force `measured`, with
    /// `gains`' fixed PID or, with `networked`, the branch network's gains until it falls
    /// back, in the PID's `form`.
    #[allow(clippy::too_many_arguments)]
    pub fn force_loop<const A: usize>(
        &mut self,
        form: ForcePidForm,
        networked: bool,
        gains: &AxisGains,
        guards: &GuardConfig<A>,
        counts: &mut GuardCounts,
        (set, measured): (f64, f64),
        dt: f64,
    ) -> f64 {
        let e = set - measured;
        let (e1, e2) = (self.previous_error, self.older_error);
        // What u depends on through each gain this period (∂u/∂K).
        let terms = match form {
            ForcePidForm::Incremental => [e - e1, e * dt, (e - 2.0 * e1 + e2) / dt],
            ForcePidForm::Positional => [e, e * dt, (e - e1) / dt],
        };
        let mut networked = networked && !self.fallback;
        if networked {
            let s = gains.network_error_scale;
            // Learn from the last increment: E = ½·(e/s)², ∂e/∂u ≈ −1 (more command, more
            // force), ∂u/∂K = the terms the gains multiplied; the outputs are K/K_max.
            let mut grad = self.gradient;
            for (g, m) in grad.iter_mut().zip(&gains.network_gain_max) {
                *g = -(e / s) * *g * m / s;
            }
            self.network.learn(&grad);
            self.error_ms += ERROR_MEAN_RATE * (e * e - self.error_ms);
            if diverged(&mut self.network, self.error_ms, guards, counts) {
                self.fallback = true;
                networked = false;
            }
        }
        let [kp, ki, kd] = if networked {
            let s = gains.network_error_scale;
            let f = gains.network_force_scale;
            let [yp, yi, yd] = self.network.forward(&[set / f, measured / f, e / s]);
            let [mp, mi, md] = gains.network_gain_max;
            [yp * mp, yi * mi, yd * md]
        } else {
            gains.force_pid
        };
        let [dp, di, dd] = terms;
        let scale = gains.force_gain_scale;
        match form {
            ForcePidForm::Incremental => self.output += scale * (kp * dp + ki * di + kd * dd),
            ForcePidForm::Positional => {
                self.integral += scale * ki * di;
                self.output = scale * (kp * dp + kd * dd) + self.integral;
            }
        }
        self.gradient = terms;
        self.older_error = e1;
        self.previous_error = e;
        self.output
    }

    /// Moves the part of the PID's output that follows the friction's shape `s` into the
    /// friction feed-forward, at the rate `rate` per period:
    ///
    /// ```text
    ///     δ = rate·s·u,   ĉ ← ĉ + δ,   u ← u − δ·s,
    /// ```
    ///
    /// which leaves the command u + ĉ·s unchanged. The drive model knows all of the force
    /// drive's motor equation but its Coulomb friction, so what the loop's output holds
    /// while the motor turns one way is that friction (and the small errors of the plan's
    /// velocity and acceleration against the motion's). Moved into ĉ, it flips with the
    /// velocity at the next reversal instead of waiting for the integral: a drive that
    /// reverses twice in a run learns its friction between the reversals, where the
    /// jumps alone ([`CoulombEstimate::cancel`]) would see only the first one, unprepared.
    pub fn transfer_friction(&mut self, s: f64, rate: f64) {
        let moved = rate * s * self.output;
        if moved.is_finite() {
            self.friction.friction += moved;
            self.output -= moved * s;
            self.integral -= moved * s;
        }
    }

    /// Sets the output to `value` (the back-calculation at a force limit), the positional
    /// form's integral moving with it so that the next period starts from there.
    pub fn set_output(&mut self, value: f64) {
        self.integral += value - self.output;
        self.output = value;
    }

    /// Lets the output decay towards 0 by the factor `keep` per period (the watchdog's safe
    /// law), forgetting the errors.
    pub fn relax(&mut self, keep: f64) {
        self.output *= keep;
        self.integral *= keep;
        self.previous_error = 0.0;
        self.older_error = 0.0;
    }
}

/// The divergence guard of a network after a learning step: non-finite or too large
/// weights, or an error whose mean square has grown beyond the bound. On divergence the
/// weights are clamped and the caller falls back to the fixed gains.
pub(super) fn diverged<const I: usize, const H: usize, const O: usize, const A: usize>(
    network: &mut Network<I, H, O>,
    error_ms: f64,
    guards: &GuardConfig<A>,
    counts: &mut GuardCounts,
) -> bool {
    let bound = guards.weight_bound;
    let growing = !(math::sqrt(error_ms) <= guards.divergence_error);
    if network.is_bounded(bound) && !growing {
        return false;
    }
    network.clamp_weights(bound);
    bump(&mut counts.network_fallback);
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A force loop (PI at 10 rad/s, K_p = 0.5) on a drive whose force is its command less
    /// an unknown friction of 5, reversing once, at t = 6 s: the jumps alone have nothing to
    /// learn from before it, the transfer (rate 1e-3 per period, a time constant of 1 s)
    /// has moved the friction into the feed-forward by then, and the reversal leaves under
    /// a fifth of the peak error it leaves without (measured: 0.011 against 3.6, 0.3 %).
    #[test]
    fn the_transfer_prepares_the_first_reversal() {
        let guards = guards();
        let gains = AxisGains {
            force_pid: [0.5, 10.0, 0.0],
            force_gain_scale: 1.0,
            ..AxisGains::ZERO
        };
        let peak_after_reversal = |rate: f64| {
            let (c, dt) = (5.0, 1e-3);
            let mut branch = Branch::new(0, &mut SplitMix64::new(1), 0.01, 0.9);
            let mut counts = GuardCounts::default();
            let mut measured = 0.0;
            let mut peak = 0.0f64;
            for k in 0..10_000 {
                let t = k as f64 * dt;
                let s = (((6.0 - t) / 6.0) / 0.01).tanh();
                let error = 0.0 - measured;
                let feedforward = branch.friction.cancel(error, s, 0.02);
                let sample = (0.0, measured);
                let output = branch.force_loop(
                    ForcePidForm::Positional,
                    false,
                    &gains,
                    &guards,
                    &mut counts,
                    sample,
                    dt,
                );
                branch.transfer_friction(s, rate);
                measured = output + feedforward - c * s;
                if t > 6.0 {
                    peak = peak.max(error.abs());
                }
            }
            peak
        };
        let (with, without) = (peak_after_reversal(1e-3), peak_after_reversal(0.0));
        assert!(with < 0.2 * without, "{with} with, {without} without");
    }

    /// Guards that never act: one branch, no limits, no spike check.
    fn guards() -> GuardConfig<1> {
        GuardConfig::<1> {
            position_sigma: [f64::INFINITY],
            velocity_sigma: [f64::INFINITY],
            force_sigma: [f64::INFINITY],
            spike_sigmas: 25.0,
            spike_warm_up: 500,
            spike_hold_periods: 200,
            force_limit: [f64::INFINITY],
            torque_limit: [f64::INFINITY],
            weight_bound: 20.0,
            divergence_error: 200.0,
            watchdog_tracking: 5.0,
            watchdog_periods: 20,
        }
    }

    /// With constant gains the two forms are one PID: the same outputs along a seeded
    /// sequence of measurements, to 1e-12 relative of the largest output.
    #[test]
    fn with_constant_gains_both_forms_agree() {
        let gains = AxisGains {
            force_pid: [0.8, 12.8, 1e-3],
            force_gain_scale: 1.0,
            ..AxisGains::ZERO
        };
        let guards = guards();
        let mut rng = SplitMix64::new(5);
        let mut counts = GuardCounts::default();
        let mut incremental = Branch::new(0, &mut SplitMix64::new(1), 0.01, 0.9);
        let mut positional = incremental;
        let mut worst = 0.0f64;
        let mut largest = 0.0f64;
        for k in 0..5_000 {
            let set = (k as f64 * 1e-3).sin();
            let measured = set + rng.uniform() - 0.5;
            let sample = (set, measured);
            let a = incremental.force_loop(
                ForcePidForm::Incremental,
                false,
                &gains,
                &guards,
                &mut counts,
                sample,
                1e-3,
            );
            let b = positional.force_loop(
                ForcePidForm::Positional,
                false,
                &gains,
                &guards,
                &mut counts,
                sample,
                1e-3,
            );
            worst = worst.max((a - b).abs());
            largest = largest.max(a.abs());
        }
        assert!(worst <= 1e-12 * largest, "{worst} of {largest}");
    }
}
