//! The errors of a run of the experiment ([`ExperimentError`]) and of an identification
//! ([`IdentificationError`]), in one module because each can carry the other: a run of
//! the identified model fails when its identification does, and an identification fails
//! when its recording run does. Both are re-exported where they are used
//! (`crate::experiment`, `crate::identification`); this module knows neither.

use crate::plant::{ParameterError, PlantError};
use parakin_runtime::RolesError;
use parakin_runtime::distribution::DistributionError;

/// Why a run failed.
#[derive(Debug, Clone, PartialEq)]
pub enum ExperimentError {
    /// The plan could not be computed (singular configuration).
    Plan(DistributionError),
    /// The plant failed (diverged, bad input).
    Plant(PlantError),
    /// Bad scenario parameters.
    Parameters(ParameterError),
    /// The identification of the plant for [`Strategy::IdentifiedModel`](parakin_runtime::Strategy::IdentifiedModel) failed.
    Identification(Box<IdentificationError>),
    /// The mechanism's roles do not fit the controller.
    Roles(RolesError),
    /// A dense solve failed ([`crate::dense`]).
    Dense(String),
}

impl std::fmt::Display for ExperimentError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ExperimentError::Plan(e) => write!(f, "plan: {e}"),
            ExperimentError::Plant(e) => write!(f, "plant: {e}"),
            ExperimentError::Parameters(e) => write!(f, "scenario: {e}"),
            ExperimentError::Identification(e) => write!(f, "identification: {e}"),
            ExperimentError::Roles(e) => write!(f, "controller: {e}"),
            ExperimentError::Dense(e) => write!(f, "linear algebra: {e}"),
        }
    }
}

impl std::error::Error for ExperimentError {}

impl From<RolesError> for ExperimentError {
    fn from(e: RolesError) -> Self {
        ExperimentError::Roles(e)
    }
}

impl From<DistributionError> for ExperimentError {
    fn from(e: DistributionError) -> Self {
        ExperimentError::Plan(e)
    }
}
impl From<PlantError> for ExperimentError {
    fn from(e: PlantError) -> Self {
        ExperimentError::Plant(e)
    }
}
impl From<ParameterError> for ExperimentError {
    fn from(e: ParameterError) -> Self {
        ExperimentError::Parameters(e)
    }
}

/// Why an identification failed.
#[derive(Debug, Clone, PartialEq)]
pub enum IdentificationError {
    /// The excitation search failed.
    Excitation {
        /// What went wrong.
        reason: &'static str,
    },
    /// The regressor has too few independent columns or rows.
    Rank {
        /// The rank found.
        rank: usize,
    },
    /// A faer decomposition failed.
    Solver(String),
    /// The measured signals could not be turned into a motion.
    Signal {
        /// What went wrong.
        reason: &'static str,
    },
    /// The closed-loop run failed.
    Experiment(ExperimentError),
    /// A series or a row does not hold as many values as the others or the layout need.
    Length {
        /// Which series or row.
        what: &'static str,
        /// The length needed.
        expected: usize,
        /// Its length.
        found: usize,
    },
    /// An index (a column of the layout, an actuator) is past the values it indexes.
    Index {
        /// What is indexed.
        what: &'static str,
        /// The index.
        index: usize,
        /// How many values there are.
        len: usize,
    },
}

impl std::fmt::Display for IdentificationError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            IdentificationError::Excitation { reason } => write!(f, "excitation: {reason}"),
            IdentificationError::Rank { rank } => {
                write!(f, "the regressor has rank {rank}, too low to solve")
            }
            IdentificationError::Solver(e) => write!(f, "faer: {e}"),
            IdentificationError::Signal { reason } => write!(f, "signals: {reason}"),
            IdentificationError::Experiment(e) => write!(f, "run: {e}"),
            IdentificationError::Length {
                what,
                expected,
                found,
            } => write!(f, "{what}: {found} values where {expected} are needed"),
            IdentificationError::Index { what, index, len } => {
                write!(f, "{what}: index {index} past the {len} values")
            }
        }
    }
}

impl std::error::Error for IdentificationError {}

impl<E: Into<ExperimentError>> From<E> for IdentificationError {
    fn from(e: E) -> Self {
        IdentificationError::Experiment(e.into())
    }
}
