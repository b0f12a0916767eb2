//! The Levenberg–Marquardt iteration, written once: [`solve_in_place`] on a [`Kinematics`]
//! with a caller-owned [`Workspace`].

use parakin_distribution::linalg::{Cholesky, MAX_DIM, RowMajor};
use parakin_kernel::math;

use super::error::{FkError, Quantity};
use super::kinematics::Kinematics;
use super::options::FkOptions;
use super::report::FkReport;

/// Inverse-iteration steps of the singular-value estimate (when the cheap bound fails).
const SINGULARITY_ITERATIONS: usize = 6;

/// The solver's scratch, caller-owned: N coordinates, A actuators.
#[derive(Debug)]
pub struct Workspace<'a> {
    /// r = L(q) − L_meas (A).
    pub(super) residual: &'a mut [f64],
    /// r at the trial q + h (A).
    pub(super) trial_residual: &'a mut [f64],
    /// J_r (A×N).
    pub(super) jacobian: &'a mut [f64],
    /// JᵀJ (N×N).
    pub(super) normal: &'a mut [f64],
    /// Cholesky factor of JᵀJ + μI (N×N).
    pub(super) factor: &'a mut [f64],
    /// g = Jᵀr (N).
    pub(super) gradient: &'a mut [f64],
    /// h (N).
    pub(super) step: &'a mut [f64],
    /// q + h (N).
    pub(super) trial: &'a mut [f64],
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

/// Solves L(q) = `measured` for q by Levenberg–Marquardt (see the [module](super) docs),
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
