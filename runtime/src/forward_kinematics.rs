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
//! [`Mechanism`]: its workspace is a stack value of `solve`, and nothing allocates.

use parakin_distribution::linalg::{Cholesky, MAX_DIM, RowMajor};
use parakin_kernel::{Mechanism, math};

/// Inverse-iteration steps of the singular-value estimate (when the cheap bound fails).
const SINGULARITY_ITERATIONS: usize = 6;

/// The actuator kinematics FK needs, with run-time sizes.
pub trait Kinematics {
    /// N, the number of generalised coordinates.
    fn dof(&self) -> usize;
    /// A, the number of actuators.
    fn actuator_count(&self) -> usize;
    /// L(q) (A) into `coordinates`.
    fn actuator_coordinates(&self, q: &[f64], coordinates: &mut [f64]);
    /// J_r(q) = ∂L/∂q (A×N, row-major) into `jacobian`.
    fn actuator_jacobian(&self, q: &[f64], jacobian: &mut [f64]);
    /// Whether actuator coordinate `i` is an angle in (−π, π] (a dyad's crank), whose
    /// residual is taken modulo 2π.
    fn wrapped(&self, i: usize) -> bool {
        let _ = i;
        false
    }
}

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

/// How a solve ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FkReport {
    /// ‖L(q) − L_meas‖₂ at the returned q (Euclidean norm, units of L).
    pub residual: f64,
    /// Trial steps taken (evaluations of L after the one at the start).
    pub iterations: usize,
    /// Whether the iteration stopped on a tolerance (always true in `Ok`; false in
    /// [`FkError::NoConvergence`]).
    pub converged: bool,
}

/// A solution of the fixed-size wrapper.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FkSolution<const N: usize> {
    /// The generalised coordinates.
    pub q: [f64; N],
    /// Residual, iterations, convergence.
    pub report: FkReport,
}

/// Which quantity an [`FkError`] is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// The measured actuator coordinates L_meas.
    Measured,
    /// The start (warm start) q.
    Guess,
    /// L(q) computed at the start.
    Coordinates,
    /// J_r(q) computed at an iterate.
    Jacobian,
    /// A buffer of the [`Workspace`].
    Workspace,
}

impl core::fmt::Display for Quantity {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            Quantity::Measured => "measured actuator coordinates",
            Quantity::Guess => "start q",
            Quantity::Coordinates => "actuator coordinates L(q) at the start",
            Quantity::Jacobian => "actuator Jacobian J_r(q)",
            Quantity::Workspace => "workspace",
        })
    }
}

/// Why forward kinematics gave no q.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FkError {
    /// An input or buffer has the wrong length.
    WrongLength {
        /// Which.
        what: Quantity,
        /// The length needed.
        expected: usize,
        /// The length given.
        actual: usize,
    },
    /// More coordinates than the linear algebra supports (`MAX_DIM`), or fewer actuators
    /// than coordinates (q cannot be determined).
    UnsupportedSize {
        /// N.
        dof: usize,
        /// A.
        actuators: usize,
    },
    /// An option is unusable.
    InvalidOptions {
        /// What is wrong.
        reason: &'static str,
    },
    /// A value is NaN or infinite.
    NonFinite {
        /// Which quantity.
        what: Quantity,
        /// Its index (0-based; row-major for J_r).
        index: usize,
    },
    /// J_r is (near-)singular at the solution: its smallest singular value (estimated) is
    /// under the threshold, so q is not determined by L there.
    Singular {
        /// Estimated σ_min(J_r).
        sigma_min: f64,
        /// [`FkOptions::singular_threshold`].
        threshold: f64,
        /// The iteration's end.
        report: FkReport,
    },
    /// The iteration settled but the residual stays above the consistency tolerance: no q
    /// produces these actuator coordinates.
    Inconsistent {
        /// [`FkOptions::consistency_tolerance`].
        tolerance: f64,
        /// The iteration's end; `report.residual` is the least-squares residual.
        report: FkReport,
    },
    /// A measured coordinate jumped by more than [`FkGuard::max_jump`] since the last
    /// accepted measurement.
    Jump {
        /// The actuator (0-based).
        index: usize,
        /// The jump (units of L).
        jump: f64,
    },
    /// No tolerance was met within [`FkOptions::max_iterations`] trial steps.
    NoConvergence {
        /// The iteration's end (the last accepted iterate).
        report: FkReport,
    },
}

