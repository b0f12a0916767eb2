//! The plant's failures ([`PlantError`]): `Copy` and allocation-free, so that the step can
//! return one.

use parakin_runtime::DriveError;

/// A failure of the plant. `Copy` and allocation-free, so the step can return it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PlantError {
    /// A drive of the configuration is unusable.
    InvalidDrive {
        /// The actuator.
        actuator: usize,
        /// What is wrong.
        reason: &'static str,
    },
    /// Another configuration value is unusable.
    InvalidConfig {
        /// What is wrong.
        reason: &'static str,
    },
    /// A non-finite input: an initial state, pre-load force or torque command.
    NonFiniteInput {
        /// Which input.
        what: &'static str,
        /// Its index.
        index: usize,
    },
    /// The control period is not finite and > 0.
    InvalidPeriod {
        /// The period, s.
        dt: f64,
    },
    /// The mass matrix is not positive definite (LDLᵀ pivot D_index = `pivot`, the value a
    /// Cholesky factorisation would take the square root of).
    MassMatrix {
        /// Plant time at the start of the failing substep, s.
        t: f64,
        /// Row of the failing pivot.
        index: usize,
        /// Its value.
        pivot: f64,
    },
    /// The state became non-finite; the plant is left at its last finite substep.
    Diverged {
        /// Plant time at the start of the failing substep, s.
        t: f64,
        /// The failing substep within the control period.
        substep: usize,
    },
}

impl std::fmt::Display for PlantError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PlantError::InvalidDrive { actuator, reason } => {
                write!(f, "drive of actuator #{}: {reason}", actuator + 1)
            }
            PlantError::InvalidConfig { reason } => write!(f, "plant configuration: {reason}"),
            PlantError::NonFiniteInput { what, index } => {
                write!(f, "non-finite {what} at index {index}")
            }
            PlantError::InvalidPeriod { dt } => write!(f, "control period {dt} s is not > 0"),
            PlantError::MassMatrix { t, index, pivot } => write!(
                f,
                "mass matrix not positive definite at t = {t} s (pivot {index} = {pivot:e})"
            ),
            PlantError::Diverged { t, substep } => {
                write!(f, "plant diverged at t = {t} s (substep {substep})")
            }
        }
    }
}

impl std::error::Error for PlantError {}

impl From<DriveError> for PlantError {
    fn from(e: DriveError) -> Self {
        match e {
            DriveError::InvalidDrive { actuator, reason } => {
                PlantError::InvalidDrive { actuator, reason }
            }
            DriveError::InvalidConfig { reason } => PlantError::InvalidConfig { reason },
        }
    }
}
