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

pub mod fixed;
pub mod linalg;

use crate::linalg::{Cholesky, LinalgError, Lu, MAX_DIM, RowMajor};

/// A factorisation's storage here: the first n·n values of a `MAX_DIM²` scratch array.
type Scratch<'a> = RowMajor<&'a mut [f64]>;

/// Inverse-iteration steps of the singularity estimates.
const SINGULARITY_ITERATIONS: usize = 6;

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

/// Which actuators are position-controlled (the N rows of J_d = J_nr) and which are
/// force-controlled (the R rows of J_R), in actuator order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Partition<const N: usize, const R: usize> {
    /// Indices of the position actuators.
    pub position: [usize; N],
    /// Indices of the force actuators.
    pub force: [usize; R],
}

impl<const N: usize, const R: usize> Partition<N, R> {
    /// The partition given by `force_controlled[i]` for each actuator.
    // `p` counts the position actuators (exactly N, checked) and `r` the force ones
    // (exactly N + R − N = R): each index is below its array's length.
    #[allow(clippy::indexing_slicing)]
    pub fn from_roles(force_controlled: &[bool]) -> Result<Self, DistributionError> {
        let position_count = force_controlled.iter().filter(|f| !**f).count();
        if position_count != N || force_controlled.len() != N + R {
            return Err(DistributionError::Partition {
                position: position_count,
                dof: N,
            });
        }
        let mut position = [0; N];
        let mut force = [0; R];
        let (mut p, mut r) = (0, 0);
        for (i, &is_force) in force_controlled.iter().enumerate() {
            if is_force {
                force[r] = i;
                r += 1;
            } else {
                position[p] = i;
                p += 1;
            }
        }
        Ok(Self { position, force })
    }
}

/// Settings of the distribution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DistributionSettings {
    /// Smallest singular value of J_nr and of J_r below which the configuration counts as
    /// singular. Typical: 1e-6 (the reference robot's J_r has σ_min ≈ 0.2 in its
    /// workspace).
    pub singular_threshold: f64,
}

impl Default for DistributionSettings {
    fn default() -> Self {
        Self {
            singular_threshold: 1e-6,
        }
    }
}

/// The dimensions of one distribution problem: A actuators, N coordinates, the position
/// and force actuators' indices. Row-major J_r is A×N.
#[derive(Debug, Clone, Copy)]
pub struct Dims<'a> {
    /// Number of actuators.
    pub actuators: usize,
    /// Number of coordinates.
    pub dof: usize,
    /// Indices of the position actuators (N of them).
    pub position: &'a [usize],
    /// Indices of the force actuators (A − N of them).
    pub force: &'a [usize],
}

#[inline(always)]
fn check(dims: &Dims<'_>) -> Result<(), DistributionError> {
    if dims.actuators > MAX_DIM || dims.dof > MAX_DIM {
        return Err(DistributionError::Numerical(LinalgError::TooLarge {
            dim: dims.actuators.max(dims.dof),
        }));
    }
    Ok(())
}

/// `len` ≥ `needed`, or [`DistributionError::Length`] naming `what`.
#[inline(always)]
fn check_len(what: &'static str, len: usize, needed: usize) -> Result<(), DistributionError> {
    if len < needed {
        Err(DistributionError::Length { what, needed, len })
    } else {
        Ok(())
    }
}

/// The shapes every public function checks on entry, so that the index arithmetic below
/// stays in bounds: A, N ≤ [`MAX_DIM`], J_r holds A·N values, τ_req N (where it is
/// used), and every position and force index is an actuator (< A).
#[inline(always)]
fn check_shapes(jr: &[f64], dims: &Dims<'_>, tau: Option<&[f64]>) -> Result<(), DistributionError> {
    check(dims)?;
    check_len("J_r", jr.len(), dims.actuators * dims.dof)?;
    if let Some(tau) = tau {
        check_len("tau_req", tau.len(), dims.dof)?;
    }
    for (what, list) in [("position", dims.position), ("force", dims.force)] {
        if let Some(&i) = list.iter().find(|&&i| i >= dims.actuators) {
            return Err(DistributionError::Length {
                what,
                needed: dims.actuators,
                len: i,
            });
        }
    }
    Ok(())
}