impl core::fmt::Display for FkError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            FkError::WrongLength {
                what,
                expected,
                actual,
            } => write!(f, "{what}: {actual} values, expected {expected}"),
            FkError::UnsupportedSize { dof, actuators } => write!(
                f,
                "forward kinematics needs 1 ≤ N ≤ {MAX_DIM} coordinates and A ≥ N actuators \
                 (N = {dof}, A = {actuators})"
            ),
            FkError::InvalidOptions { reason } => write!(f, "forward kinematics options: {reason}"),
            FkError::NonFinite { what, index } => {
                write!(f, "{what}: value {} is not finite", index + 1)
            }
            FkError::Singular {
                sigma_min,
                threshold,
                report,
            } => write!(
                f,
                "singular pose: the smallest singular value of J_r is {sigma_min:e} < {threshold:e} \
                 (residual {:e} after {} iterations)",
                report.residual, report.iterations
            ),
            FkError::Inconsistent { tolerance, report } => write!(
                f,
                "inconsistent actuator coordinates: no q produces them (least-squares residual \
                 ‖L(q) − L‖₂ = {:e} > {tolerance:e} after {} iterations)",
                report.residual, report.iterations
            ),
            FkError::Jump { index, jump } => write!(
                f,
                "measured coordinate {} jumped by {jump:e} since the last accepted measurement",
                index + 1
            ),
            FkError::NoConvergence { report } => write!(
                f,
                "forward kinematics did not converge in {} iterations (residual {:e})",
                report.iterations, report.residual
            ),
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for FkError {}

/// The solver's scratch, caller-owned: N coordinates, A actuators.
#[derive(Debug)]
pub struct Workspace<'a> {
    /// r = L(q) − L_meas (A).
    residual: &'a mut [f64],
    /// r at the trial q + h (A).
    trial_residual: &'a mut [f64],
    /// J_r (A×N).
    jacobian: &'a mut [f64],
    /// JᵀJ (N×N).
    normal: &'a mut [f64],
    /// Cholesky factor of JᵀJ + μI (N×N).
    factor: &'a mut [f64],
    /// g = Jᵀr (N).
    gradient: &'a mut [f64],
    /// h (N).
    step: &'a mut [f64],
    /// q + h (N).
    trial: &'a mut [f64],
}

impl<'a> Workspace<'a> {
    /// The length of the buffer [`Workspace::split`] needs: A·(N + 2) + N·(2N + 3).
    /// Saturating: sizes whose buffer would not fit a `usize` need `usize::MAX`, which no
    /// buffer holds.
    pub const fn len(dof: usize, actuators: usize) -> usize {
        let per_actuator = actuators.saturating_mul(dof.saturating_add(2));
        let per_dof = dof.saturating_mul(dof.saturating_mul(2).saturating_add(3));
        per_actuator.saturating_add(per_dof)
    }

    /// A workspace for N = `dof`, A = `actuators` cut from `buffer` (at least
    /// [`Workspace::len`] long; the rest is unused).
    pub fn split(buffer: &'a mut [f64], dof: usize, actuators: usize) -> Result<Self, FkError> {
        let too_short = FkError::WrongLength {
            what: Quantity::Workspace,
            expected: Self::len(dof, actuators),
            actual: buffer.len(),
        };
        if buffer.len() < Self::len(dof, actuators) {
            return Err(too_short);
        }
        // Each piece is cut off the front of what is left; the check above makes every cut
        // fit, and a cut that did not would give the same error, not a panic.
        let mut rest = buffer;
        let mut cut = |len: usize| -> Result<&'a mut [f64], FkError> {
            let (piece, tail) = core::mem::take(&mut rest)
                .split_at_mut_checked(len)
                .ok_or(too_short)?;
            rest = tail;
            Ok(piece)
        };
        let residual = cut(actuators)?;
        let trial_residual = cut(actuators)?;
        let jacobian = cut(actuators.saturating_mul(dof))?;
        let normal = cut(dof.saturating_mul(dof))?;
        let factor = cut(dof.saturating_mul(dof))?;
        let gradient = cut(dof)?;
        let step = cut(dof)?;
        let trial = cut(dof)?;
        Ok(Self {
            residual,
            trial_residual,
            jacobian,
            normal,
            factor,
            gradient,
            step,
            trial,
        })
    }

    fn check(&self, dof: usize, actuators: usize) -> Result<(), FkError> {
        let sizes = [
            (self.residual.len(), actuators),
            (self.trial_residual.len(), actuators),
            (self.jacobian.len(), actuators.saturating_mul(dof)),
            (self.normal.len(), dof.saturating_mul(dof)),
            (self.factor.len(), dof.saturating_mul(dof)),
            (self.gradient.len(), dof),
            (self.step.len(), dof),
            (self.trial.len(), dof),
        ];
        for (actual, expected) in sizes {
            if actual != expected {
                return Err(FkError::WrongLength {
                    what: Quantity::Workspace,
                    expected,
                    actual,
                });
            }
        }
        Ok(())
    }
}

