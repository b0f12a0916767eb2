//! The bounded distribution: the least-norm forces within ±limits that keep J_rᵀ·f = τ_req
//! exactly, by enumerating the active sets in the null space of J_rᵀ.

use crate::dims::{Dims, check_len, check_shapes};
use crate::error::DistributionError;
use crate::factor::factor_gram;
use crate::linalg::{Cholesky, LinalgError, MAX_DIM, RowMajor};
use crate::minimum_norm::minimum_norm_forces;
use crate::settings::DistributionSettings;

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
pub(crate) fn null_space_basis(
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
