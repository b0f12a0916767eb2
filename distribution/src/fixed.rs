//! The kernel cycle's distribution specialised to the mechanism's sizes: f_nr, K_c, f_r
//! and K_sync on `[[f64; N]; A]` arrays whose sizes the compiler sees, with no slices, no
//! scratch of [`MAX_DIM`](crate::linalg::MAX_DIM) rows and no length checks (the types fix
//! every length). For the reference robot (N = 5, A = 7, R = 2) every loop unrolls.
//!
//! The mathematics and the singularity decisions are those of the general slice code
//! ([`crate::non_redundant_and_coordination`], [`crate::minimum_norm_forces`],
//! [`crate::synchronous_gain`]); the values agree with it to rounding (the tests hold them
//! to 1e-13 relative). The difference is the evaluation ([`crate::linalg::inverse`]): instead of triangular solves —
//! chains of dependent divisions — the factors are inverted explicitly, which the general
//! code's singularity bounds already need (σ_min(T) ≥ 1/‖T⁻¹‖_F), and the solutions become
//! matrix–vector products that run in parallel:
//!
//! ```text
//!     P·J_nr = L·U            J_nr⁻ᵀ = Pᵀ·(U⁻¹·L⁻¹)ᵀ
//!     f_nr = J_nr⁻ᵀ·τ_req     K_c = J_nr⁻ᵀ·J_Rᵀ
//!     J_rᵀ·J_r = C·Cᵀ          f_r = J_r·C⁻ᵀ·(C⁻¹·τ_req)
//!     H = K_cᵀ·We·K_c + Wu = D·Dᵀ   K_sync = D⁻ᵀ·D⁻¹·K_cᵀ·We
//! ```
//!
//! Every division is a reciprocal of a pivot, taken once.

// Every index below is a loop variable i, j, k < N (or < A, < R) into an array of that
// size, or a partition index checked against A on entry.
#![allow(clippy::indexing_slicing)]

use crate::dims::first_non_finite;
use crate::error::DistributionError;
use crate::linalg::inverse::{self, dot, multiply_vector, transpose};
use crate::partition::Partition;
use crate::settings::{DistributionSettings, SINGULARITY_ITERATIONS};

/// Inverse-iteration steps of the singularity estimates (as the general code).
const ITERATIONS: usize = SINGULARITY_ITERATIONS;

/// f_nr, K_c, f_r and K_sync from J_r and τ_req, with the roles of `partition`, the
/// threshold of `settings` and the weights We = diag(`we`), Wu = diag(`wu`): f_nr (N),
/// K_c (N×R), f_r (A) and K_sync (R×N) into the four outputs.
///
/// The same values and the same errors as the general functions (`non_redundant_and_coordination`,
/// `minimum_norm_forces`, `synchronous_gain`, called in that order): a non-finite J_r or
/// τ_req, a singular J_nr, a rank-deficient J_r, a bad weight. The outputs are then partly
/// written.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn cycle_forces<const N: usize, const A: usize, const R: usize>(
    jr: &[[f64; N]; A],
    tau: &[f64; N],
    partition: &Partition<N, R>,
    settings: &DistributionSettings,
    we: &[f64; N],
    wu: &[f64; R],
    f_nr: &mut [f64; N],
    kc: &mut [[f64; R]; N],
    f_r: &mut [f64; A],
    ksync: &mut [[f64; N]; R],
) -> Result<(), DistributionError> {
    let rows = partition_rows::<N, R, A>(partition)?;
    check_finite(jr, tau)?;
    let inverse = non_redundant_inverse(jr, &rows.0, settings)?;
    // f_nr = J_nr⁻ᵀ·τ, K_c = J_nr⁻ᵀ·J_Rᵀ: column i of J_nr⁻¹ dotted with τ, with row c of J_R.
    for i in 0..N {
        let column: [f64; N] = core::array::from_fn(|j| inverse[j][i]);
        f_nr[i] = dot(&column, tau);
        for (c, &row) in rows.1.iter().enumerate() {
            kc[i][c] = dot(&column, &jr[row]);
        }
    }
    minimum_norm(jr, tau, settings, f_r)?;
    synchronous(kc, we, wu, ksync)
}

