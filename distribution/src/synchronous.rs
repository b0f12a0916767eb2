//! The synchronous gain K_sync = (K_cᵀ·We·K_c + Wu)⁻¹·K_cᵀ·We from the coordination
//! matrix.

use crate::dims::check_len;
use crate::error::DistributionError;
use crate::linalg::{Cholesky, LinalgError, MAX_DIM, RowMajor};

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
