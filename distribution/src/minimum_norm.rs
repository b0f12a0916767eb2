//! The minimum-norm forces f_r = J_r·(J_rᵀ·J_r)⁻¹·τ_req of all actuators and the paper's
//! clipping of them to the limits.

use crate::dims::{Dims, check_finite, check_shapes};
use crate::error::DistributionError;
use crate::factor::factor_gram;
use crate::linalg::MAX_DIM;
use crate::settings::DistributionSettings;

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
