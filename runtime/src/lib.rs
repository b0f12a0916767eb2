//! parakin's controllers: what a user embeds beside the generated kernels in a 1 kHz loop.
//!
//! * [`Planner`] evaluates the plan of a period at the desired state — the kernel cycle
//!   ([`kernel_cycle`]: L, J_r, M, c, G, τ_req, the distribution f_nr and f_r, K_c and
//!   K_sync), J̇_r·q̇ and the clipping of the forces to the limits;
//! * [`HybridController`] ([`control`]) turns the plan and a [`Measurement`] into motor
//!   torque commands, with one of the five [`Strategy`]s of the paper (force–position
//!   hybrid, active internal force regulation and its BP-network PID, synchronous
//!   coordination and its network weights) or the identified model's, on a shared servo
//!   layer ([`DriveSet`]: the drives' conversions) and a watchdog;
//! * [`tuning`] synthesises every loop's gains from the spec ([`ControlConfig::synthesise`])
//!   and computes the stability margins of each drive's sampled loops;
//! * [`Network`] is the back-propagation network of the paper's Section 5;
//! * [`ForwardKinematics`] recovers q from the measured coordinates of all actuators
//!   (damped Gauss–Newton from the previous period's q), with typed errors for singular
//!   poses and inconsistent measurements;
//! * the [`guard`]s: non-finite, spiking and frozen readings, singular plans and poses,
//!   force and torque limits with anti-windup, diverging networks — handled without a
//!   panic and counted in [`GuardCounts`].
//!
//! Everything is generic over any generated mechanism (`parakin_kernel::Mechanism`),
//! `no_std` without the default `std` feature, and allocation-free: a controller and a
//! planner are plain values of fixed size, and `plan` and `update` allocate nothing.
#![cfg_attr(not(feature = "std"), no_std)]
#![deny(missing_docs)]
// No panics on user input: no unwrap, expect or unchecked index outside tests.
#![cfg_attr(
    not(test),
    warn(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)
)]
// `!(x >= threshold)` is deliberate: it is true for NaN, which must fail the check.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod control;
pub mod cycle;
pub mod drive;
pub mod forward_kinematics;
pub mod guard;
pub mod measurement;
pub mod network;
pub mod plan;
mod planner;
pub mod rng;
pub mod state;
pub mod tuning;

pub use control::{
    AxisGains, ControlConfig, Controller, CoordinationUpdate, ForcePidForm, Gains,
    HybridController, RolesError, Strategy,
};
pub use cycle::{KernelCycle, kernel_cycle};
pub use drive::{DriveError, DriveModel, DriveSet};
pub use forward_kinematics::{
    FkError, FkGuard, FkOptions, FkReport, FkSolution, ForwardKinematics, GuardedFk, Kinematics,
    MechanismKinematics,
};
pub use guard::{GuardConfig, GuardCounts, MeasurementScreen};
pub use measurement::Measurement;
pub use network::Network;
pub use parakin_distribution as distribution;
pub use parakin_kernel::{Mechanism, Role};
pub use plan::{Plan, PlanGuard, Planner};
pub use rng::SplitMix64;
pub use state::{SeededStates, State};
