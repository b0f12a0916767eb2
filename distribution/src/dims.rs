//! [`Dims`], the dimensions of one slice-form problem, and the shape and finiteness checks
//! every public function runs on entry.

use crate::error::DistributionError;
use crate::linalg::{LinalgError, MAX_DIM};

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
pub(crate) fn check(dims: &Dims<'_>) -> Result<(), DistributionError> {
    if dims.actuators > MAX_DIM || dims.dof > MAX_DIM {
        return Err(DistributionError::Numerical(LinalgError::TooLarge {
            dim: dims.actuators.max(dims.dof),
        }));
    }
    Ok(())
}

/// `len` ≥ `needed`, or [`DistributionError::Length`] naming `what`.
#[inline(always)]
pub(crate) fn check_len(
    what: &'static str,
    len: usize,
    needed: usize,
) -> Result<(), DistributionError> {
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
pub(crate) fn check_shapes(
    jr: &[f64],
    dims: &Dims<'_>,
    tau: Option<&[f64]>,
) -> Result<(), DistributionError> {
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
pub(crate) fn check_finite(
    jr: &[f64],
    dims: &Dims<'_>,
    tau: &[f64],
) -> Result<(), DistributionError> {
    let jr = jr.get(..dims.actuators * dims.dof).unwrap_or(jr);
    let tau = tau.get(..dims.dof).unwrap_or(tau);
    first_non_finite(jr, tau)
}

/// [`DistributionError::NonFinite`] naming the first value of `jr` (row-major), else of
/// `tau`, that is not finite; `Ok` where every value is.
#[inline(always)]
pub(crate) fn first_non_finite(jr: &[f64], tau: &[f64]) -> Result<(), DistributionError> {
    if let Some(index) = jr.iter().position(|x| !x.is_finite()) {
        return Err(DistributionError::NonFinite { what: "J_r", index });
    }
    if let Some(index) = tau.iter().position(|x| !x.is_finite()) {
        return Err(DistributionError::NonFinite {
            what: "tau_req",
            index,
        });
    }
    Ok(())
}
