//! The kernel cycle's distribution specialised to the mechanism's sizes: f_nr, K_c, f_r
//! and K_sync on `[[f64; N]; A]` arrays whose sizes the compiler sees, with no slices, no
//! scratch of [`MAX_DIM`](crate::linalg::MAX_DIM) rows and no length checks (the types fix
//! every length). For the reference robot (N = 5, A = 7, R = 2) every loop unrolls.
//!
//! The mathematics and the singularity decisions are those of the general slice code
//! ([`crate::non_redundant_and_coordination`], [`crate::minimum_norm_forces`],
//! [`crate::synchronous_gain`]); the values agree with it to rounding (the tests hold them
//! to 1e-13 relative). The evaluation differs in three ways, each with the general
//! decision behind it where its own premise fails:
//!
//! * **J_nr in a fixed pivot order** ([`ordered`]): LU without row exchanges on J_nr's
//!   rows taken in the order `pivots` (partial pivoting's order at a reference
//!   configuration, [`pivot_order`]), so that every index is a constant and the factors
//!   stay in registers. It stands while every multiplier |l_ik| ≤ [`ordered::GROWTH`]
//!   (threshold pivoting) and the determinant bound certifies σ_min(J_nr); otherwise
//!   the partial pivoting of the general code decides (cold).
//! * **f_r in the null space of J_rᵀ**: an R×R system in f_nr and K_c instead of the N×N
//!   Gram matrix J_rᵀ·J_r, whose rank J_nr's certificate already implies (the Gram matrix
//!   where it does not, cold).
//! * **Small symmetric systems by L·D·Lᵀ** ([`crate::linalg::inverse::symmetric_inverse`]):
//!   no square roots, one reciprocal per pivot, for that system and for K_sync's.
//!
//! ```text
//!     Π·J_nr = L·U            J_nrᵀ·x = b  ⇔  Uᵀ·z = b, Lᵀ·w = z, x = Πᵀ·w
//!     f_nr = J_nr⁻ᵀ·τ_req     K_c = J_nr⁻ᵀ·J_Rᵀ
//!     (I + K_cᵀ·K_c)·y = K_cᵀ·f_nr,   f_r = (f_nr − K_c·y, y)
//!     H = K_cᵀ·We·K_c + Wu            K_sync = H⁻¹·K_cᵀ·We
//! ```

// Every index below is a loop variable i, j, k < N (or < A, < R) into an array of that
// size, or a partition index checked against A on entry.
#![allow(clippy::indexing_slicing)]

pub mod ordered;
mod pivoted;

use crate::dims::first_non_finite;
use crate::error::DistributionError;
use crate::linalg::inverse::{self, dot, multiply_vector, transpose};
use crate::partition::Partition;
use crate::settings::{DistributionSettings, SINGULARITY_ITERATIONS};

pub use ordered::pivot_order;

/// Inverse-iteration steps of the singularity estimates (as the general code).
const ITERATIONS: usize = SINGULARITY_ITERATIONS;

/// f_nr, K_c, f_r and K_sync from J_r and τ_req, with the roles of `partition`, J_nr's
/// rows factorised in the order `pivots` (a permutation of 0..N over `partition.position`;
/// [`pivot_order`]), the threshold of `settings` and the weights We = diag(`we`),
/// Wu = diag(`wu`): f_nr (N), K_c (N×R), f_r (A) and K_sync (R×N) into the four outputs.
///
/// The same values and the same errors as the general functions (`non_redundant_and_coordination`,
/// `minimum_norm_forces`, `synchronous_gain`, called in that order): a non-finite J_r or
/// τ_req, a singular J_nr, a rank-deficient J_r, a bad weight. The outputs are then partly
/// written. Any `pivots` gives these values; one that is not a permutation, or whose
/// order needs a multiplier above [`ordered::GROWTH`] at this J_r, only costs the
/// pivoting of the general code.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn cycle_forces<const N: usize, const A: usize, const R: usize>(
    jr: &[[f64; N]; A],
    tau: &[f64; N],
    partition: &Partition<N, R>,
    pivots: &[usize; N],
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
    let certified = match ordered::Factors::new(jr, &rows.0, pivots) {
        Some(factors) if factors.certifies(settings.singular_threshold) => {
            factors.solve_forces(jr, tau, &rows.1, f_nr, kc);
            true
        }
        _ => pivoted::forces(jr, tau, &rows, settings, f_nr, kc)?,
    };
    if certified && disjoint::<N, R, A>(&rows.0, &rows.1) {
        minimum_norm_in_null_space(f_nr, kc, &rows.0, &rows.1, f_r)?;
    } else {
        minimum_norm_by_gram(jr, tau, settings, f_r)?;
    }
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
    // the index is searched only on failure. Summed row by row into partial sums: no chain
    // of A·N dependent additions.
    let rows: [f64; A] = core::array::from_fn(|r| jr[r].iter().map(|x| x * 0.0).sum());
    let sum = rows.iter().sum::<f64>() + tau.iter().map(|x| x * 0.0).sum::<f64>();
    if sum == 0.0 {
        return Ok(());
    }
    first_non_finite(jr.as_flattened(), tau)
}

