//! The checked factorisations the distribution solves with: LU of J_nr and Cholesky of
//! J_rᵀ·J_r, each with its singularity decision.

use crate::dims::{Dims, check};
use crate::error::DistributionError;
use crate::linalg::{Cholesky, Lu, MAX_DIM, RowMajor};
use crate::settings::{DistributionSettings, SINGULARITY_ITERATIONS};

/// A factorisation's storage here: the first n·n values of a `MAX_DIM²` scratch array.
pub(crate) type Scratch<'a> = RowMajor<&'a mut [f64]>;

/// LU factors of J_nr (the position rows of `jr`) in `scratch`, checked for singularity.
#[inline(always)]
// Its callers ran `check_shapes`: N ≤ MAX_DIM, J_r holds A·N values and every position
// index is < A, so each row slice is in bounds of `jr` and of the MAX_DIM² scratch.
#[allow(clippy::indexing_slicing)]
pub(crate) fn factor_non_redundant<'a>(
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
pub(crate) fn factor_gram<'a>(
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
