//! A = L·D·Lᵀ.

use super::error::NotPositiveDefinite;
use super::shared::{positive_finite, solution};
use super::storage::{Entries, EntriesMut, Square};

/// The LDLᵀ factorisation A = L·D·Lᵀ of a symmetric positive definite n×n matrix A, L unit
/// lower triangular and D diagonal and positive: the Cholesky factorisation without its
/// square roots (L·D^½ is the Cholesky factor), and its solves multiply by 1/D where the
/// Cholesky solves divide twice by L_ii. Held in the storage A was given in: L's strict
/// lower triangle in its strict lower triangle, 1/D on its diagonal, and L_ij·D_j at
/// (j, i) in its strict upper triangle (the factorisation's scratch).
///
/// For j = 0..n: D_j = A_jj − Σ_{k<j} L_jk·D_k·L_jk, then for i > j
/// L_ij·D_j = A_ij − Σ_{k<j} L_ik·(L_jk·D_k) and L_ij = (L_ij·D_j)·(1/D_j).
#[derive(Debug, Clone, Copy)]
pub struct Ldlt<S> {
    pub(super) factors: S,
}

impl<S: Square> Ldlt<S> {
    /// Factorises `a` in place (its lower triangle and diagonal are read);
    /// [`NotPositiveDefinite`] at the first D_j that is not positive and finite (a NaN
    /// included).
    #[inline(always)]
    pub fn factor(mut a: S) -> Result<Self, NotPositiveDefinite> {
        factor(&mut a)?;
        Ok(Self { factors: a })
    }

    /// Solves A·x = L·D·Lᵀ·x = b in place (`b` becomes x): L·y = b forward, then
    /// Lᵀ·x = D⁻¹·y back. Uses the first n values of `b`; a shorter `b` is filled with NaN.
    #[inline(always)]
    pub fn solve_in_place(&self, b: &mut [f64]) {
        substitute(&self.factors, b);
    }
}

/// The factorisation of [`Ldlt`] in place.
#[inline(always)]
fn factor<S: EntriesMut>(m: &mut S) -> Result<(), NotPositiveDefinite> {
    let n = m.dim();
    for j in 0..n {
        // m(k, j) (k < j) holds L_jk·D_k.
        let mut d = m.at(j, j);
        for k in 0..j {
            d -= m.at(j, k) * m.at(k, j);
        }
        if !positive_finite(d) {
            return Err(NotPositiveDefinite { index: j, pivot: d });
        }
        let inverse = 1.0 / d;
        *m.at_mut(j, j) = inverse;
        for i in (j + 1)..n {
            let mut u = m.at(i, j);
            for k in 0..j {
                u -= m.at(i, k) * m.at(k, j);
            }
            *m.at_mut(j, i) = u;
            *m.at_mut(i, j) = u * inverse;
        }
    }
    Ok(())
}

/// L·D·Lᵀ·x = b in place with the factors of [`factor`] in `m`.
#[inline(always)]
// i, k < n: `b` holds n values (`solution`).
#[allow(clippy::indexing_slicing)]
fn substitute<S: Entries>(m: &S, b: &mut [f64]) {
    let n = m.dim();
    let Some(b) = solution(b, n) else {
        return;
    };
    // Forward: L·y = b.
    for i in 1..n {
        let mut v = b[i];
        for k in 0..i {
            v -= m.at(i, k) * b[k];
        }
        b[i] = v;
    }
    // D⁻¹, then back: Lᵀ·x = D⁻¹·y.
    for i in (0..n).rev() {
        let mut v = b[i] * m.at(i, i);
        for k in (i + 1)..n {
            v -= m.at(k, i) * b[k];
        }
        b[i] = v;
    }
}