/// The guard on the inputs: J_r (its A×N values) and τ_req (its N values) must be finite,
/// so that a NaN never turns into forces.
#[inline(always)]
fn check_finite(jr: &[f64], dims: &Dims<'_>, tau: &[f64]) -> Result<(), DistributionError> {
    let jr = jr.get(..dims.actuators * dims.dof).unwrap_or(jr);
    if let Some(index) = jr.iter().position(|x| !x.is_finite()) {
        return Err(DistributionError::NonFinite { what: "J_r", index });
    }
    let tau = tau.get(..dims.dof).unwrap_or(tau);
    if let Some(index) = tau.iter().position(|x| !x.is_finite()) {
        return Err(DistributionError::NonFinite {
            what: "tau_req",
            index,
        });
    }
    Ok(())
}

/// LU factors of J_nr (the position rows of `jr`) in `scratch`, checked for singularity.
#[inline(always)]
// Its callers ran `check_shapes`: N ≤ MAX_DIM, J_r holds A·N values and every position
// index is < A, so each row slice is in bounds of `jr` and of the MAX_DIM² scratch.
#[allow(clippy::indexing_slicing)]
fn factor_non_redundant<'a>(
    jr: &[f64],
    dims: &Dims<'_>,
    settings: &DistributionSettings,
    scratch: &'a mut [f64; MAX_DIM * MAX_DIM],
) -> Result<Lu<Scratch<'a>>, DistributionError> {
    check(dims)?;
    let n = dims.dof;
    if dims.position.len() != n {
        return Err(DistributionError::Partition {
            position: dims.position.len(),
            dof: n,
        });
    }
    for (r, &i) in dims.position.iter().enumerate() {
        scratch[r * n..(r + 1) * n].copy_from_slice(&jr[i * n..(i + 1) * n]);
    }
    let lu = Lu::factor(RowMajor::new(&mut scratch[..n * n], n)?)
        .map_err(|_| DistributionError::SingularNonRedundant { sigma_min: 0.0 })?;
    // A cheap lower bound of σ_min settles the regular case; only below the threshold does
    // the inverse iteration estimate σ_min (which is ≥ σ_min ≥ the bound, so the decision
    // is the estimate's either way).
    if !(lu.singular_value_lower_bound() >= settings.singular_threshold) {
        let sigma = lu.smallest_singular_value(SINGULARITY_ITERATIONS);
        if !(sigma >= settings.singular_threshold) {
            return Err(DistributionError::SingularNonRedundant { sigma_min: sigma });
        }
    }
    Ok(lu)
}

/// Cholesky factor of J_rᵀ·J_r in `scratch`, checked for rank loss of J_r.
#[inline(always)]
// `check` (run first) gives N ≤ MAX_DIM: every index is < N·N ≤ MAX_DIM², and the rows of
// `chunks_exact(n)` hold N values.
#[allow(clippy::indexing_slicing)]
fn factor_gram<'a>(
    jr: &[f64],
    dims: &Dims<'_>,
    settings: &DistributionSettings,
    scratch: &'a mut [f64; MAX_DIM * MAX_DIM],
) -> Result<Cholesky<Scratch<'a>>, DistributionError> {
    check(dims)?;
    let n = dims.dof;
    scratch[..n * n].fill(0.0);
    for row in jr.chunks_exact(n).take(dims.actuators) {
        for i in 0..n {
            for j in 0..=i {
                scratch[i * n + j] += row[i] * row[j];
            }
        }
    }
    let l = Cholesky::factor(RowMajor::new(&mut scratch[..n * n], n)?)
        .map_err(|_| DistributionError::SingularRedundant { sigma_min: 0.0 })?;
    // σ_min(J_r) = σ_min(L) for J_rᵀ·J_r = L·Lᵀ: the cheap bound first, as for J_nr.
    if !(l.singular_value_lower_bound() >= settings.singular_threshold) {
        let lambda = l.smallest_eigenvalue(SINGULARITY_ITERATIONS);
        let sigma = libm::sqrt(lambda.max(0.0));
        if !(sigma >= settings.singular_threshold) {
            return Err(DistributionError::SingularRedundant { sigma_min: sigma });
        }
    }
    Ok(l)
}

