//! The force–position hybrid controller: the paper's five strategies (Sections 4–5) and a
//! sixth that controls with an identified model, on a servo layer every strategy shares.
//!
//! * [`servo`]: each drive's model feed-forward and the position drives' PI cascades;
//! * [`force`]: the force branches' PID (fixed gains or a network's);
//! * [`coordination`]: the redistribution Δτ_R between the redundant and the position
//!   drives;
//! * [`friction`]: the online estimate of a drive's unknown Coulomb friction;
//! * [`watchdog`]: the fall-back to a safe law when a drive's tracking or saturation
//!   persists;
//! * [`strategy`]: what each strategy runs on top ([`Law`]);
//! * [`gains`]: every loop's gains per actuator, by the paper's rule or synthesised from
//!   the spec ([`crate::tuning`]);
//! * [`controller`]: [`HybridController`], which runs them each period.
//!
//! The strategies differ in the force drives' set-point and force loop:
//!
//! 1. `ForcePositionHybrid`: open-loop force feed-forward, F_set = F_des; the force
//!    drives get the servo's velocity damping τ = τ_ff + K_d,drive·(L̇_d/r − ω), which damps
//!    the motor–drivetrain mode; no position loop.
//! 2. `ActiveInternalForce`: + the force PID on the measured force error
//!    e_f = F_set − F_meas.
//! 3. `SynchronousCoordination`: + the set-point moves by Δτ_R ([`coordination`]).
//! 4. `NnActiveInternalForce`: strategy 2 with K_p, K_i, K_d given each period by a 3–4–3
//!    network per branch (inputs F_des, F_meas, e_f scaled), trained online on ½·e_f² with
//!    ∂e_f/∂u ≈ −1 (more command, more force).
//! 5. `NnSynchronousCoordination`: strategy 3 with Δτ_R,j scaled by λ_j ∈ (0, λ_max) from a
//!    5–10–2 network on the scaled e_d, trained online on ½·‖e_d‖² with ∂e_d/∂Δτ_R = −K_c.
//! 6. `IdentifiedModel`: strategy 3's loops on top of a model identified from the plant's
//!    sensors: the caller passes a `Planner` whose `parameters` are the identified π and a
//!    `DriveSet` of the identified drives (see `parakin_sim::identification`).
//!
//! Every strategy runs behind the guards of [`crate::guard`]: rejected readings hold the
//! drive's feedback, the commands respect the drives' force and torque limits with
//! anti-windup in every integrator, a diverging network falls back to the fixed gains, and
//! the watchdog falls back to the safe law.

pub mod config;
pub mod controller;
pub mod coordination;
pub mod force;
pub mod friction;
pub mod gains;
pub mod servo;
pub mod strategy;
pub mod watchdog;

pub use config::{ControlConfig, CoordinationUpdate, ForcePidForm};
pub use controller::{Controller, HybridController, RolesError};
pub use gains::{AxisGains, Gains};
pub use strategy::{Coordination, ForceLoop, Law, Strategy};
