//! [`FkOptions`]: the solver's tolerances, limits and damping, and their check.

use super::error::FkError;

/// The tolerances, limits and damping of the solver.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FkOptions {
    /// Solved when ‖L(q) − L_meas‖₂ ≤ this (units of L: m or rad). Default 1e-12.
    pub residual_tolerance: f64,
    /// Stationary when a step has ‖h‖∞ ≤ this (units of q). Default 1e-12.
    pub step_tolerance: f64,
    /// Largest ‖L(q) − L_meas‖₂ at the solution for L_meas to count as consistent (units
    /// of L). Default 1e-6 (1 µm for linear actuators).
    pub consistency_tolerance: f64,
    /// Trial steps before [`FkError::NoConvergence`]. Default 50.
    pub max_iterations: usize,
    /// τ of the initial damping μ₀ = τ·max_i (J_rᵀJ_r)_ii. Default 1e-8.
    pub initial_damping: f64,
    /// σ_min(J_r) below which the solution is [`FkError::Singular`]. Default 1e-6.
    pub singular_threshold: f64,
}

impl Default for FkOptions {
    fn default() -> Self {
        Self {
            residual_tolerance: 1e-12,
            step_tolerance: 1e-12,
            consistency_tolerance: 1e-6,
            max_iterations: 50,
            initial_damping: 1e-8,
            singular_threshold: 1e-6,
        }
    }
}

impl FkOptions {
    /// Checks that every tolerance is finite and non-negative, the damping positive and
    /// the iteration limit non-zero.
    pub fn validate(&self) -> Result<(), FkError> {
        let bad = |reason| Err(FkError::InvalidOptions { reason });
        let non_negative = |x: f64| x.is_finite() && x >= 0.0;
        if !non_negative(self.residual_tolerance) {
            return bad("residual_tolerance must be finite and ≥ 0");
        }
        if !non_negative(self.step_tolerance) {
            return bad("step_tolerance must be finite and ≥ 0");
        }
        if !non_negative(self.consistency_tolerance) {
            return bad("consistency_tolerance must be finite and ≥ 0");
        }
        if !non_negative(self.singular_threshold) {
            return bad("singular_threshold must be finite and ≥ 0");
        }
        if !(self.initial_damping.is_finite() && self.initial_damping > 0.0) {
            return bad("initial_damping must be finite and > 0");
        }
        if self.max_iterations == 0 {
            return bad("max_iterations must be ≥ 1");
        }
        Ok(())
    }
}