/// The position and force rows of `partition`, checked to be actuators (< A).
#[inline(always)]
fn partition_rows<const N: usize, const R: usize, const A: usize>(
    partition: &Partition<N, R>,
) -> Result<([usize; N], [usize; R]), DistributionError> {
    let lists: [(&'static str, &[usize]); 2] = [
        ("position", &partition.position),
        ("force", &partition.force),
    ];
    for (what, list) in lists {
        if let Some(&i) = list.iter().find(|&&i| i >= A) {
            return Err(DistributionError::Length {
                what,
                needed: A,
                len: i,
            });
        }
    }
    Ok((partition.position, partition.force))
}

/// J_r and τ_req finite, or [`DistributionError::NonFinite`] naming the first value that
/// is not (row-major for J_r).
#[inline(always)]
fn check_finite<const N: usize, const A: usize>(
    jr: &[[f64; N]; A],
    tau: &[f64; N],
) -> Result<(), DistributionError> {
    // One test of a sum decides the common case (x·0 is 0 for finite x, NaN otherwise);
    // the index is searched only on failure.
    let mut sum = 0.0;
    for row in jr {
        for x in row {
            sum += x * 0.0;
        }
    }
    for x in tau {
        sum += x * 0.0;
    }
    if sum == 0.0 {
        return Ok(());
    }
    first_non_finite(jr.as_flattened(), tau)
}

/// J_nr⁻¹ (J_nr the `position` rows of `jr`) by LU with partial pivoting, checked for
/// singularity as [`crate::non_redundant_forces`] checks it.
#[inline(always)]
fn non_redundant_inverse<const N: usize, const A: usize>(
    jr: &[[f64; N]; A],
    position: &[usize; N],
    settings: &DistributionSettings,
) -> Result<[[f64; N]; N], DistributionError> {
    let singular = |sigma_min| DistributionError::SingularNonRedundant { sigma_min };
    let j_nr: [[f64; N]; N] = core::array::from_fn(|r| jr[position[r]]);
    let inverse = inverse::lu_inverse(j_nr).map_err(|_| singular(0.0))?;
    // σ_min(J_nr) = 1/‖J_nr⁻¹‖₂ ≥ 1/‖J_nr⁻¹‖_F: the cheap certificate first. (The general
    // code bounds by 1/(‖L⁻¹‖_F·‖U⁻¹‖_F), which is lower still; both are lower bounds and
    // the estimate below is ≥ σ_min, so every decision is the same.)
    let bound = 1.0 / libm::sqrt(inverse::frobenius_squared(&inverse));
    if !(bound >= settings.singular_threshold) {
        // σ_min² = 1/λ_max((Aᵀ·A)⁻¹), (Aᵀ·A)⁻¹ = A⁻¹·A⁻ᵀ: inverse iteration.
        let sigma = libm::sqrt(inverse::smallest_eigenvalue_from_inverse(
            &inverse,
            &transpose(&inverse),
            ITERATIONS,
        ));
        if !(sigma >= settings.singular_threshold) {
            return Err(singular(sigma));
        }
    }
    Ok(inverse)
}

/// f_r = J_r·(J_rᵀ·J_r)⁻¹·τ_req, checked for rank loss as [`crate::minimum_norm_forces`].
#[inline(always)]
fn minimum_norm<const N: usize, const A: usize>(
    jr: &[[f64; N]; A],
    tau: &[f64; N],
    settings: &DistributionSettings,
    f_r: &mut [f64; A],
) -> Result<(), DistributionError> {
    let mut gram = [[0.0; N]; N];
    for row in jr {
        for i in 0..N {
            for j in 0..=i {
                gram[i][j] += row[i] * row[j];
            }
        }
    }
    let c_inverse = inverse::cholesky_factor_inverse(gram)
        .map_err(|_| DistributionError::SingularRedundant { sigma_min: 0.0 })?;
    // σ_min(J_r) = σ_min(C) ≥ 1/‖C⁻¹‖_F.
    let bound = 1.0 / libm::sqrt(inverse::frobenius_squared(&c_inverse));
    if !(bound >= settings.singular_threshold) {
        let lambda = inverse::smallest_eigenvalue_from_inverse(
            &transpose(&c_inverse),
            &c_inverse,
            ITERATIONS,
        );
        let sigma = libm::sqrt(lambda.max(0.0));
        if !(sigma >= settings.singular_threshold) {
            return Err(DistributionError::SingularRedundant { sigma_min: sigma });
        }
    }
    // y = C⁻ᵀ·(C⁻¹·τ), f_r = J_r·y.
    let z = multiply_vector(&c_inverse, tau);
    let y: [f64; N] = core::array::from_fn(|j| (j..N).map(|i| c_inverse[i][j] * z[i]).sum());
    for (f, row) in f_r.iter_mut().zip(jr) {
        *f = dot(row, &y);
    }
    Ok(())
}

/// K_sync = (K_cᵀ·We·K_c + Wu)⁻¹·K_cᵀ·We (R×N), as [`crate::synchronous_gain`].
#[inline(always)]
fn synchronous<const N: usize, const R: usize>(
    kc: &[[f64; R]; N],
    we: &[f64; N],
    wu: &[f64; R],
    ksync: &mut [[f64; N]; R],
) -> Result<(), DistributionError> {
    if we.iter().chain(wu).any(|w| !(*w > 0.0 && w.is_finite())) {
        return Err(DistributionError::BadWeight);
    }
    // Row i of K_c scaled by We_i: the columns of K_cᵀ·We.
    let weighted: [[f64; R]; N] = core::array::from_fn(|i| kc[i].map(|k| k * we[i]));
    let mut h = [[0.0; R]; R];
    for a in 0..R {
        for b in 0..=a {
            h[a][b] = (0..N).map(|i| weighted[i][a] * kc[i][b]).sum::<f64>();
        }
        h[a][a] += wu[a];
    }
    let d_inverse =
        inverse::cholesky_factor_inverse(h).map_err(|e| DistributionError::Numerical(e.into()))?;
    // H⁻¹ = D⁻ᵀ·D⁻¹ (symmetric), then K_sync = H⁻¹·(K_cᵀ·We).
    let h_inverse: [[f64; R]; R] = core::array::from_fn(|a| {
        core::array::from_fn(|b| {
            (a.max(b)..R)
                .map(|k| d_inverse[k][a] * d_inverse[k][b])
                .sum()
        })
    });
    for a in 0..R {
        for i in 0..N {
            ksync[a][i] = dot(&h_inverse[a], &weighted[i]);
        }
    }
    Ok(())
}