/// f_nr = J_nr⁻ᵀ·τ_req (N): the unique forces of the position actuators alone.
#[inline(always)]
// N ≤ MAX_DIM, τ_req and f_nr hold N values: checked on entry.
#[allow(clippy::indexing_slicing)]
pub fn non_redundant_forces(
    jr: &[f64],
    dims: &Dims<'_>,
    tau: &[f64],
    settings: &DistributionSettings,
    f_nr: &mut [f64],
) -> Result<(), DistributionError> {
    check_shapes(jr, dims, Some(tau))?;
    check_len("f_nr", f_nr.len(), dims.dof)?;
    check_finite(jr, dims, tau)?;
    let mut scratch = [0.0; MAX_DIM * MAX_DIM];
    let lu = factor_non_redundant(jr, dims, settings, &mut scratch)?;
    let n = dims.dof;
    f_nr[..n].copy_from_slice(&tau[..n]);
    lu.solve_transpose_in_place(&mut f_nr[..n]);
    Ok(())
}

/// f_r = J_r·(J_rᵀ·J_r)⁻¹·τ_req (A): the minimum-norm forces of all actuators.
#[inline(always)]
// N ≤ MAX_DIM and τ_req holds N values: checked on entry.
#[allow(clippy::indexing_slicing)]
pub fn minimum_norm_forces(
    jr: &[f64],
    dims: &Dims<'_>,
    tau: &[f64],
    settings: &DistributionSettings,
    f_r: &mut [f64],
) -> Result<(), DistributionError> {
    check_shapes(jr, dims, Some(tau))?;
    check_finite(jr, dims, tau)?;
    let mut scratch = [0.0; MAX_DIM * MAX_DIM];
    let l = factor_gram(jr, dims, settings, &mut scratch)?;
    let n = dims.dof;
    let mut y = [0.0; MAX_DIM];
    y[..n].copy_from_slice(&tau[..n]);
    l.solve_in_place(&mut y[..n]);
    for (fi, row) in f_r.iter_mut().zip(jr.chunks_exact(n)).take(dims.actuators) {
        *fi = row.iter().zip(&y[..n]).map(|(a, b)| a * b).sum();
    }
    Ok(())
}

/// The paper's force protection: each force clipped to ±limit. Breaks J_rᵀ·f = τ_req
/// wherever it clips. Returns how many forces were clipped. Never panics: a NaN limit
/// clips nothing (where `f64::clamp` would panic), a NaN force stays NaN.
#[inline(always)]
pub fn clip_to_limits(f: &mut [f64], limits: &[f64]) -> usize {
    let mut clipped = 0;
    for (o, &l) in f.iter_mut().zip(limits) {
        if *o > l {
            *o = l;
            clipped += 1;
        } else if *o < -l {
            *o = -l;
            clipped += 1;
        }
    }
    clipped
}

/// K_c = J_d⁻ᵀ·J_Rᵀ (N×R, row-major): Δτ_d = −K_c·Δτ_R keeps J_rᵀ·f unchanged.
#[inline(always)]
pub fn coordination_matrix(
    jr: &[f64],
    dims: &Dims<'_>,
    settings: &DistributionSettings,
    kc: &mut [f64],
) -> Result<(), DistributionError> {
    check_shapes(jr, dims, None)?;
    check_len("K_c", kc.len(), dims.dof * dims.force.len())?;
    check_finite(jr, dims, &[])?;
    let mut scratch = [0.0; MAX_DIM * MAX_DIM];
    let lu = factor_non_redundant(jr, dims, settings, &mut scratch)?;
    coordination_from_factors(jr, dims, &lu, kc);
    Ok(())
}