/// Solves L(q) = `measured` for q by Levenberg–Marquardt (see the [module](self) docs),
/// starting from and writing into `q`.
///
/// On `Ok`, `q` is the solution and the report says how it ended. On
/// [`FkError::Singular`], [`FkError::Inconsistent`] and [`FkError::NoConvergence`], `q`
/// holds the final iterate (the least-squares point for an inconsistent L); on the input
/// errors it is unchanged. Never panics; allocation-free.
pub fn solve_in_place<K: Kinematics + ?Sized>(
    kinematics: &K,
    measured: &[f64],
    q: &mut [f64],
    options: &FkOptions,
    workspace: &mut Workspace<'_>,
) -> Result<FkReport, FkError> {
    let (n, a) = (kinematics.dof(), kinematics.actuator_count());
    if n == 0 || n > MAX_DIM || a < n {
        return Err(FkError::UnsupportedSize {
            dof: n,
            actuators: a,
        });
    }
    options.validate()?;
    check_input(Quantity::Measured, measured, a)?;
    check_input(Quantity::Guess, q, n)?;
    workspace.check(n, a)?;
    let ws = workspace;

    // r and J at the start.
    kinematics.actuator_coordinates(q, ws.residual);
    if let Some(index) = ws.residual.iter().position(|x| !x.is_finite()) {
        return Err(FkError::NonFinite {
            what: Quantity::Coordinates,
            index,
        });
    }
    subtract(kinematics, ws.residual, measured);
    let mut cost = half_squared_norm(ws.residual);
    jacobian_at(kinematics, q, ws.jacobian)?;

    let mut mu = 0.0;
    let mut nu = 2.0;
    let mut iterations = 0;
    let report = |cost: f64, iterations, converged| FkReport {
        residual: math::sqrt(2.0 * cost),
        iterations,
        converged,
    };
    'outer: loop {
        normal_equations(ws.jacobian, ws.residual, n, ws.normal, ws.gradient);
        if iterations == 0 {
            // The diagonal of the n×n H: every (n + 1)-th value.
            let largest = ws
                .normal
                .iter()
                .step_by(n + 1)
                .fold(0.0, |m, &d| f64::max(m, d));
            // A zero Jacobian still gets a positive damping (and then a singular verdict).
            mu = options.initial_damping * if largest > 0.0 { largest } else { 1.0 };
        }
        if math::sqrt(2.0 * cost) <= options.residual_tolerance {
            break 'outer;
        }
        // Damped steps from this iterate until one is accepted.
        loop {
            if iterations >= options.max_iterations {
                return Err(FkError::NoConvergence {
                    report: report(cost, iterations, false),
                });
            }
            iterations += 1;
            if !damped_step(ws, n, mu) {
                mu *= nu;
                nu *= 2.0;
                continue;
            }
            if max_abs(ws.step) <= options.step_tolerance {
                break 'outer;
            }
            for ((t, x), h) in ws.trial.iter_mut().zip(q.iter()).zip(ws.step.iter()) {
                *t = x + h;
            }
            kinematics.actuator_coordinates(ws.trial, ws.trial_residual);
            subtract(kinematics, ws.trial_residual, measured);
            let trial_cost = half_squared_norm(ws.trial_residual);
            // ½·hᵀ·(μ·h − g): the decrease the Gauss–Newton model predicts.
            let predicted = 0.5
                * ws.step
                    .iter()
                    .zip(ws.gradient.iter())
                    .map(|(h, g)| h * (mu * h - g))
                    .sum::<f64>();
            let rho = (cost - trial_cost) / predicted;
            if trial_cost.is_finite() && predicted > 0.0 && rho > 0.0 {
                q.copy_from_slice(ws.trial);
                ws.residual.copy_from_slice(ws.trial_residual);
                cost = trial_cost;
                jacobian_at(kinematics, q, ws.jacobian)?;
                let t = 2.0 * rho - 1.0;
                mu *= f64::max(1.0 / 3.0, 1.0 - t * t * t);
                nu = 2.0;
                continue 'outer;
            }
            mu *= nu;
            nu *= 2.0;
        }
    }

    let report = report(cost, iterations, true);
    let sigma_min = smallest_singular_value(ws.normal, ws.factor, n, options.singular_threshold);
    if !(sigma_min >= options.singular_threshold) {
        return Err(FkError::Singular {
            sigma_min,
            threshold: options.singular_threshold,
            report,
        });
    }
    if !(report.residual <= options.consistency_tolerance) {
        return Err(FkError::Inconsistent {
            tolerance: options.consistency_tolerance,
            report,
        });
    }
    Ok(report)
}

