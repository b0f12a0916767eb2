//! Forward kinematics: the generalised coordinates q from the measured coordinates of *all*
//! A actuators, redundant ones included, by damped Gauss–Newton (Levenberg–Marquardt).
//!
//! # The problem
//!
//! With L(q) the actuator coordinates (A) and J_r = ∂L/∂q (A×N), FK minimises
//!
//! > F(q) = ½‖r(q)‖₂², r(q) = L(q) − L_meas,
//!
//! from a warm start q₀ (in a control loop, the previous period's q). A ≥ N: with redundant
//! actuators the system is over-determined, and a consistent L_meas (one that some q
//! produces) has F = 0 at the solution; an inconsistent one leaves a residual.
//!
//! # The iteration (Madsen, Nielsen, Tingleff, *Methods for non-linear least squares
//! problems*, 2004, Algorithm 3.16)
//!
//! At the iterate q, with r = r(q), J = J_r(q), H = JᵀJ (N×N) and g = Jᵀr (N), the step h
//! solves the damped normal equations (by Cholesky)
//!
//! > (H + μ·I)·h = −g,
//!
//! and the trial q + h is judged by the gain ratio of the actual to the predicted decrease
//! of F,
//!
//! > ρ = (F(q) − F(q + h)) / (½·hᵀ·(μ·h − g)),
//!
//! the denominator being the decrease of the Gauss–Newton model
//! ½‖r + J·h‖² (> 0 for h ≠ 0).
//!
//! **Damping schedule.** μ₀ = τ·max_i H_ii with τ = [`FkOptions::initial_damping`]
//! (default 1e-8: a warm start is close, so the first steps are almost pure Gauss–Newton,
//! which converges quadratically for a consistent L_meas). On ρ > 0 the step is accepted and
//! μ ← μ·max(⅓, 1 − (2ρ − 1)³), ν ← 2; otherwise (also when L(q + h) is not finite, or
//! H + μ·I is not numerically positive definite) it is rejected and μ ← μ·ν, ν ← 2ν.
//!
//! **Stopping.** At an iterate: ‖r‖₂ ≤ [`FkOptions::residual_tolerance`] — solved. For a
//! step: ‖h‖∞ ≤ [`FkOptions::step_tolerance`] — stationary (the iterate is a minimum of F to
//! that precision; h is not applied). Every trial counts as an iteration;
//! [`FkOptions::max_iterations`] trials without stopping is [`FkError::NoConvergence`].
//!
//! **At the end**, at the final iterate: the smallest singular value of J_r (= √λ_min of
//! JᵀJ, from the Cholesky factor of JᵀJ: a cheap lower bound first, inverse iteration when
//! the bound is under the threshold) below [`FkOptions::singular_threshold`] is
//! [`FkError::Singular`] (q is not locally determined by L there); a residual above
//! [`FkOptions::consistency_tolerance`] is [`FkError::Inconsistent`] (the iteration settled
//! but no q produces these L).
//!
//! Accuracy: at a consistent L_meas, the error of q is about ‖r‖₂/σ_min(J_r); with the
//! default tolerances that is ≤ 1e-12/σ_min, and the tests measure ≤ 1e-9 over the
//! reference robot's workspace.
//!
//! # Two entry points, one algorithm
//!
//! The algorithm is written once, in [`solve_in_place`], against the small [`Kinematics`]
//! trait (L(q) and J_r(q) into caller slices, run-time sizes) with a caller-owned
//! [`Workspace`]: the command line runs it on interpreted kernels of any spec.
//! [`ForwardKinematics`] is the fixed-size wrapper for a generated
//! [`Mechanism`](parakin_kernel::Mechanism): its workspace is a stack value of `solve`, and nothing allocates.

mod error;
mod kinematics;
mod mechanism;
mod options;
mod report;
mod solve;

pub use error::{FkError, Quantity};
pub use kinematics::Kinematics;
pub use mechanism::{FkGuard, ForwardKinematics, GuardedFk, MechanismKinematics};
pub use options::FkOptions;
pub use report::{FkReport, FkSolution};
pub use solve::{Workspace, solve_in_place};