/// K_c = J_d⁻ᵀ·J_Rᵀ from the LU factors of J_d = J_nr: one transposed solve per force row.
#[inline(always)]
// Its callers ran `check_shapes` and checked K_c's N·R values: N ≤ MAX_DIM, every force
// index j < A so row j of J_r is in bounds, and i·R + c < N·R.
#[allow(clippy::indexing_slicing)]
fn coordination_from_factors(jr: &[f64], dims: &Dims<'_>, lu: &Lu<Scratch<'_>>, kc: &mut [f64]) {
    let (n, r) = (dims.dof, dims.force.len());
    for (c, &j) in dims.force.iter().enumerate() {
        let mut column = [0.0; MAX_DIM];
        column[..n].copy_from_slice(&jr[j * n..(j + 1) * n]);
        lu.solve_transpose_in_place(&mut column[..n]);
        for i in 0..n {
            kc[i * r + c] = column[i];
        }
    }
}

/// f_nr (as [`non_redundant_forces`]) and K_c (as [`coordination_matrix`]) from one LU
/// factorisation and singularity check of J_nr — the kernel cycle's form; the results are
/// bit-identical to the two separate calls.
#[inline(always)]
// N ≤ MAX_DIM, τ_req and f_nr hold N values: checked on entry.
#[allow(clippy::indexing_slicing)]
pub fn non_redundant_and_coordination(
    jr: &[f64],
    dims: &Dims<'_>,
    tau: &[f64],
    settings: &DistributionSettings,
    f_nr: &mut [f64],
    kc: &mut [f64],
) -> Result<(), DistributionError> {
    check_shapes(jr, dims, Some(tau))?;
    check_len("f_nr", f_nr.len(), dims.dof)?;
    check_len("K_c", kc.len(), dims.dof * dims.force.len())?;
    check_finite(jr, dims, tau)?;
    let mut scratch = [0.0; MAX_DIM * MAX_DIM];
    let lu = factor_non_redundant(jr, dims, settings, &mut scratch)?;
    let n = dims.dof;
    f_nr[..n].copy_from_slice(&tau[..n]);
    lu.solve_transpose_in_place(&mut f_nr[..n]);
    coordination_from_factors(jr, dims, &lu, kc);
    Ok(())
}

/// K_sync = (K_cᵀ·We·K_c + Wu)⁻¹·K_cᵀ·We (R×N, row-major), We = diag(`we`) (N),
/// Wu = diag(`wu`) (R), from K_c (N×R).
#[inline(always)]
// N, R ≤ MAX_DIM and K_c, K_sync hold N·R values, checked on entry: every index below is
// < N·R, < R·R or < N.
#[allow(clippy::indexing_slicing)]
pub fn synchronous_gain(
    kc: &[f64],
    we: &[f64],
    wu: &[f64],
    ksync: &mut [f64],
) -> Result<(), DistributionError> {
    let (n, r) = (we.len(), wu.len());
    if n > MAX_DIM || r > MAX_DIM {
        return Err(DistributionError::Numerical(LinalgError::TooLarge {
            dim: n.max(r),
        }));
    }
    check_len("K_c", kc.len(), n * r)?;
    check_len("K_sync", ksync.len(), r * n)?;
    if we.iter().chain(wu).any(|w| !(*w > 0.0 && w.is_finite())) {
        return Err(DistributionError::BadWeight);
    }
    let mut h = [0.0; MAX_DIM * MAX_DIM];
    for a in 0..r {
        for b in 0..r {
            h[a * r + b] = (0..n)
                .map(|i| kc[i * r + a] * we[i] * kc[i * r + b])
                .sum::<f64>();
        }
        h[a * r + a] += wu[a];
    }
    let h = Cholesky::factor(RowMajor::new(&mut h[..r * r], r)?).map_err(LinalgError::from)?;
    for i in 0..n {
        let mut column = [0.0; MAX_DIM];
        for a in 0..r {
            column[a] = kc[i * r + a] * we[i];
        }
        h.solve_in_place(&mut column[..r]);
        for a in 0..r {
            ksync[a * n + i] = column[a];
        }
    }
    Ok(())
}