fn check_input(what: Quantity, values: &[f64], expected: usize) -> Result<(), FkError> {
    if values.len() != expected {
        return Err(FkError::WrongLength {
            what,
            expected,
            actual: values.len(),
        });
    }
    match values.iter().position(|x| !x.is_finite()) {
        Some(index) => Err(FkError::NonFinite { what, index }),
        None => Ok(()),
    }
}

fn jacobian_at<K: Kinematics + ?Sized>(
    kinematics: &K,
    q: &[f64],
    jacobian: &mut [f64],
) -> Result<(), FkError> {
    kinematics.actuator_jacobian(q, jacobian);
    match jacobian.iter().position(|x| !x.is_finite()) {
        Some(index) => Err(FkError::NonFinite {
            what: Quantity::Jacobian,
            index,
        }),
        None => Ok(()),
    }
}

/// a ← a − b, wrapped angles modulo 2π ([`Kinematics::wrapped`]).
fn subtract<K: Kinematics + ?Sized>(kinematics: &K, a: &mut [f64], b: &[f64]) {
    for (i, (x, y)) in a.iter_mut().zip(b).enumerate() {
        *x = parakin_kernel::coordinate_difference(*x, *y, kinematics.wrapped(i));
    }
}

fn half_squared_norm(v: &[f64]) -> f64 {
    0.5 * v.iter().map(|x| x * x).sum::<f64>()
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| f64::max(m, x.abs()))
}

/// H = JᵀJ (lower triangle and diagonal; the upper is not used) and g = Jᵀr, for J with
/// rows of n ≥ 1 values (the caller checked n) and H of n rows of n.
fn normal_equations(j: &[f64], r: &[f64], n: usize, h: &mut [f64], g: &mut [f64]) {
    h.fill(0.0);
    g.fill(0.0);
    for (row, ri) in j.chunks_exact(n).zip(r) {
        let columns = row.iter().zip(g.iter_mut()).zip(h.chunks_exact_mut(n));
        for (a, ((ja, ga), h_row)) in columns.enumerate() {
            *ga += ja * ri;
            for (hab, jb) in h_row.iter_mut().zip(row).take(a + 1) {
                *hab += ja * jb;
            }
        }
    }
}

/// h = −(H + μI)⁻¹·g into `ws.step`; false when H + μI is not numerically positive
/// definite (the caller increases μ).
fn damped_step(ws: &mut Workspace<'_>, n: usize, mu: f64) -> bool {
    ws.factor.copy_from_slice(ws.normal);
    // The diagonal of the n×n factor: every (n + 1)-th value.
    for d in ws.factor.iter_mut().step_by(n + 1) {
        *d += mu;
    }
    let Some(factor) = cholesky(ws.factor, n) else {
        return false;
    };
    for (h, g) in ws.step.iter_mut().zip(ws.gradient.iter()) {
        *h = -g;
    }
    factor.solve_in_place(ws.step);
    ws.step.iter().all(|h| h.is_finite())
}

/// σ_min(J) = √λ_min(JᵀJ) from `normal` = JᵀJ, factored into `factor`: the cheap lower
/// bound when it clears `threshold`, else the inverse-iteration estimate; 0 when JᵀJ is
/// not numerically positive definite.
fn smallest_singular_value(normal: &[f64], factor: &mut [f64], n: usize, threshold: f64) -> f64 {
    factor.copy_from_slice(normal);
    let Some(factor) = cholesky(factor, n) else {
        return 0.0;
    };
    // σ_min(J) = σ_min(L) for JᵀJ = L·Lᵀ.
    let bound = factor.singular_value_lower_bound();
    if bound >= threshold {
        return bound;
    }
    math::sqrt(factor.smallest_eigenvalue(SINGULARITY_ITERATIONS).max(0.0))
}

