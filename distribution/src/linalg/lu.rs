//! P·A = L·U.

use super::error::{MAX_DIM, Singular};
use super::shared::{
    iteration_start, norm, reciprocal_diagonal, solution, triangular_singular_value_lower_bound,
};
use super::storage::{EntriesMut, Square};

/// The LU factorisation with partial pivoting P·A = L·U of a square n×n matrix A, L unit
/// lower triangular, U upper triangular, P the row permutation: held in the storage A was
/// given in, L's strict lower triangle in its strict lower triangle and U in its upper
/// triangle and diagonal, with the row interchanges.
///
/// For k = 0..n: the row p ≥ k with the largest |A_pk| is swapped into row k, then for
/// i > k L_ik = A_ik/A_kk and A_ij ← A_ij − L_ik·A_kj (j > k).
#[derive(Debug, Clone, Copy)]
pub struct Lu<S> {
    pub(super) lu: S,
    /// Row `pivots[k]` (≥ k, < n) was swapped into row k at step k.
    pub(super) pivots: [usize; MAX_DIM],
}

impl<S: Square> Lu<S> {
    /// Factorises `a` in place; [`Singular`] at the first column whose largest remaining
    /// entry is at most n·ε·max|A_ij| in magnitude or not finite.
    #[inline(always)]
    pub fn factor(mut a: S) -> Result<Self, Singular> {
        let mut pivots = [0; MAX_DIM];
        factor(&mut a, &mut pivots)?;
        Ok(Self { lu: a, pivots })
    }

    /// Solves A·x = b in place (`b` becomes x): P·b, then L·y = P·b forward and U·x = y
    /// back. Uses the first n values of `b`; a shorter `b` is filled with NaN.
    #[inline(always)]
    // i, k < n and pivots < n: `b` holds n values (`solution`), the pivots are rows.
    #[allow(clippy::indexing_slicing)]
    pub fn solve_in_place(&self, b: &mut [f64]) {
        let (lu, n) = (&self.lu, self.lu.dim());
        let Some(b) = solution(b, n) else {
            return;
        };
        for k in 0..n {
            b.swap(k, self.pivots[k]);
        }
        for i in 0..n {
            let mut s = b[i];
            for k in 0..i {
                s -= lu.at(i, k) * b[k];
            }
            b[i] = s;
        }
        for i in (0..n).rev() {
            let mut s = b[i];
            for k in (i + 1)..n {
                s -= lu.at(i, k) * b[k];
            }
            b[i] = s / lu.at(i, i);
        }
    }

    /// Solves Aᵀ·x = b in place (`b` becomes x) with Aᵀ = Uᵀ·Lᵀ·P: Uᵀ·y = b forward,
    /// Lᵀ·z = y back, then x = Pᵀ·z. Uses the first n values of `b`; a shorter `b` is
    /// filled with NaN.
    #[inline(always)]
    // i, k < n and pivots < n: `b` holds n values (`solution`), the pivots are rows.
    #[allow(clippy::indexing_slicing)]
    pub fn solve_transpose_in_place(&self, b: &mut [f64]) {
        let (lu, n) = (&self.lu, self.lu.dim());
        let Some(b) = solution(b, n) else {
            return;
        };
        for i in 0..n {
            let mut s = b[i];
            for k in 0..i {
                s -= lu.at(k, i) * b[k];
            }
            b[i] = s / lu.at(i, i);
        }
        for i in (0..n).rev() {
            let mut s = b[i];
            for k in (i + 1)..n {
                s -= lu.at(k, i) * b[k];
            }
            b[i] = s;
        }
        for k in (0..n).rev() {
            b.swap(k, self.pivots[k]);
        }
    }

