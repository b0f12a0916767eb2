//! [`FkError`], why forward kinematics gave no q, and the [`Quantity`] it is about.

use parakin_distribution::linalg::MAX_DIM;

use super::report::FkReport;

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
    /// A buffer of the [`Workspace`](super::Workspace).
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
        /// [`FkOptions::singular_threshold`](super::FkOptions::singular_threshold).
        threshold: f64,
        /// The iteration's end.
        report: FkReport,
    },
    /// The iteration settled but the residual stays above the consistency tolerance: no q
    /// produces these actuator coordinates.
    Inconsistent {
        /// [`FkOptions::consistency_tolerance`](super::FkOptions::consistency_tolerance).
        tolerance: f64,
        /// The iteration's end; `report.residual` is the least-squares residual.
        report: FkReport,
    },
    /// A measured coordinate jumped by more than
    /// [`FkGuard::max_jump`](super::FkGuard::max_jump) since the last accepted measurement.
    Jump {
        /// The actuator (0-based).
        index: usize,
        /// The jump (units of L).
        jump: f64,
    },
    /// No tolerance was met within
    /// [`FkOptions::max_iterations`](super::FkOptions::max_iterations) trial steps.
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