/// The Cholesky factorisation of the n×n matrix in `entries`, in place; `None` when it is
/// not numerically positive definite (or `entries` does not hold n×n values).
fn cholesky(entries: &mut [f64], n: usize) -> Option<Cholesky<RowMajor<&mut [f64]>>> {
    Cholesky::factor(RowMajor::new(entries, n).ok()?).ok()
}

/// The generated kernels of `M` behind [`Kinematics`].
#[derive(Debug, Clone, Copy, Default)]
pub struct MechanismKinematics<M, const N: usize, const A: usize, const P: usize>(
    core::marker::PhantomData<M>,
);

impl<M: Mechanism<N, A, P>, const N: usize, const A: usize, const P: usize> Kinematics
    for MechanismKinematics<M, N, A, P>
{
    fn dof(&self) -> usize {
        N
    }
    fn actuator_count(&self) -> usize {
        A
    }
    /// Slices of the wrong length give NaN (which the solver reports), never a panic.
    fn actuator_coordinates(&self, q: &[f64], coordinates: &mut [f64]) {
        match (
            <&[f64; N]>::try_from(q),
            <&mut [f64; A]>::try_from(&mut *coordinates),
        ) {
            (Ok(q), Ok(out)) => M::actuator_coordinates(q, out),
            _ => coordinates.fill(f64::NAN),
        }
    }
    fn wrapped(&self, i: usize) -> bool {
        M::WRAPPED.get(i).copied().unwrap_or(false)
    }
    fn actuator_jacobian(&self, q: &[f64], jacobian: &mut [f64]) {
        let mut j = [[0.0; N]; A];
        match <&[f64; N]>::try_from(q) {
            Ok(q) if jacobian.len() == N * A => {
                M::actuator_jacobian(q, &mut j);
                jacobian.copy_from_slice(j.as_flattened());
            }
            _ => jacobian.fill(f64::NAN),
        }
    }
}

/// Forward kinematics of a generated mechanism `M`: fixed sizes, the workspace on the
/// stack, allocation-free. A plain value: keep one beside the controller.
#[derive(Debug, Clone, Copy)]
pub struct ForwardKinematics<M, const N: usize, const A: usize, const P: usize> {
    /// Tolerances, limits, damping.
    pub options: FkOptions,
    kinematics: MechanismKinematics<M, N, A, P>,
}

impl<M: Mechanism<N, A, P>, const N: usize, const A: usize, const P: usize>
    ForwardKinematics<M, N, A, P>
{
    /// A solver with `options` (checked).
    pub fn new(options: FkOptions) -> Result<Self, FkError> {
        options.validate()?;
        Ok(Self {
            options,
            kinematics: MechanismKinematics(core::marker::PhantomData),
        })
    }

    /// q with L(q) = `measured`, from `start` (the previous period's q in a control loop,
    /// `M::HOME` without one).
    pub fn solve(&self, measured: &[f64; A], start: &[f64; N]) -> Result<FkSolution<N>, FkError> {
        let mut q = *start;
        let report = self.solve_in_place(measured, &mut q)?;
        Ok(FkSolution { q, report })
    }

    /// As [`ForwardKinematics::solve`], from and into `q` (see [`solve_in_place`] for what
    /// `q` holds after an error).
    pub fn solve_in_place(
        &self,
        measured: &[f64; A],
        q: &mut [f64; N],
    ) -> Result<FkReport, FkError> {
        let mut residual = [0.0; A];
        let mut trial_residual = [0.0; A];
        let mut jacobian = [[0.0; N]; A];
        let mut normal = [[0.0; N]; N];
        let mut factor = [[0.0; N]; N];
        let mut gradient = [0.0; N];
        let mut step = [0.0; N];
        let mut trial = [0.0; N];
        let mut workspace = Workspace {
            residual: &mut residual,
            trial_residual: &mut trial_residual,
            jacobian: jacobian.as_flattened_mut(),
            normal: normal.as_flattened_mut(),
            factor: factor.as_flattened_mut(),
            gradient: &mut gradient,
            step: &mut step,
            trial: &mut trial,
        };
        solve_in_place(&self.kinematics, measured, q, &self.options, &mut workspace)
    }
}

