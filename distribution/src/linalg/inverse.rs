//! Explicit inverses of fixed-size factorisations, for code that multiplies by an inverse
//! several times and needs its norm anyway (the kernel cycle's distribution,
//! [`crate::fixed`]).
//!
//! A triangular solve is a chain of dependent divisions; with the inverse formed once, each
//! solution becomes a matrix–vector product whose rows run in parallel, and the Frobenius
//! norm of the inverse gives the singularity certificate σ_min(A) ≥ 1/‖A⁻¹‖_F for free.
//! Every division is a reciprocal of a pivot, taken once. The pivoting and the failure
//! rules are those of [`Lu`](super::Lu) and [`Cholesky`](super::Cholesky); the values agree
//! with their solves to rounding.

// Every index below is a loop variable i, j, k < N into an array of that size.
#![allow(clippy::indexing_slicing)]

use super::error::{MAX_DIM, NotPositiveDefinite, Singular};
use super::shared::{iteration_start, positive_finite};

/// P·A = L·U with partial pivoting: the factors in one array (L below the diagonal, its
/// unit diagonal implied; U on and above it), the reciprocals 1/U_kk, and P as `order`
/// (row r of P·A is row `order[r]` of A). [`Singular`] as [`Lu`](super::Lu) decides it: a
/// column whose largest remaining entry is at most n·ε·max|A_ij| or not finite.
#[inline(always)]
#[allow(clippy::type_complexity)]
pub fn lu_factor<const N: usize>(
    mut lu: [[f64; N]; N],
) -> Result<([[f64; N]; N], [f64; N], [usize; N]), Singular> {
    let mut order: [usize; N] = core::array::from_fn(|r| r);
    let scale = lu.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
    let tiny = scale * f64::EPSILON * N as f64;
    let mut reciprocal = [0.0; N];
    for k in 0..N {
        // The pivot: the first largest |entry| of column k from row k down, brought to row k
        // by a swap with each larger row in turn (the same choice as a search then one swap,
        // and the rows below keep the same set, so the factors agree; fixed indices keep
        // the rows in registers).
        for i in (k + 1)..N {
            if lu[i][k].abs() > lu[k][k].abs() {
                lu.swap(k, i);
                order.swap(k, i);
            }
        }
        if !(lu[k][k].abs() > tiny) || !lu[k][k].is_finite() {
            return Err(Singular { index: k });
        }
        let d = 1.0 / lu[k][k];
        reciprocal[k] = d;
        for i in (k + 1)..N {
            let f = lu[i][k] * d;
            lu[i][k] = f;
            for j in (k + 1)..N {
                lu[i][j] -= f * lu[k][j];
            }
        }
    }
    Ok((lu, reciprocal, order))
}

/// A⁻¹ by P·A = L·U ([`lu_factor`]): A⁻¹ = U⁻¹·L⁻¹·P, with
/// (U⁻¹)_ij = −(Σ_{i<k≤j} U_ik·(U⁻¹)_kj)/U_ii and (L⁻¹)_ij = −Σ_{j≤k<i} L_ik·(L⁻¹)_kj,
/// multiplied without the zeros of either triangle; [`Singular`] where the factorisation
/// is.
#[inline(always)]
pub fn lu_inverse<const N: usize>(a: [[f64; N]; N]) -> Result<[[f64; N]; N], Singular> {
    let (lu, reciprocal, order) = lu_factor(a)?;
    let lower = unit_lower_inverse(&lu);
    let upper = upper_inverse(&lu, &reciprocal);
    // (U⁻¹·L⁻¹)·P = A⁻¹: column r of U⁻¹·L⁻¹ is column order[r] of A⁻¹.
    let product = upper_times_lower(&upper, &lower);
    let mut inverse = [[0.0; N]; N];
    for (r, &column) in order.iter().enumerate() {
        for i in 0..N {
            inverse[i][column] = product[i][r];
        }
    }
    Ok(inverse)
}

/// C⁻¹ for the Cholesky factor C (lower, A = C·Cᵀ) of the symmetric matrix whose lower
/// triangle is `a`: C_jj = √(A_jj − Σ_k C_jk²), C_ij = (A_ij − Σ_k C_ik·C_jk)/C_jj, then
/// (C⁻¹)_ij = −(Σ_{j≤k<i} C_ik·(C⁻¹)_kj)/C_ii. [`NotPositiveDefinite`] at the first pivot
/// that is not positive and finite, as [`Cholesky`](super::Cholesky).
#[inline(always)]
pub fn cholesky_factor_inverse<const N: usize>(
    mut a: [[f64; N]; N],
) -> Result<[[f64; N]; N], NotPositiveDefinite> {
    let mut reciprocal = [0.0; N];
    for j in 0..N {
        let mut d = a[j][j];
        for k in 0..j {
            d -= a[j][k] * a[j][k];
        }
        if !positive_finite(d) {
            return Err(NotPositiveDefinite { index: j, pivot: d });
        }
        let d = libm::sqrt(d);
        let inverse = 1.0 / d;
        a[j][j] = d;
        reciprocal[j] = inverse;
        for i in (j + 1)..N {
            let mut s = a[i][j];
            for k in 0..j {
                s -= a[i][k] * a[j][k];
            }
            a[i][j] = s * inverse;
        }
    }
    let mut inverse = [[0.0; N]; N];
    for j in 0..N {
        inverse[j][j] = reciprocal[j];
        for i in (j + 1)..N {
            inverse[i][j] = -(j..i).map(|k| a[i][k] * inverse[k][j]).sum::<f64>() * reciprocal[i];
        }
    }
    Ok(inverse)
}