/// The largest degree of redundancy the bounded distribution supports.
pub const MAX_REDUNDANCY: usize = 4;

/// Forces within ±limits that satisfy J_rᵀ·f = τ_req exactly and have the least norm
/// among those that do; [`DistributionError::Infeasible`] when none exists.
///
/// Every solution is f = f₀ + Z·λ with f₀ the minimum-norm solution and Z (A×R) an
/// orthonormal basis of the null space of J_rᵀ, and ‖f‖² = ‖f₀‖² + ‖λ‖² because f₀ ⊥ Z.
/// So the problem is the projection of the origin onto the polytope
/// {λ : −limit − f₀ ≤ Z·λ ≤ limit − f₀} in R^R. At the optimum at most R linearly
/// independent constraints are active and λ is the least-norm point of their affine set,
/// so enumerating the active sets of size ≤ R (R = 2 for the reference robot: 1 + 14 + 91
/// candidates) finds the exact optimum, or proves that the polytope is empty.
#[inline]
// A, N ≤ MAX_DIM, R ≤ MAX_REDUNDANCY, limits and f hold A values: checked on entry. The
// constraint index k < 2·A gives i = k/2 < A; `active` holds `size` ≤ R slots and the
// combination step keeps each below `total`.
#[allow(clippy::indexing_slicing)]
pub fn bounded_forces(
    jr: &[f64],
    dims: &Dims<'_>,
    tau: &[f64],
    limits: &[f64],
    settings: &DistributionSettings,
    f: &mut [f64],
) -> Result<(), DistributionError> {
    let (a_count, n) = (dims.actuators, dims.dof);
    let r = a_count.saturating_sub(n);
    if r > MAX_REDUNDANCY {
        return Err(DistributionError::Numerical(LinalgError::TooLarge {
            dim: r,
        }));
    }
    check_shapes(jr, dims, Some(tau))?;
    check_len("limits", limits.len(), a_count)?;
    check_len("f", f.len(), a_count)?;
    let mut f0 = [0.0; MAX_DIM];
    minimum_norm_forces(jr, dims, tau, settings, &mut f0[..a_count])?;
    f[..a_count].copy_from_slice(&f0[..a_count]);
    if f0
        .iter()
        .zip(limits)
        .take(a_count)
        .all(|(f, l)| f.abs() <= *l)
    {
        return Ok(());
    }
    if r == 0 {
        return Err(DistributionError::Infeasible);
    }
    let mut z = [[0.0; MAX_REDUNDANCY]; MAX_DIM];
    null_space_basis(jr, dims, r, settings, &mut z)?;
    // Constraints cₖ·λ ≤ dₖ: rows Zᵢ·λ ≤ lᵢ − f₀ᵢ and −Zᵢ·λ ≤ lᵢ + f₀ᵢ.
    let constraint = |k: usize| -> ([f64; MAX_REDUNDANCY], f64) {
        let i = k / 2;
        let mut c = z[i];
        if k.is_multiple_of(2) {
            (c, limits[i] - f0[i])
        } else {
            for v in &mut c {
                *v = -*v;
            }
            (c, limits[i] + f0[i])
        }
    };
    let tolerance = 1e-9 * limits.iter().take(a_count).fold(1.0f64, |m, l| m.max(*l));
    let feasible = |lambda: &[f64; MAX_REDUNDANCY]| {
        (0..2 * a_count).all(|k| {
            let (c, d) = constraint(k);
            c.iter().zip(lambda).map(|(a, b)| a * b).sum::<f64>() <= d + tolerance
        })
    };
    let mut best: Option<([f64; MAX_REDUNDANCY], f64)> = None;
    let total = 2 * a_count;
    let mut active = [0usize; MAX_REDUNDANCY];
    for size in 1..=r {
        // Combinations of `size` constraints out of `total`, in lexicographic order.
        for (slot, a) in active.iter_mut().enumerate().take(size) {
            *a = slot;
        }
        'combinations: loop {
            if let Some(lambda) = least_norm_on_active(&constraint, &active[..size], r) {
                let norm: f64 = lambda.iter().map(|v| v * v).sum();
                if best.is_none_or(|(_, b)| norm < b) && feasible(&lambda) {
                    best = Some((lambda, norm));
                }
            }
            let mut i = size;
            while i > 0 {
                i -= 1;
                if active[i] < total - size + i {
                    active[i] += 1;
                    for j in (i + 1)..size {
                        active[j] = active[j - 1] + 1;
                    }
                    continue 'combinations;
                }
            }
            break;
        }
    }
    let (lambda, _) = best.ok_or(DistributionError::Infeasible)?;
    for (i, fi) in f.iter_mut().enumerate().take(a_count) {
        *fi = f0[i] + z[i].iter().zip(&lambda).map(|(a, b)| a * b).sum::<f64>();
    }
    Ok(())
}

