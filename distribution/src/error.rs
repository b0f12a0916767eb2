//! [`DistributionError`]: why a distribution could not be computed.

use crate::linalg::LinalgError;

/// Why a distribution could not be computed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DistributionError {
    /// J_nr (the position actuators' rows) is singular: smallest singular value
    /// `sigma_min` under the threshold.
    SingularNonRedundant {
        /// Estimated smallest singular value of J_nr.
        sigma_min: f64,
    },
    /// J_r has lost rank: the smallest singular value of J_r (√ of J_rᵀ·J_r's smallest
    /// eigenvalue) is under the threshold.
    SingularRedundant {
        /// Estimated smallest singular value of J_r.
        sigma_min: f64,
    },
    /// No forces within the limits satisfy J_rᵀ·f = τ_req.
    Infeasible,
    /// The mechanism's roles do not give N position and A − N force actuators.
    Partition {
        /// Number of position actuators found.
        position: usize,
        /// Number of coordinates.
        dof: usize,
    },
    /// A weight is not positive, or another numerical failure.
    Numerical(LinalgError),
    /// A weight of We or Wu is not positive and finite.
    BadWeight,
    /// An input (J_r or τ_req) holds a NaN or an infinity: nothing is computed from it.
    NonFinite {
        /// `"J_r"` or `"tau_req"`.
        what: &'static str,
        /// The index of the first non-finite value (row-major for J_r).
        index: usize,
    },
    /// A slice is shorter than the dimensions need, or an actuator index is not below
    /// the actuator count.
    Length {
        /// Which slice: `"J_r"`, `"tau_req"`, `"f"`, `"K_c"`, `"limits"`, `"position"`, ...
        what: &'static str,
        /// The length (or, for an index list, the bound) the dimensions need.
        needed: usize,
        /// The slice's length (or the offending index).
        len: usize,
    },
}

impl core::fmt::Display for DistributionError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            DistributionError::SingularNonRedundant { sigma_min } => write!(
                f,
                "non-redundant Jacobian J_nr is near-singular (smallest singular value {sigma_min:e})"
            ),
            DistributionError::SingularRedundant { sigma_min } => write!(
                f,
                "actuator Jacobian J_r has lost rank (smallest singular value {sigma_min:e})"
            ),
            DistributionError::Infeasible => write!(
                f,
                "no actuator forces within the limits produce the required generalised force"
            ),
            DistributionError::Partition { position, dof } => write!(
                f,
                "{position} position actuators for {dof} coordinates: J_nr is not square"
            ),
            DistributionError::Numerical(e) => write!(f, "numerical failure: {e}"),
            DistributionError::BadWeight => write!(f, "weights must be positive and finite"),
            DistributionError::NonFinite { what, index } => {
                write!(f, "{what}: value {} is not finite", index + 1)
            }
            DistributionError::Length { what, needed, len } => {
                write!(f, "{what}: {len} where the dimensions need {needed}")
            }
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for DistributionError {}

impl From<LinalgError> for DistributionError {
    fn from(e: LinalgError) -> Self {
        DistributionError::Numerical(e)
    }
}
