//! A = L·Lᵀ.

use super::error::{MAX_DIM, NotPositiveDefinite};
use super::shared::{
    iteration_start, norm, positive_finite, reciprocal_diagonal, solution,
    triangular_singular_value_lower_bound,
};
use super::storage::{Entries, EntriesMut, Square};

/// The Cholesky factorisation A = L·Lᵀ of a symmetric positive definite n×n matrix A, L
/// lower triangular with a positive diagonal, held in the storage A was given in: L in its
/// lower triangle (the strict upper triangle is neither read nor written, so only A's lower
/// triangle and diagonal need be filled).
///
/// For j = 0..n: L_jj = √(A_jj − Σ_{k<j} L_jk²), then L_ij = (A_ij − Σ_{k<j} L_ik·L_jk)/L_jj
/// for i > j.
#[derive(Debug, Clone, Copy)]
pub struct Cholesky<S> {
    pub(super) l: S,
}

impl<S: Square> Cholesky<S> {
    /// Factorises `a` in place; [`NotPositiveDefinite`] at the first pivot
    /// A_jj − Σ_{k<j} L_jk² that is not positive and finite (a NaN included).
    #[inline(always)]
    pub fn factor(mut a: S) -> Result<Self, NotPositiveDefinite> {
        factor(&mut a)?;
        Ok(Self { l: a })
    }

    /// Solves A·x = L·Lᵀ·x = b in place (`b` becomes x): L·y = b forward, then Lᵀ·x = y
    /// back. Uses the first n values of `b`; a shorter `b` is filled with NaN.
    #[inline(always)]
    pub fn solve_in_place(&self, b: &mut [f64]) {
        substitute(&self.l, b);
    }

    /// L_ii (i < n).
    #[inline(always)]
    pub(crate) fn diagonal(&self, i: usize) -> f64 {
        self.l.at(i, i)
    }

    /// Estimates the smallest eigenvalue of A = L·Lᵀ by inverse iteration:
    /// xₖ₊₁ = A⁻¹·xₖ/‖·‖, λ_min ≈ 1/‖A⁻¹·xₖ‖ for unit xₖ, `iterations` (at least one)
    /// solves from a fixed start (deterministic). The estimate converges from above at the
    /// rate λ_min/λ₂, fastest exactly when λ_min is small, which is when it is used
    /// (singularity checks).
    #[inline]
    // Indices < n ≤ MAX_DIM into the scratch arrays: the storage's guarantee.
    #[allow(clippy::indexing_slicing)]
    pub fn smallest_eigenvalue(&self, iterations: usize) -> f64 {
        let (l, n) = (&self.l, self.l.dim());
        let inverse = reciprocal_diagonal(l);
        let mut x: [f64; MAX_DIM] = iteration_start(n);
        // The estimate only feeds a threshold test: the solves multiply by the reciprocal
        // pivots (divisions dominate the cost at these sizes), and each iterate is
        // normalised by the 1/‖·‖ of the previous step.
        let mut scale = 1.0 / norm(&x[..n]);
        let mut lambda = f64::INFINITY;
        for _ in 0..iterations.max(1) {
            for v in &mut x[..n] {
                *v *= scale;
            }
            let x = &mut x[..n];
            for i in 0..n {
                let mut s = x[i];
                for k in 0..i {
                    s -= l.at(i, k) * x[k];
                }
                x[i] = s * inverse[i];
            }
            for i in (0..n).rev() {
                let mut s = x[i];
                for k in (i + 1)..n {
                    s -= l.at(k, i) * x[k];
                }
                x[i] = s * inverse[i];
            }
            scale = 1.0 / norm(x);
            lambda = scale;
        }
        lambda
    }

    /// A lower bound of σ_min(L) = √λ_min(A), 1/‖L⁻¹‖_F ≤ 1/‖L⁻¹‖₂, from the explicit
    /// inverse of L: a cheap certificate that A is far from singular (when it clears a
    /// threshold, so does √λ_min, and no inverse iteration is needed).
    #[inline(always)]
    pub fn singular_value_lower_bound(&self) -> f64 {
        triangular_singular_value_lower_bound(&self.l, true, false)
    }
}

/// The factorisation of [`Cholesky`] in place.
#[inline(always)]
fn factor<S: EntriesMut>(a: &mut S) -> Result<(), NotPositiveDefinite> {
    let n = a.dim();
    for j in 0..n {
        let mut d = a.at(j, j);
        for k in 0..j {
            d -= a.at(j, k) * a.at(j, k);
        }
        if !positive_finite(d) {
            return Err(NotPositiveDefinite { index: j, pivot: d });
        }
        let d = libm::sqrt(d);
        *a.at_mut(j, j) = d;
        for i in (j + 1)..n {
            let mut s = a.at(i, j);
            for k in 0..j {
                s -= a.at(i, k) * a.at(j, k);
            }
            *a.at_mut(i, j) = s / d;
        }
    }
    Ok(())
}

/// L·Lᵀ·x = b in place with the factor L in the lower triangle of `l`.
#[inline(always)]
// i, k < n: `b` holds n values (`solution`).
#[allow(clippy::indexing_slicing)]
pub(super) fn substitute<S: Entries>(l: &S, b: &mut [f64]) {
    let n = l.dim();
    let Some(b) = solution(b, n) else {
        return;
    };
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= l.at(i, k) * b[k];
        }
        b[i] = s / l.at(i, i);
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in (i + 1)..n {
            s -= l.at(k, i) * b[k];
        }
        b[i] = s / l.at(i, i);
    }
}
