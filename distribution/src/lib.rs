//! Redundant force distribution and the coordination matrices (paper Sections 3.2, 4.2).
//!
//! With J_r the actuator Jacobian (A×N) and τ_req = M·q̈ + c + G the generalised force a
//! motion needs, the actuator forces f satisfy J_rᵀ·f = τ_req: N equations, A unknowns.
//!
//! * Non-redundant forces (position actuators only, J_nr their N×N rows):
//!   f_nr = J_nr⁻ᵀ·τ_req — unique.
//! * Minimum-norm distribution: f_r = J_r·(J_rᵀ·J_r)⁻¹·τ_req (the pseudo-inverse).
//! * The paper's clipping of f_r to the limits (breaks the equality), and a bounded
//!   distribution that keeps J_rᵀ·f = τ_req exactly while that is feasible.
//! * Coordination: splitting J_rᵀ·f = J_dᵀ·τ_d + J_Rᵀ·τ_R (J_d the N position rows, J_R
//!   the R force rows), a change Δτ_R of the redundant forces changes the non-redundant
//!   ones by Δτ_d = −K_c·Δτ_R with K_c = J_d⁻ᵀ·J_Rᵀ (N×R). With the drive error
//!   e_d = τ_act − τ_des of the position drives, the correction after Δτ_R leaves
//!   e_d − K_c·Δτ_R; minimising ½‖e_d − K_c·Δτ_R‖²_We + ½‖Δτ_R‖²_Wu gives
//!   Δτ_R = K_sync·e_d, K_sync = (K_cᵀ·We·K_c + Wu)⁻¹·K_cᵀ·We (R×N).
//!
//! Singularities are typed errors carrying the smallest singular value, never NaN.
//! Everything here works on caller-owned fixed-size arrays and allocates nothing.
//!
//! The crate is `#![no_std]` (square roots from `libm`), so that the distribution and
//! coordination run on the same bare-metal targets as the generated kernels; the default
//! `std` feature only adds the `std::error::Error` impls. The small dense factorisations it
//! solves with are in [`linalg`]. `parakin-runtime` re-exports the crate as
//! `parakin_runtime::distribution`.
#![no_std]
#![deny(missing_docs)]
// No panics on user input: no unwrap, expect or unchecked index outside tests.
#![cfg_attr(
    not(test),
    warn(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)
)]
// Index loops mirror the matrix equations they implement.
#![allow(clippy::needless_range_loop)]
// `!(x >= threshold)` is deliberate: it is true for NaN, which must fail the check.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

#[cfg(feature = "std")]
extern crate std;

mod bounded;
mod dims;
mod distributor;
mod error;
mod factor;
pub mod fixed;
pub mod linalg;
mod minimum_norm;
mod non_redundant;
mod partition;
mod settings;
mod synchronous;

pub use crate::bounded::{MAX_REDUNDANCY, bounded_forces};
pub use crate::dims::Dims;
pub use crate::distributor::Distributor;
pub use crate::error::DistributionError;
pub use crate::minimum_norm::{clip_to_limits, minimum_norm_forces};
pub use crate::non_redundant::{
    coordination_matrix, non_redundant_and_coordination, non_redundant_forces,
};
pub use crate::partition::Partition;
pub use crate::settings::DistributionSettings;
pub use crate::synchronous::synchronous_gain;

#[cfg(test)]
mod tests;