/// A⁻¹ of the symmetric positive definite matrix whose lower triangle is `a`, by
/// A = L·D·Lᵀ (L unit lower): d_j = A_jj − Σ_k L_jk²·d_k,
/// L_ij = (A_ij − Σ_k L_ik·L_jk·d_k)/d_j, then A⁻¹ = L⁻ᵀ·D⁻¹·L⁻¹,
/// (A⁻¹)_ab = Σ_{k ≥ max(a, b)} (L⁻¹)_ka·(L⁻¹)_kb/d_k — no square roots, one reciprocal per
/// pivot. [`NotPositiveDefinite`] at the first pivot d_j that is not positive and finite,
/// as [`Cholesky`](super::Cholesky) decides (its pivots are √d_j).
#[inline(always)]
pub fn symmetric_inverse<const N: usize>(
    mut a: [[f64; N]; N],
) -> Result<[[f64; N]; N], NotPositiveDefinite> {
    let mut reciprocal = [0.0; N];
    let mut pivot = [0.0; N];
    for j in 0..N {
        let d = a[j][j] - (0..j).map(|k| a[j][k] * a[j][k] * pivot[k]).sum::<f64>();
        if !positive_finite(d) {
            return Err(NotPositiveDefinite { index: j, pivot: d });
        }
        pivot[j] = d;
        reciprocal[j] = 1.0 / d;
        for i in (j + 1)..N {
            let s = a[i][j] - (0..j).map(|k| a[i][k] * a[j][k] * pivot[k]).sum::<f64>();
            a[i][j] = s * reciprocal[j];
        }
    }
    let lower = unit_lower_inverse(&a);
    // The lower triangle, mirrored: the inverse is exactly symmetric.
    let mut inverse = [[0.0; N]; N];
    for i in 0..N {
        for j in 0..=i {
            let v = (i..N)
                .map(|k| lower[k][i] * reciprocal[k] * lower[k][j])
                .sum();
            inverse[i][j] = v;
            inverse[j][i] = v;
        }
    }
    Ok(inverse)
}

/// ‖a‖_F² = Σ_ij a_ij².
#[inline(always)]
pub fn frobenius_squared<const N: usize>(a: &[[f64; N]; N]) -> f64 {
    let mut sum = 0.0;
    for row in a {
        for v in row {
            sum += v * v;
        }
    }
    sum
}

/// The smallest eigenvalue of the SPD matrix B⁻¹·A⁻¹ given its inverse as the product a·b
/// (so for X = b⁻¹: a·b = (Xᵀ·X)⁻¹ when a = bᵀ), by `iterations` steps of inverse iteration
/// from the factorisations' fixed start: xₖ₊₁ = a·b·xₖ/‖·‖, λ_min ≈ 1/‖a·b·xₖ‖ for unit
/// xₖ. Only a near-singular matrix needs it (cold).
#[cold]
pub fn smallest_eigenvalue_from_inverse<const N: usize>(
    a: &[[f64; N]; N],
    b: &[[f64; N]; N],
    iterations: usize,
) -> f64 {
    const { assert!(N <= MAX_DIM, "the factorisations support N ≤ MAX_DIM") };
    let start = iteration_start(N);
    let mut x: [f64; N] = core::array::from_fn(|i| start[i]);
    let mut scale = 1.0 / libm::sqrt(dot(&x, &x));
    let mut lambda = f64::INFINITY;
    for _ in 0..iterations {
        let unit = x.map(|v| v * scale);
        x = multiply_vector(a, &multiply_vector(b, &unit));
        scale = 1.0 / libm::sqrt(dot(&x, &x));
        lambda = scale;
    }
    lambda
}

/// The inverse of the unit lower triangle of `lu` (its diagonal taken as 1; the entries
/// on and above it are not read).
#[inline(always)]
fn unit_lower_inverse<const N: usize>(lu: &[[f64; N]; N]) -> [[f64; N]; N] {
    let mut inverse = [[0.0; N]; N];
    for j in 0..N {
        inverse[j][j] = 1.0;
        for i in (j + 1)..N {
            inverse[i][j] = -(j..i).map(|k| lu[i][k] * inverse[k][j]).sum::<f64>();
        }
    }
    inverse
}

/// The inverse of the upper triangle of `lu`, whose diagonal has the reciprocals
/// `reciprocal`.
#[inline(always)]
fn upper_inverse<const N: usize>(lu: &[[f64; N]; N], reciprocal: &[f64; N]) -> [[f64; N]; N] {
    let mut inverse = [[0.0; N]; N];
    for j in 0..N {
        inverse[j][j] = reciprocal[j];
        for i in (0..j).rev() {
            inverse[i][j] =
                -((i + 1)..=j).map(|k| lu[i][k] * inverse[k][j]).sum::<f64>() * reciprocal[i];
        }
    }
    inverse
}

/// u·l for u upper and l lower triangular: (u·l)_ij = Σ_{k ≥ max(i, j)} u_ik·l_kj.
#[inline(always)]
fn upper_times_lower<const N: usize>(u: &[[f64; N]; N], l: &[[f64; N]; N]) -> [[f64; N]; N] {
    core::array::from_fn(|i| {
        core::array::from_fn(|j| (i.max(j)..N).map(|k| u[i][k] * l[k][j]).sum())
    })
}

/// a·x.
#[inline(always)]
pub(crate) fn multiply_vector<const N: usize>(a: &[[f64; N]; N], x: &[f64; N]) -> [f64; N] {
    core::array::from_fn(|i| dot(&a[i], x))
}

/// aᵀ.
#[inline(always)]
pub(crate) fn transpose<const N: usize>(a: &[[f64; N]; N]) -> [[f64; N]; N] {
    core::array::from_fn(|i| core::array::from_fn(|j| a[j][i]))
}

/// a·b.
#[inline(always)]
pub(crate) fn dot<const N: usize>(a: &[f64; N], b: &[f64; N]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}
