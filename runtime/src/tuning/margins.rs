//! Stability margins of a sampled loop from its frequency response on a grid.
//!
//! The response is walked on a logarithmic grid from [`LOWEST`] rad/s up to just below the
//! Nyquist frequency π/T, each factor's phase unwrapped from its low-frequency value (the
//! factors of [`super::response`] start near the positive real axis or at ±90°), so that
//! the loop's phase is continuous:
//!
//! * the phase margin is the smallest 180° − |∠L| over every gain crossover |L| = 1: the
//!   phase lag (∠L ≤ 0) or lead (∠L > 0) that would bring L onto −1 there, negative where
//!   the continuous phase is already past ±180° (an unstable loop);
//! * the gain margin is the smallest −20·log₁₀|L| over every frequency where L crosses
//!   the negative real axis (∠L = ±180° mod 360°) inside the unit circle: the gain
//!   increase that would make it pass through −1. Crossings outside the unit circle (a
//!   type-2 loop's phase grazing −180° at low frequency, where |L| ≫ 1) are not margins.
//!
//! * at the top of the grid, the Nyquist frequency, where the sampled response is real,
//!   the gain margin is at most −20·log₁₀|L|; a loop whose gain there is 1 or more (still
//!   above crossover, which aliasing makes unstable) has no phase margin (−∞).
//!
//! A loop without a gain crossover below the Nyquist frequency has an infinite phase
//! margin.

use super::response::{FACTORS, Factors};
use core::f64::consts::PI;
use parakin_kernel::math;

/// The lowest frequency of the grid, rad/s.
pub const LOWEST: f64 = 1e-2;
/// The points of the grid.
pub const POINTS: usize = 4000;

/// A loop's margins.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Margins {
    /// Phase margin, degrees (∞ without a gain crossover).
    pub phase_margin_deg: f64,
    /// Gain margin, dB (∞ where the phase never reaches −180°).
    pub gain_margin_db: f64,
    /// The lowest gain-crossover frequency, rad/s (NaN without one).
    pub crossover: f64,
}

impl Margins {
    /// No loop: infinite margins.
    pub const NONE: Margins = Margins {
        phase_margin_deg: f64::INFINITY,
        gain_margin_db: f64::INFINITY,
        crossover: f64::NAN,
    };

    /// Whether both margins reach `phase_deg` and `gain_db` (false for NaN).
    pub fn meet(&self, phase_deg: f64, gain_db: f64) -> bool {
        self.phase_margin_deg >= phase_deg && self.gain_margin_db >= gain_db
    }

    /// The smaller of each margin of `self` and `other` (the crossover of `self`, else
    /// `other`'s).
    pub fn worst(self, other: Margins) -> Margins {
        Margins {
            phase_margin_deg: self.phase_margin_deg.min(other.phase_margin_deg),
            gain_margin_db: self.gain_margin_db.min(other.gain_margin_db),
            crossover: if self.crossover.is_nan() {
                other.crossover
            } else {
                self.crossover
            },
        }
    }
}

/// x wrapped into (−π, π] (the step between two grid points' arguments).
fn wrap(x: f64) -> f64 {
    let turns = math::floor((PI - x) / (2.0 * PI));
    x + 2.0 * PI * turns
}

