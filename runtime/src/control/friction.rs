//! The online estimate of a drive's Coulomb friction from the jumps it leaves in a
//! current-based force error at velocity reversals.
//!
//! A position drive's current estimate of its limb force carries the drive's Coulomb
//! friction F_c where the model does not know it: e = e_limb + ĉ·s, with ĉ = F_c/K_f and
//! s = tanh(ω/v_c) ∈ (−1, 1). The limb-force error e_limb is smooth; s jumps by ≈ 2 at each
//! reversal. So the least-mean-squares fit of the high-passed e on the high-passed s,
//!
//! ```text
//!     ĉ ← ĉ + γ·Δs·(Δe − ĉ·Δs),   Δx = x − x̄,   x̄ ← x̄ + h·Δx,
//! ```
//!
//! sees the friction at the reversals and little of the model error, and e − ĉ·s is the
//! limb-force error. Between reversals Δs ≈ 0 and ĉ holds.

/// h of the low-passes whose differences feed the estimate: a window of ≈ 1/h = 20 periods,
/// long against a reversal (a few periods) and short against the model error's changes.
pub const HIGH_PASS: f64 = 0.05;

/// The estimate of one drive.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct CoulombEstimate {
    /// ĉ, the friction in the error's units.
    pub friction: f64,
    /// ē and s̄, the low-passes (NaN until the first sample).
    slow_error: f64,
    slow_regressor: f64,
}

impl Default for CoulombEstimate {
    fn default() -> Self {
        Self {
            friction: 0.0,
            slow_error: f64::NAN,
            slow_regressor: 0.0,
        }
    }
}

impl CoulombEstimate {
    /// Takes the error `error` with the friction's regressor `s` at the same sample,
    /// updates ĉ at the rate `gamma` and returns `error − ĉ·s`.
    pub fn correct(&mut self, error: f64, s: f64, gamma: f64) -> f64 {
        let (de, ds) = self.high_passed(error, s);
        self.accept(self.friction + gamma * ds * (de - self.friction * ds));
        error - self.friction * s
    }

    /// Δx and Δs of the sample (x, s) against the low-passes, which then move towards it.
    fn high_passed(&mut self, x: f64, s: f64) -> (f64, f64) {
        if self.slow_error.is_nan() {
            self.slow_error = x;
            self.slow_regressor = s;
        }
        let dx = x - self.slow_error;
        let ds = s - self.slow_regressor;
        self.slow_error += HIGH_PASS * dx;
        self.slow_regressor += HIGH_PASS * ds;
        (dx, ds)
    }

    /// ĉ ← `updated` where it is finite; a non-finite one (a bad reading) leaves ĉ where it
    /// was and restarts the low-passes.
    fn accept(&mut self, updated: f64) {
        if updated.is_finite() {
            self.friction = updated;
        } else {
            self.slow_error = f64::NAN;
        }
    }

    /// The feed-forward form, for a force loop: `residual` is the loop's force error with
    /// ĉ·s already added to the command, so a jump at a reversal is the part of the
    /// friction the feed-forward missed; ĉ ← ĉ + γ·Δs·Δr moves ĉ until the reversals leave
    /// no jump. Returns ĉ·s, the next command's feed-forward (N or N·m).
    pub fn cancel(&mut self, residual: f64, s: f64, gamma: f64) -> f64 {
        let (dr, ds) = self.high_passed(residual, s);
        self.accept(self.friction + gamma * ds * dr);
        self.friction * s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A smooth error plus a friction of 5.65 (the hexapod's ball screws' 0.005 N·m over
    /// K_f) on a drive reversing every 2 s, through the tanh in 1 % of its speed: ĉ within
    /// 2 % after four reversals, and the corrected error within 0.2 of the smooth one
    /// after.
    #[test]
    fn finds_the_friction_at_reversals() {
        let (c, dt) = (5.65, 1e-3);
        let mut estimate = CoulombEstimate::default();
        let mut worst_after = 0.0f64;
        for k in 0..10_000 {
            let t = k as f64 * dt;
            let velocity = (core::f64::consts::PI * t / 2.0).cos();
            let s = (velocity / 0.01).tanh();
            let smooth = 3.0 * (0.7 * t).sin() + 1.0;
            let corrected = estimate.correct(smooth + c * s, s, 0.1);
            if t > 8.5 {
                worst_after = worst_after.max((corrected - smooth).abs());
            }
        }
        assert!(
            (estimate.friction - c).abs() < 0.02 * c,
            "{}",
            estimate.friction
        );
        assert!(worst_after < 0.2, "{worst_after}");
    }

    /// A force loop, PI at 10 rad/s with K_p = 0.5 on a drive whose force is its command less
    /// an unknown friction of 5: with the feed-forward, the reversals after the first few
    /// leave under a fifth of the peak error they leave without it (measured: 10 %).
    #[test]
    fn the_feed_forward_cancels_the_friction_steps() {
        let peak_after = |gamma: f64| {
            let (c, dt, kp, ki) = (5.0, 1e-3, 0.5, 10.0);
            let mut estimate = CoulombEstimate::default();
            let (mut integral, mut feedforward, mut measured) = (0.0, 0.0, 0.0);
            let mut peak = 0.0f64;
            for k in 0..20_000 {
                let t = k as f64 * dt;
                let s = ((core::f64::consts::PI * t / 2.0).cos() / 0.01).tanh();
                let error = 0.0 - measured;
                if gamma > 0.0 {
                    feedforward = estimate.cancel(error, s, gamma);
                }
                integral += ki * dt * error;
                let command = kp * error + integral + feedforward;
                measured = command - c * s;
                if t > 12.0 {
                    peak = peak.max(error.abs());
                }
            }
            peak
        };
        let (with, without) = (peak_after(0.02), peak_after(0.0));
        assert!(with < 0.2 * without, "{with} with, {without} without");
    }

    /// Without reversals there is nothing to learn: ĉ stays 0 on a smooth error.
    #[test]
    fn holds_without_reversals() {
        let mut estimate = CoulombEstimate::default();
        for k in 0..5_000 {
            let t = k as f64 * 1e-3;
            estimate.correct(2.0 * (1.3 * t).sin(), 1.0, 0.1);
        }
        assert_eq!(estimate.friction, 0.0);
    }

    /// A NaN reading leaves ĉ as it was.
    #[test]
    fn skips_non_finite_readings() {
        let mut estimate = CoulombEstimate::default();
        estimate.correct(1.0, 1.0, 0.1);
        estimate.correct(-4.0, -1.0, 0.1);
        let before = estimate.friction;
        estimate.correct(f64::NAN, 1.0, 0.1);
        assert_eq!(estimate.friction, before);
    }
}
