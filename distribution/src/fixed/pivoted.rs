//! J_nr by partial pivoting, with the general code's singularity decisions: where the
//! fixed pivot order of [`super::ordered`] does not stand (cold).

use super::ITERATIONS;
use crate::error::DistributionError;
use crate::linalg::inverse::{self, dot, transpose};
use crate::settings::DistributionSettings;

/// f_nr = J_nr⁻ᵀ·τ and K_c = J_nr⁻ᵀ·J_Rᵀ from the explicit J_nr⁻¹ of LU with partial
/// pivoting, J_nr the `rows.0` of `jr` and J_R its `rows.1`; with `true` where the
/// certificate σ_min(J_nr) ≥ 1/‖J_nr⁻¹‖_F ≥ threshold decided the rank (`false`: the
/// inverse iteration did).
#[cold]
// Every index is a loop variable below N or a partition row checked against A by the caller.
#[allow(clippy::indexing_slicing)]
pub(super) fn forces<const N: usize, const A: usize, const R: usize>(
    jr: &[[f64; N]; A],
    tau: &[f64; N],
    rows: &([usize; N], [usize; R]),
    settings: &DistributionSettings,
    f_nr: &mut [f64; N],
    kc: &mut [[f64; R]; N],
) -> Result<bool, DistributionError> {
    let (inverse, certified) = non_redundant_inverse(jr, &rows.0, settings)?;
    // Column i of J_nr⁻¹ dotted with τ, with row c of J_R.
    for i in 0..N {
        let column: [f64; N] = core::array::from_fn(|j| inverse[j][i]);
        f_nr[i] = dot(&column, tau);
        for (c, &row) in rows.1.iter().enumerate() {
            kc[i][c] = dot(&column, &jr[row]);
        }
    }
    Ok(certified)
}

/// J_nr⁻¹ (J_nr the `position` rows of `jr`) by LU with partial pivoting, checked for
/// singularity as [`crate::non_redundant_forces`] checks it; with `true` where the cheap
/// certificate σ_min(J_nr) ≥ 1/‖J_nr⁻¹‖_F ≥ threshold decided it (`false`: the inverse
/// iteration did).
#[inline(always)]
// Every index is a loop variable below N or a partition row checked by the caller.
#[allow(clippy::indexing_slicing)]
fn non_redundant_inverse<const N: usize, const A: usize>(
    jr: &[[f64; N]; A],
    position: &[usize; N],
    settings: &DistributionSettings,
) -> Result<([[f64; N]; N], bool), DistributionError> {
    let singular = |sigma_min| DistributionError::SingularNonRedundant { sigma_min };
    let j_nr: [[f64; N]; N] = core::array::from_fn(|r| jr[position[r]]);
    let inverse = inverse::lu_inverse(j_nr).map_err(|_| singular(0.0))?;
    // σ_min(J_nr) = 1/‖J_nr⁻¹‖₂ ≥ 1/‖J_nr⁻¹‖_F: the cheap certificate first. (The general
    // code bounds by 1/(‖L⁻¹‖_F·‖U⁻¹‖_F), which is lower still; both are lower bounds and
    // the estimate below is ≥ σ_min, so every decision is the same.)
    let bound = 1.0 / libm::sqrt(inverse::frobenius_squared(&inverse));
    let certified = bound >= settings.singular_threshold;
    if !certified {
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
    Ok((inverse, certified))
}