/// The margins of the loop whose factors at ω are `response(ω)`, sampled with period
/// `period` (s).
pub fn margins(period: f64, response: impl Fn(f64) -> Factors) -> Margins {
    let highest = 0.999 * PI / period;
    let ratio = math::exp(math::ln(highest / LOWEST) / (POINTS - 1) as f64);
    let mut omega = LOWEST;
    let first = response(omega);
    let mut phases = [0.0; FACTORS];
    for (p, f) in phases.iter_mut().zip(&first) {
        *p = f.arg();
    }
    let mut previous_args = phases;
    let log_gain = |f: &Factors| f.iter().map(|x| math::ln(x.abs())).sum::<f64>();
    let mut previous = (log_gain(&first), phases.iter().sum::<f64>());
    let mut result = Margins::NONE;
    for _ in 1..POINTS {
        omega *= ratio;
        let f = response(omega);
        for ((p, last), x) in phases.iter_mut().zip(previous_args.iter_mut()).zip(&f) {
            let arg = x.arg();
            *p += wrap(arg - *last);
            *last = arg;
        }
        let now = (log_gain(&f), phases.iter().sum::<f64>());
        let (g0, p0) = previous;
        let (g1, p1) = now;
        // A gain crossover between the two points: the phase there, interpolated in log |L|.
        if (g0 > 0.0) != (g1 > 0.0) && g1 != g0 {
            let phase = p0 + (p1 - p0) * (0.0 - g0) / (g1 - g0);
            let margin = 180.0 - phase.abs().to_degrees();
            result.phase_margin_deg = result.phase_margin_deg.min(margin);
            if result.crossover.is_nan() {
                result.crossover = omega;
            }
        }
        // A crossing of the negative real axis (∠L = π + 2πk) inside the unit circle: the
        // gain there.
        let (u0, u1) = (
            math::floor((p0 + PI) / (2.0 * PI)),
            math::floor((p1 + PI) / (2.0 * PI)),
        );
        if u1 != u0 {
            let line = u0.max(u1) * 2.0 * PI - PI;
            let gain = g0 + (g1 - g0) * (line - p0) / (p1 - p0);
            if gain < 0.0 {
                let margin = -20.0 * gain / core::f64::consts::LN_10;
                result.gain_margin_db = result.gain_margin_db.min(margin);
            }
        }
        // A NaN response (a bad plant) leaves no margin.
        if !(g1.is_finite() && p1.is_finite()) {
            return Margins {
                phase_margin_deg: f64::NAN,
                gain_margin_db: f64::NAN,
                crossover: f64::NAN,
            };
        }
        previous = now;
    }
    // At the Nyquist frequency the sampled loop's response is real: a gain there of 1 or
    // more (a loop still crossing over above it, which aliasing turns unstable) leaves no
    // margin.
    let nyquist_db = -20.0 * previous.0 / core::f64::consts::LN_10;
    result.gain_margin_db = result.gain_margin_db.min(nyquist_db);
    if previous.0 >= 0.0 {
        result.phase_margin_deg = result.phase_margin_deg.min(f64::NEG_INFINITY);
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tuning::complex::Complex;
    use crate::tuning::response::FACTORS;

    /// L = K/(jω)·e^{−jωτ}: crossover at ω = K with a phase margin of 90° − K·τ, the phase
    /// at −180° where ω = π/(2τ), a gain margin of 20·log₁₀(π/(2·τ·K)).
    #[test]
    fn an_integrator_with_a_delay_has_its_textbook_margins() {
        let (k, tau) = (50.0, 4e-3);
        let m = margins(1e-4, |w| {
            let mut f = [Complex::ONE; FACTORS];
            f[0] = Complex::real(k) / Complex::new(0.0, w);
            f[1] = Complex::unit(-w * tau);
            f
        });
        let pm = 90.0 - (k * tau).to_degrees();
        let gm = 20.0 * (core::f64::consts::PI / (2.0 * tau * k)).log10();
        assert!(
            (m.phase_margin_deg - pm).abs() < 0.1,
            "{} vs {pm}",
            m.phase_margin_deg
        );
        assert!(
            (m.gain_margin_db - gm).abs() < 0.05,
            "{} vs {gm}",
            m.gain_margin_db
        );
        assert!((m.crossover - k).abs() < 0.5, "{}", m.crossover);
    }

    #[test]
    fn a_loop_past_minus_180_degrees_at_crossover_has_a_negative_phase_margin() {
        // K/(jω)² ·e^{−jωτ}: −180° − ωτ at every frequency.
        let m = margins(1e-4, |w| {
            let mut f = [Complex::ONE; FACTORS];
            let s = Complex::new(0.0, w);
            f[0] = Complex::real(100.0) / s;
            f[1] = Complex::ONE / s;
            f[2] = Complex::unit(-w * 1e-3);
            f
        });
        assert!(m.phase_margin_deg < 0.0, "{}", m.phase_margin_deg);
    }

    #[test]
    fn a_loop_above_unity_at_the_nyquist_frequency_has_no_margin() {
        let m = margins(1e-3, |_| {
            let mut f = [Complex::ONE; FACTORS];
            f[0] = Complex::real(2.0);
            f
        });
        assert!(m.gain_margin_db < 0.0 && m.phase_margin_deg == f64::NEG_INFINITY);
    }
}