/// The least-norm λ with cₖ·λ = dₖ for the constraints in `active`: λ = Cᵀ·(C·Cᵀ)⁻¹·d;
/// `None` when the active normals are linearly dependent.
#[inline]
// `active` holds m ≤ R ≤ MAX_REDUNDANCY constraints (its caller's slots), so every index
// is < MAX_REDUNDANCY or < m·m ≤ MAX_REDUNDANCY².
#[allow(clippy::indexing_slicing)]
fn least_norm_on_active(
    constraint: &impl Fn(usize) -> ([f64; MAX_REDUNDANCY], f64),
    active: &[usize],
    r: usize,
) -> Option<[f64; MAX_REDUNDANCY]> {
    let m = active.len();
    let mut gram = [0.0; MAX_REDUNDANCY * MAX_REDUNDANCY];
    let mut rhs = [0.0; MAX_REDUNDANCY];
    let mut normals = [[0.0; MAX_REDUNDANCY]; MAX_REDUNDANCY];
    for (a, &ka) in active.iter().enumerate() {
        let (c, d) = constraint(ka);
        normals[a] = c;
        rhs[a] = d;
    }
    for a in 0..m {
        for b in 0..m {
            gram[a * m + b] = normals[a][..r]
                .iter()
                .zip(&normals[b][..r])
                .map(|(x, y)| x * y)
                .sum();
        }
    }
    // Dependent normals make the Gram matrix singular: reject rather than regularise.
    let scale = (0..m).fold(0.0f64, |s, a| s.max(gram[a * m + a]));
    let gram = Cholesky::factor(RowMajor::new(&mut gram[..m * m], m).ok()?).ok()?;
    if (0..m).any(|a| gram.diagonal(a) * gram.diagonal(a) < 1e-12 * scale) {
        return None;
    }
    gram.solve_in_place(&mut rhs[..m]);
    let mut lambda = [0.0; MAX_REDUNDANCY];
    for a in 0..m {
        for (l, c) in lambda.iter_mut().zip(&normals[a]) {
            *l += c * rhs[a];
        }
    }
    Some(lambda)
}

