//! The kernel cycle — everything the distribution and coordination need from the compiled
//! kernels at one state (q, q̇, q̈) — into a caller-owned [`KernelCycle`], allocation-free.
//!
//! The set is exactly L, J_r, J̇_r·q̇, M, c, G, τ_req = M·q̈ + c + G, f_nr = J_nr⁻ᵀ·τ_req,
//! f_r = J_r·(J_rᵀ·J_r)⁻¹·τ_req (unclipped), K_c = J_d⁻ᵀ·J_Rᵀ and
//! K_sync = (K_cᵀ·We·K_c + Wu)⁻¹·K_cᵀ·We, with the planner's inertial parameters and
//! weights. ([`crate::Planner::plan`] builds the controllers' plan on it: it adds the
//! actuator rates and accelerations and the clipping.) The tools crate `parakin-sim` has
//! the same set interpreted and naive, as baselines.

use crate::planner::Planner;
use crate::state::State;
use parakin_distribution::DistributionError;
use parakin_distribution::fixed::cycle_forces;
use parakin_kernel::Mechanism;

/// The outputs of one kernel cycle of a mechanism with N coordinates, A actuators and
/// R = A − N redundant ones. Matrices are row-major arrays.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KernelCycle<const N: usize, const A: usize, const R: usize> {
    /// Actuator coordinates L(q).
    pub l: [f64; A],
    /// Actuator Jacobian J_r (A×N).
    pub jr: [[f64; N]; A],
    /// J̇_r·q̇ (A).
    pub jdot_qd: [f64; A],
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
            jdot_qd: [0.0; A],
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
/// [`Mechanism::dynamics_cycle`], then f_nr, K_c, f_r and K_sync by the distribution
/// specialised to the mechanism's sizes ([`cycle_forces`]: one factorisation of J_nr in the
/// planner's pivot order, an R×R system for f_r and one for K_sync). Allocates nothing.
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
    // L, J_r, J̇_r·q̇, M, c, G and τ_req in one generated call that shares their common work.
    M::dynamics_cycle(
        q,
        qd,
        qdd,
        params,
        &mut out.l,
        &mut out.jr,
        &mut out.jdot_qd,
        &mut out.m,
        &mut out.c,
        &mut out.g,
        &mut out.tau_req,
    );
    // f_nr, K_c, f_r and K_sync on the mechanism's fixed sizes.
    cycle_forces(
        &out.jr,
        &out.tau_req,
        &planner.distributor.partition,
        &planner.distributor.pivots,
        &planner.distributor.settings,
        &planner.we,
        &planner.wu,
        &mut out.f_nr,
        &mut out.kc,
        &mut out.f_r,
        &mut out.ksync,
    )
}
