//! The position actuators' forces f_nr = J_nr⁻ᵀ·τ_req and the coordination matrix
//! K_c = J_d⁻ᵀ·J_Rᵀ, both from the LU factors of J_nr.

use crate::dims::{Dims, check_finite, check_len, check_shapes};
use crate::error::DistributionError;
use crate::factor::{Scratch, factor_non_redundant};
use crate::linalg::{Lu, MAX_DIM};
use crate::settings::DistributionSettings;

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
