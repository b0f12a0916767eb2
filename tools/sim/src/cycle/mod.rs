//! The kernel cycle — everything the distribution and coordination need from the kernels at
//! one state (q, q̇, q̈) — in three implementations that compute the same set:
//!
//! * [`kernel_cycle`]: the compiled kernels of a generated mechanism and the fixed-size
//!   distribution, into a caller-owned [`KernelCycle`]; allocation-free (the controllers'
//!   own, from `parakin-runtime`, re-exported here);
//! * [`InterpretedCycle`]: the same expression graph interpreted at run time (the codegen
//!   tape, preallocated registers), for any spec; allocation-free after construction;
//! * [`naive::NaiveModel`]: a straightforward implementation with nalgebra's dynamic
//!   matrices and finite-difference Jacobians, the baseline of the benchmarks.
//!
//! The set is exactly L, J_r, J̇_r·q̇, M, c, G, τ_req = M·q̈ + c + G, f_nr = J_nr⁻ᵀ·τ_req,
//! f_r = J_r·(J_rᵀ·J_r)⁻¹·τ_req (unclipped), K_c = J_d⁻ᵀ·J_Rᵀ and
//! K_sync = (K_cᵀ·We·K_c + Wu)⁻¹·K_cᵀ·We, with the planner's inertial parameters and
//! weights. (`parakin_runtime::Planner::plan` builds the controllers' plan on it: it adds
//! the actuator rates and accelerations and the clipping.)

mod interpreted;
pub mod naive;

pub use interpreted::{InterpretedCycle, TapeKernel};

pub use parakin_runtime::{KernelCycle, kernel_cycle};

use parakin_runtime::{Planner, SeededStates, State};

/// The reference robot's kernel cycle type.
pub type ReferenceCycle = KernelCycle<
    { parakin_generated::three_platform::DOF },
    { parakin_generated::three_platform::ACTUATORS },
    { parakin_generated::three_platform::REDUNDANT },
>;

/// The reference robot's planner type (nominal parameters, We = I, Wu = 1e-3·I).
pub type ReferencePlanner = Planner<
    parakin_generated::three_platform::ThreePlatform,
    { parakin_generated::three_platform::DOF },
    { parakin_generated::three_platform::ACTUATORS },
    { parakin_generated::three_platform::PARAMETERS },
    { parakin_generated::three_platform::REDUNDANT },
>;

/// The first `count` [`SeededStates`] of a mechanism with coordinate ranges `ranges` from
/// `seed` (the benchmarks' and `parakin bench`'s inputs).
pub fn seeded_states<const N: usize>(
    ranges: &[[f64; 2]; N],
    seed: u64,
    count: usize,
) -> Vec<State<N>> {
    SeededStates::new(ranges, seed).take(count).collect()
}

#[cfg(test)]
mod tests;