/// The guard of forward kinematics in a control loop ([`ForwardKinematics::solve_guarded`]):
/// the last safe q, the bounds, and the counts of what it refused.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FkGuard<const N: usize, const A: usize> {
    /// Largest plausible change of each measured actuator coordinate from one call to the
    /// next (m or rad); a larger jump is a spike. Default infinite (no check).
    pub max_jump: [f64; A],
    /// σ_min(J_r) under which the pose counts as too close to a singularity and is
    /// refused (raises [`FkOptions::singular_threshold`] when larger). Default 1e-3.
    pub singular_threshold: f64,
    last_q: Option<[f64; N]>,
    last_measured: Option<[f64; A]>,
    counts: crate::guard::GuardCounts,
}

impl<const N: usize, const A: usize> Default for FkGuard<N, A> {
    fn default() -> Self {
        Self {
            max_jump: [f64::INFINITY; A],
            singular_threshold: 1e-3,
            last_q: None,
            last_measured: None,
            counts: crate::guard::GuardCounts::default(),
        }
    }
}

impl<const N: usize, const A: usize> FkGuard<N, A> {
    /// The counts (`non_finite_measurement`, `spike`, `singular_pose`, `fk_rejected`).
    pub fn counts(&self) -> crate::guard::GuardCounts {
        self.counts
    }

    /// The last safe q, if any.
    pub fn last_safe(&self) -> Option<[f64; N]> {
        self.last_q
    }
}

/// What [`ForwardKinematics::solve_guarded`] gives: a q to use, and whether it is new.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GuardedFk<const N: usize> {
    /// The fresh solution, or the last safe q when `refused` is set.
    pub q: [f64; N],
    /// Why this call's measurement was refused (`None`: `q` is fresh).
    pub refused: Option<FkError>,
}

impl<M: Mechanism<N, A, P>, const N: usize, const A: usize, const P: usize>
    ForwardKinematics<M, N, A, P>
{
    /// [`ForwardKinematics::solve`] behind `guard`: from the last safe q (or `start` the
    /// first time), a non-finite measurement, a jump beyond `guard.max_jump`, a pose with
    /// σ_min(J_r) under the guard's threshold, an inconsistent or unconverged solve are
    /// refused and counted, and the last safe q is returned. Errors only while no q has
    /// been safe yet.
    pub fn solve_guarded(
        &self,
        measured: &[f64; A],
        start: &[f64; N],
        guard: &mut FkGuard<N, A>,
    ) -> Result<GuardedFk<N>, FkError> {
        use crate::guard::bump;
        let refusal = if let Some(index) = measured.iter().position(|x| !x.is_finite()) {
            bump(&mut guard.counts.non_finite_measurement);
            FkError::NonFinite {
                what: Quantity::Measured,
                index,
            }
        } else if let Some((index, jump)) = guard.last_measured.and_then(|last| {
            let changes = measured.iter().zip(&last).zip(&guard.max_jump);
            changes.enumerate().find_map(|(i, ((x, previous), max))| {
                let jump = x - previous;
                (!(jump.abs() <= *max)).then_some((i, jump))
            })
        }) {
            bump(&mut guard.counts.spike);
            FkError::Jump { index, jump }
        } else {
            let mut options = self.options;
            if guard.singular_threshold > options.singular_threshold {
                options.singular_threshold = guard.singular_threshold;
            }
            let solver = Self {
                options,
                kinematics: MechanismKinematics(core::marker::PhantomData),
            };
            let mut q = guard.last_q.unwrap_or(*start);
            match solver.solve_in_place(measured, &mut q) {
                Ok(_) => {
                    guard.last_q = Some(q);
                    guard.last_measured = Some(*measured);
                    return Ok(GuardedFk { q, refused: None });
                }
                Err(e @ FkError::Singular { .. }) => {
                    bump(&mut guard.counts.singular_pose);
                    e
                }
                Err(e @ (FkError::Inconsistent { .. } | FkError::NoConvergence { .. })) => {
                    bump(&mut guard.counts.fk_rejected);
                    e
                }
                Err(e) => return Err(e),
            }
        };
        match guard.last_q {
            Some(q) => Ok(GuardedFk {
                q,
                refused: Some(refusal),
            }),
            None => Err(refusal),
        }
    }
}
