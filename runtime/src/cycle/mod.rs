//! The kernel cycle — everything the distribution and coordination need from the kernels at
//! one state (q, q̇, q̈) — in three implementations that compute the same set:
//!
//! * [`kernel_cycle`]: the compiled kernels of a generated [`Mechanism`] and the fixed-size
//!   distribution, into a caller-owned [`KernelCycle`]; allocation-free;
//! * [`InterpretedCycle`]: the same expression graph interpreted at run time (the codegen
//!   tape, preallocated registers), for any spec; allocation-free after construction;
//! * [`naive::NaiveModel`]: a straightforward implementation with nalgebra's dynamic
//!   matrices and finite-difference Jacobians, the baseline of the benchmarks.
//!
//! The set is exactly L, J_r, M, c, G, τ_req = M·q̈ + c + G, f_nr = J_nr⁻ᵀ·τ_req,
//! f_r = J_r·(J_rᵀ·J_r)⁻¹·τ_req (unclipped), K_c = J_d⁻ᵀ·J_Rᵀ and
//! K_sync = (K_cᵀ·We·K_c + Wu)⁻¹·K_cᵀ·We, with the planner's inertial parameters and
//! weights. ([`crate::control::Planner::plan`] evaluates a similar set for the controllers:
//! it adds J̇_r·q̇ and the clipping and takes τ_req from `inverse_dynamics`.)

mod interpreted;
pub mod naive;

pub use interpreted::{InterpretedCycle, TapeKernel};

use crate::control::Planner;
use crate::distribution::{
    Dims, DistributionError, minimum_norm_forces, non_redundant_and_coordination, synchronous_gain,
};
use crate::trajectory::State;
use parakin_generated::Mechanism;

/// The outputs of one kernel cycle of a mechanism with N coordinates, A actuators and
/// R = A − N redundant ones. Matrices are row-major arrays.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KernelCycle<const N: usize, const A: usize, const R: usize> {
    /// Actuator coordinates L(q).
    pub l: [f64; A],
    /// Actuator Jacobian J_r (A×N).
    pub jr: [[f64; N]; A],
    /// Mass matrix M (N×N).
    pub m: [[f64; N]; N],
    /// Coriolis and centrifugal forces c = C·q̇.
    pub c: [f64; N],
    /// Gravity forces G.
    pub g: [f64; N],
    /// τ_req = M·q̈ + c + G.
    pub tau_req: [f64; N],
    /// f_nr = J_nr⁻ᵀ·τ_req (the position actuators alone).
    pub f_nr: [f64; N],
    /// f_r = J_r·(J_rᵀ·J_r)⁻¹·τ_req (minimum norm, not clipped).
    pub f_r: [f64; A],
    /// K_c = J_d⁻ᵀ·J_Rᵀ (N×R).
    pub kc: [[f64; R]; N],
    /// K_sync = (K_cᵀ·We·K_c + Wu)⁻¹·K_cᵀ·We (R×N).
    pub ksync: [[f64; N]; R],
}

impl<const N: usize, const A: usize, const R: usize> KernelCycle<N, A, R> {
    /// All zeros.
    pub const fn zeros() -> Self {
        Self {
            l: [0.0; A],
            jr: [[0.0; N]; A],
            m: [[0.0; N]; N],
            c: [0.0; N],
            g: [0.0; N],
            tau_req: [0.0; N],
            f_nr: [0.0; N],
            f_r: [0.0; A],
            kc: [[0.0; R]; N],
            ksync: [[0.0; N]; R],
        }
    }
}

impl<const N: usize, const A: usize, const R: usize> Default for KernelCycle<N, A, R> {
    fn default() -> Self {
        Self::zeros()
    }
}

/// The kernel cycle of mechanism `M` at `state` with `planner`'s roles, singularity
/// threshold, inertial parameters and weights, into `out`: the kernels by
/// [`Mechanism::dynamics_cycle`], then f_nr and K_c from one factorisation of J_nr, f_r and
/// K_sync. Allocates nothing.
///
/// Errors are the distribution's (a singular J_nr or J_r, a bad weight); `out` is then
/// partly written.
pub fn kernel_cycle<M, const N: usize, const A: usize, const P: usize, const R: usize>(
    planner: &Planner<M, N, A, P, R>,
    state: &State<N>,
    out: &mut KernelCycle<N, A, R>,
) -> Result<(), DistributionError>
where
    M: Mechanism<N, A, P>,
{
    let (q, qd, qdd) = (&state.q, &state.qd, &state.qdd);
    let params = &planner.parameters;
    // L, J_r, M, c, G and τ_req in one generated call that shares their common work.
    M::dynamics_cycle(
        q,
        qd,
        qdd,
        params,
        &mut out.l,
        &mut out.jr,
        &mut out.m,
        &mut out.c,
        &mut out.g,
        &mut out.tau_req,
    );
    let partition = &planner.distributor.partition;
    let dims = Dims {
        actuators: A,
        dof: N,
        position: &partition.position,
        force: &partition.force,
    };
    let settings = &planner.distributor.settings;
    let jr = out.jr.as_flattened();
    non_redundant_and_coordination(
        jr,
        &dims,
        &out.tau_req,
        settings,
        &mut out.f_nr,
        out.kc.as_flattened_mut(),
    )?;
    minimum_norm_forces(jr, &dims, &out.tau_req, settings, &mut out.f_r)?;
    synchronous_gain(
        out.kc.as_flattened(),
        &planner.we,
        &planner.wu,
        out.ksync.as_flattened_mut(),
    )
}

/// The reference robot's kernel cycle type.
pub type ReferenceCycle = KernelCycle<
    { parakin_generated::three_platform::DOF },
    { parakin_generated::three_platform::ACTUATORS },
    { parakin_generated::three_platform::ACTUATORS - parakin_generated::three_platform::DOF },
>;

/// The reference robot's planner type (nominal parameters, We = I, Wu = 1e-3·I).
pub type ReferencePlanner = Planner<
    parakin_generated::three_platform::ThreePlatform,
    { parakin_generated::three_platform::DOF },
    { parakin_generated::three_platform::ACTUATORS },
    { parakin_generated::three_platform::PARAMETERS },
    { parakin_generated::three_platform::ACTUATORS - parakin_generated::three_platform::DOF },
>;

/// `count` seeded states of a mechanism with coordinate ranges `ranges`: q uniform in the
/// ranges, q̇ in ±0.5 and q̈ in ±1 per component (the benchmarks' and `parakin bench`'s
/// inputs; the same seed gives the same states on every platform).
pub fn seeded_states<const N: usize>(
    ranges: &[[f64; 2]; N],
    seed: u64,
    count: usize,
) -> Vec<State<N>> {
    let mut rng = crate::plant::SplitMix64::new(seed);
    (0..count)
        .map(|_| {
            let q = core::array::from_fn(|i| {
                let [lo, hi] = ranges[i];
                lo + (hi - lo) * rng.uniform()
            });
            let qd = core::array::from_fn(|_| rng.uniform() - 0.5);
            let qdd = core::array::from_fn(|_| 2.0 * rng.uniform() - 1.0);
            State { q, qd, qdd }
        })
        .collect()
}

#[cfg(test)]
mod tests;