    /// Estimates the smallest singular value of A by inverse iteration on
    /// (Aᵀ·A)⁻¹ = A⁻¹·A⁻ᵀ, `iterations` (at least one) steps from a fixed start (see
    /// [`Cholesky::smallest_eigenvalue`](super::Cholesky::smallest_eigenvalue) for the
    /// convergence remark).
    #[inline]
    // Indices < n ≤ MAX_DIM into the scratch arrays: the storage's guarantee.
    #[allow(clippy::indexing_slicing)]
    pub fn smallest_singular_value(&self, iterations: usize) -> f64 {
        let (lu, n) = (&self.lu, self.lu.dim());
        // σ(A) does not depend on the row order (the pivots): (Aᵀ·A)⁻¹ = U⁻¹·L⁻¹·L⁻ᵀ·U⁻ᵀ.
        let inverse = reciprocal_diagonal(lu);
        let mut x = iteration_start(n);
        // As in `Cholesky::smallest_eigenvalue`: reciprocal pivots, normalisation by the
        // previous step's 1/‖·‖.
        let mut scale = 1.0 / norm(&x[..n]);
        let mut sigma = f64::INFINITY;
        for _ in 0..iterations.max(1) {
            let b = &mut x[..n];
            for v in b.iter_mut() {
                *v *= scale;
            }
            // Aᵀ·y = x: Uᵀ, then Lᵀ (then Pᵀ, see below).
            for i in 0..n {
                let mut s = b[i];
                for k in 0..i {
                    s -= lu.at(k, i) * b[k];
                }
                b[i] = s * inverse[i];
            }
            for i in (0..n).rev() {
                let mut s = b[i];
                for k in (i + 1)..n {
                    s -= lu.at(k, i) * b[k];
                }
                b[i] = s;
            }
            // (Pᵀ, then P of A·z = y, cancel.) A·z = y: L, then U.
            for i in 0..n {
                let mut s = b[i];
                for k in 0..i {
                    s -= lu.at(i, k) * b[k];
                }
                b[i] = s;
            }
            for i in (0..n).rev() {
                let mut s = b[i];
                for k in (i + 1)..n {
                    s -= lu.at(i, k) * b[k];
                }
                b[i] = s * inverse[i];
            }
            scale = 1.0 / norm(b);
            sigma = libm::sqrt(scale);
        }
        sigma
    }

    /// A lower bound of the smallest singular value of A, σ_min(A) ≥ σ_min(L)·σ_min(U),
    /// each bounded by 1/‖T⁻¹‖_F from the triangle's explicit inverse: a cheap
    /// certificate (when it clears a threshold, so does σ_min, and no inverse iteration is
    /// needed).
    #[inline(always)]
    pub fn singular_value_lower_bound(&self) -> f64 {
        triangular_singular_value_lower_bound(&self.lu, true, true)
            * triangular_singular_value_lower_bound(&self.lu, false, false)
    }
}

/// The factorisation of [`Lu`] in place, the interchanges into `pivots`.
#[inline(always)]
// k < n ≤ MAX_DIM into `pivots`: the storage's guarantee.
#[allow(clippy::indexing_slicing)]
fn factor<S: EntriesMut>(a: &mut S, pivots: &mut [usize; MAX_DIM]) -> Result<(), Singular> {
    let n = a.dim();
    let mut scale = 0.0f64;
    for i in 0..n {
        for j in 0..n {
            scale = scale.max(a.at(i, j).abs());
        }
    }
    let tiny = scale * f64::EPSILON * n as f64;
    for k in 0..n {
        let mut p = k;
        for i in (k + 1)..n {
            if a.at(i, k).abs() > a.at(p, k).abs() {
                p = i;
            }
        }
        pivots[k] = p;
        if a.at(p, k).abs() <= tiny || !a.at(p, k).is_finite() {
            return Err(Singular { index: k });
        }
        if p != k {
            for j in 0..n {
                let row_k = a.at(k, j);
                *a.at_mut(k, j) = a.at(p, j);
                *a.at_mut(p, j) = row_k;
            }
        }
        let d = a.at(k, k);
        for i in (k + 1)..n {
            let f = a.at(i, k) / d;
            *a.at_mut(i, k) = f;
            for j in (k + 1)..n {
                let u = a.at(k, j);
                *a.at_mut(i, j) -= f * u;
            }
        }
    }
    Ok(())
}
