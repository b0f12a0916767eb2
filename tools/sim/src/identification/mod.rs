//! Identification of the plant from its sensors: the inertial parameters (as their
//! identifiable combinations, the base parameters) and the rotor inertia, viscous and
//! Coulomb friction of every drive.
//!
//! The steps, each in the submodule named (their items re-exported here):
//!
//! 1. [`excitation`]: a periodic finite Fourier trajectory inside the ranges whose
//!    coefficients minimise the condition number of the stacked base regressor;
//! 2. [`record`] ([`recording`]): the excitation runs on the plant under the force–position
//!    hybrid controller, and only what its sensors report (the
//!    [`Measurement`](parakin_runtime::Measurement): encoder drive
//!    positions, force sensors, motor-current estimates, with their noise) and the
//!    controller's own commands are kept;
//! 3. [`estimate_motion`] ([`motion`], [`signal`]): q from the drive positions by Gauss–Newton on L(q),
//!    then q, q̇, q̈, the motor velocities and accelerations, the forces and the commands
//!    through one zero-phase Fourier low-pass with exact derivatives;
//! 4. [`identify`] ([`estimate`], [`regression`]): the stacked least-squares problem solved with faer (QR
//!    with column pivoting for the base parameters and the estimate, the thin SVD for the
//!    standard deviations), weighted per coordinate by the residual of a first, unweighted
//!    solve, with the spec's base parameters as a prior of their own size
//!    ([`Options::prior_relative`]): the maximum a posteriori estimate, which keeps what
//!    the data determine and leaves what they barely see at the spec's values;
//! 5. [`consistency`]: the split of the base parameters into the column values nearest the
//!    spec's, checked for physical consistency and projected where they are not;
//! 6. [`prediction_error`] ([`estimate`]): the prediction error of the identified model on a second
//!    trajectory.
//!
//! [`model`] runs the steps end to end and builds the controllers' model from them
//! ([`identify_plant`], [`identified_model`]); [`report`] is one identification as
//! `parakin identify` reports it; [`options`] holds what all of them are set up with.
//! This module has no code of its own: each submodule builds on those of the steps before
//! it, on the plant run of the scenario it records on (`crate::scenario`) and on the
//! errors (`crate::error`), never on this one, and the experiment builds on them.
//!
//! **Correlated rows.** The rows are taken every `row_step` (10 ms), much closer than the
//! low-pass's independent samples (1/(2·f_c) apart), so the residual's noise is correlated
//! between neighbouring rows; the standard deviations are inflated by
//! √(1/(2·f_c·row_step)) to count the independent samples only.
//!
//! The plant's true parameters and state are never read here except by [`truth`], which
//! the report uses for its `truth_error` and nothing else.

pub mod consistency;
pub mod excitation;
pub mod model;
pub mod regression;
pub mod report;
pub mod signal;

pub mod estimate;
pub mod motion;
pub mod options;
pub mod recording;

pub use crate::error::IdentificationError;
pub use estimate::{
    Identified, PredictionError, column_values, full_parameters, identify, predicted_drive_forces,
    prediction_error,
};
pub use excitation::{Excitation, ExcitationOptions, FourierTrajectory};
pub use model::{PlantIdentification, identified_model, identify_plant};
pub use motion::{EstimatedMotion, cutoff, estimate_motion};
pub use options::Options;
pub use recording::{Record, Truth, record, truth};
pub use regression::{ColumnLayout, Fit};