/// An orthonormal basis Z (A×R, row i = Zᵢ) of the null space of J_rᵀ: Gram–Schmidt with
/// pivoting on the columns of the projector I − J_r·(J_rᵀ·J_r)⁻¹·J_rᵀ.
#[inline]
// Its caller checked A, N ≤ MAX_DIM, R ≤ MAX_REDUNDANCY and J_r's A·N values: row k < A of
// J_r is in bounds, `best.0` is a column index < A, and b < R.
#[allow(clippy::indexing_slicing)]
fn null_space_basis(
    jr: &[f64],
    dims: &Dims<'_>,
    r: usize,
    settings: &DistributionSettings,
    z: &mut [[f64; MAX_REDUNDANCY]; MAX_DIM],
) -> Result<(), DistributionError> {
    let (a_count, n) = (dims.actuators, dims.dof);
    let mut scratch = [0.0; MAX_DIM * MAX_DIM];
    let l = factor_gram(jr, dims, settings, &mut scratch)?;
    let mut columns = [[0.0; MAX_DIM]; MAX_DIM];
    for (k, column) in columns.iter_mut().enumerate().take(a_count) {
        let mut y = [0.0; MAX_DIM];
        y[..n].copy_from_slice(&jr[k * n..(k + 1) * n]);
        l.solve_in_place(&mut y[..n]);
        for (i, c) in column.iter_mut().enumerate().take(a_count) {
            let delta = if i == k { 1.0 } else { 0.0 };
            let row = &jr[i * n..(i + 1) * n];
            *c = delta - row.iter().zip(&y[..n]).map(|(a, b)| a * b).sum::<f64>();
        }
    }
    let mut basis = [[0.0; MAX_DIM]; MAX_REDUNDANCY];
    for b in 0..r {
        // Orthogonalise every column against the basis so far, take the longest.
        let mut best = (0usize, 0.0f64);
        for (k, column) in columns.iter_mut().enumerate().take(a_count) {
            for prev in basis.iter().take(b) {
                let d: f64 = column.iter().zip(prev).map(|(x, y)| x * y).sum();
                for (c, p) in column.iter_mut().zip(prev) {
                    *c -= d * p;
                }
            }
            let norm = libm::sqrt(column.iter().map(|v| v * v).sum::<f64>());
            if norm > best.1 {
                best = (k, norm);
            }
        }
        if best.1 < settings.singular_threshold {
            return Err(DistributionError::SingularRedundant { sigma_min: best.1 });
        }
        let chosen = columns[best.0];
        for (out, c) in basis[b].iter_mut().zip(&chosen) {
            *out = c / best.1;
        }
    }
    for (i, row) in z.iter_mut().enumerate().take(a_count) {
        for b in 0..r {
            row[b] = basis[b][i];
        }
    }
    Ok(())
}

/// The distribution and coordination of one mechanism with N coordinates, A actuators
/// and R = A − N redundant ones, on fixed-size arrays (the control cycle's form).
#[derive(Debug, Clone, Copy)]
pub struct Distributor<const N: usize, const A: usize, const R: usize> {
    /// Which actuators are position and force controlled.
    pub partition: Partition<N, R>,
    /// Singularity threshold.
    pub settings: DistributionSettings,
}

impl<const N: usize, const A: usize, const R: usize> Distributor<N, A, R> {
    /// A distributor for actuators whose roles are `force_controlled`.
    pub fn new(
        force_controlled: &[bool; A],
        settings: DistributionSettings,
    ) -> Result<Self, DistributionError> {
        Ok(Self {
            partition: Partition::from_roles(force_controlled)?,
            settings,
        })
    }