/// Whether no actuator is both a position and a force row (a [`Partition`] built by
/// [`Partition::from_roles`] never has one; its fields are public).
#[inline(always)]
fn disjoint<const N: usize, const R: usize, const A: usize>(
    position: &[usize; N],
    force: &[usize; R],
) -> bool {
    force.iter().all(|f| !position.contains(f))
}

/// f_r = J_r·(J_rᵀ·J_r)⁻¹·τ_req from f_nr and K_c, where J_nr's certificate holds.
///
/// The solutions of J_rᵀ·f = τ are f_p + Z·y: f_p is f_nr on the position rows and 0 on the
/// force rows, and the columns of Z (−K_c on the position rows, the identity on the force
/// rows) span the null space of J_rᵀ (J_nrᵀ·K_c = J_Rᵀ). The minimum-norm one is
/// orthogonal to it, Zᵀ·(f_p + Z·y) = 0:
///
/// ```text
///     (I + K_cᵀ·K_c)·y = K_cᵀ·f_nr,   f_r = (f_nr − K_c·y on the position rows, y on the force rows)
/// ```
///
/// an R×R system with eigenvalues ≥ 1 in place of the N×N Gram matrix J_rᵀ·J_r. Its rank
/// needs no check of its own: J_r = P·[I; K_cᵀ]·J_nr and σ_min([I; K_cᵀ]) ≥ 1, so
/// σ_min(J_r) ≥ σ_min(J_nr) ≥ the threshold by J_nr's certificate — where the general code
/// ([`crate::minimum_norm_forces`]) accepts J_r too. (It can refuse where J_rᵀ·J_r, whose
/// condition is that of J_r squared, fails to factor numerically, cond(J_r) ≳ 10⁸; this form
/// does not.)
#[inline(always)]
fn minimum_norm_in_null_space<const N: usize, const A: usize, const R: usize>(
    f_nr: &[f64; N],
    kc: &[[f64; R]; N],
    position: &[usize; N],
    force: &[usize; R],
    f_r: &mut [f64; A],
) -> Result<(), DistributionError> {
    let system = coordination_system(kc, kc, &[1.0; R]);
    let rhs: [f64; R] = core::array::from_fn(|a| (0..N).map(|i| kc[i][a] * f_nr[i]).sum());
    let system_inverse =
        inverse::symmetric_inverse(system).map_err(|e| DistributionError::Numerical(e.into()))?;
    let y = multiply_vector(&system_inverse, &rhs);
    for (i, &row) in position.iter().enumerate() {
        f_r[row] = f_nr[i] - dot(&kc[i], &y);
    }
    for (c, &row) in force.iter().enumerate() {
        f_r[row] = y[c];
    }
    Ok(())
}

/// f_r = J_r·(J_rᵀ·J_r)⁻¹·τ_req by the Gram matrix, checked for rank loss as
/// [`crate::minimum_norm_forces`]: where J_nr's certificate does not decide J_r's rank, or
/// the partition repeats an actuator (cold).
#[cold]
fn minimum_norm_by_gram<const N: usize, const A: usize>(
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

/// The lower triangle of the R×R system leftᵀ·K_c + diag(`diagonal`): K_cᵀ·K_c + I for f_r
/// (`left` = K_c), K_cᵀ·We·K_c + Wu for K_sync (`left` = We·K_c).
#[inline(always)]
fn coordination_system<const N: usize, const R: usize>(
    left: &[[f64; R]; N],
    kc: &[[f64; R]; N],
    diagonal: &[f64; R],
) -> [[f64; R]; R] {
    let mut system = [[0.0; R]; R];
    for a in 0..R {
        for b in 0..=a {
            system[a][b] = (0..N).map(|i| left[i][a] * kc[i][b]).sum::<f64>();
        }
        system[a][a] += diagonal[a];
    }
    system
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
    let h = coordination_system(&weighted, kc, wu);
    let h_inverse =
        inverse::symmetric_inverse(h).map_err(|e| DistributionError::Numerical(e.into()))?;
    // K_sync = H⁻¹·(K_cᵀ·We).
    for a in 0..R {
        for i in 0..N {
            ksync[a][i] = dot(&h_inverse[a], &weighted[i]);
        }
    }
    Ok(())
}