    fn dims(&self) -> Dims<'_> {
        Dims {
            actuators: A,
            dof: N,
            position: &self.partition.position,
            force: &self.partition.force,
        }
    }

    /// f_nr = J_nr⁻ᵀ·τ_req.
    pub fn non_redundant(
        &self,
        jr: &[[f64; N]; A],
        tau: &[f64; N],
    ) -> Result<[f64; N], DistributionError> {
        let mut f = [0.0; N];
        non_redundant_forces(jr.as_flattened(), &self.dims(), tau, &self.settings, &mut f)?;
        Ok(f)
    }

    /// f_r = J_r·(J_rᵀ·J_r)⁻¹·τ_req.
    pub fn minimum_norm(
        &self,
        jr: &[[f64; N]; A],
        tau: &[f64; N],
    ) -> Result<[f64; A], DistributionError> {
        let mut f = [0.0; A];
        minimum_norm_forces(jr.as_flattened(), &self.dims(), tau, &self.settings, &mut f)?;
        Ok(f)
    }

    /// The least-norm forces within ±limits with J_rᵀ·f = τ_req.
    pub fn bounded(
        &self,
        jr: &[[f64; N]; A],
        tau: &[f64; N],
        limits: &[f64; A],
    ) -> Result<[f64; A], DistributionError> {
        let mut f = [0.0; A];
        bounded_forces(
            jr.as_flattened(),
            &self.dims(),
            tau,
            limits,
            &self.settings,
            &mut f,
        )?;
        Ok(f)
    }

    /// K_c = J_d⁻ᵀ·J_Rᵀ (N×R).
    pub fn coordination(&self, jr: &[[f64; N]; A]) -> Result<[[f64; R]; N], DistributionError> {
        let mut kc = [[0.0; R]; N];
        coordination_matrix(
            jr.as_flattened(),
            &self.dims(),
            &self.settings,
            kc.as_flattened_mut(),
        )?;
        Ok(kc)
    }

    /// f_nr and K_c from one factorisation of J_nr (the same values as
    /// [`Distributor::non_redundant`] and [`Distributor::coordination`]).
    #[allow(clippy::type_complexity)]
    pub fn non_redundant_and_coordination(
        &self,
        jr: &[[f64; N]; A],
        tau: &[f64; N],
    ) -> Result<([f64; N], [[f64; R]; N]), DistributionError> {
        let mut f = [0.0; N];
        let mut kc = [[0.0; R]; N];
        non_redundant_and_coordination(
            jr.as_flattened(),
            &self.dims(),
            tau,
            &self.settings,
            &mut f,
            kc.as_flattened_mut(),
        )?;
        Ok((f, kc))
    }

    /// f_nr, K_c, f_r and K_sync in one call on fixed-size arrays
    /// ([`fixed::cycle_forces`]): the kernel cycle's distribution, equal to
    /// [`Distributor::non_redundant_and_coordination`], [`Distributor::minimum_norm`] and
    /// [`Distributor::synchronous`] to rounding.
    #[allow(clippy::type_complexity)]
    pub fn cycle_forces(
        &self,
        jr: &[[f64; N]; A],
        tau: &[f64; N],
        we: &[f64; N],
        wu: &[f64; R],
    ) -> Result<([f64; N], [[f64; R]; N], [f64; A], [[f64; N]; R]), DistributionError> {
        let (mut f_nr, mut kc, mut f_r, mut ksync) =
            ([0.0; N], [[0.0; R]; N], [0.0; A], [[0.0; N]; R]);
        fixed::cycle_forces(
            jr,
            tau,
            &self.partition,
            &self.settings,
            we,
            wu,
            &mut f_nr,
            &mut kc,
            &mut f_r,
            &mut ksync,
        )?;
        Ok((f_nr, kc, f_r, ksync))
    }

    /// K_sync = (K_cᵀ·We·K_c + Wu)⁻¹·K_cᵀ·We (R×N).
    pub fn synchronous(
        kc: &[[f64; R]; N],
        we: &[f64; N],
        wu: &[f64; R],
    ) -> Result<[[f64; N]; R], DistributionError> {
        let mut k = [[0.0; N]; R];
        synchronous_gain(kc.as_flattened(), we, wu, k.as_flattened_mut())?;
        Ok(k)
    }
}

#[cfg(test)]
mod tests;
