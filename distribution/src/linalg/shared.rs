//! What the factorisations share: the test of a pivot, the right-hand side of a solve,
//! and the pieces of their estimates.

use super::error::MAX_DIM;
use super::storage::Entries;

/// Whether a pivot of a factorisation of a symmetric positive definite matrix is usable:
/// positive and finite (a NaN is not). Written as two comparisons: with `is_finite` the
/// compiler merges the tests into a classification of the bits that costs about four
/// times the instructions, in the plant's innermost loop.
#[inline(always)]
pub(super) fn positive_finite(pivot: f64) -> bool {
    pivot > 0.0 && pivot <= f64::MAX
}

/// The first n values of `b` for a solve with an n×n factor, or `None` (then `b` is filled
/// with NaN) when `b` is shorter: the solves return no `Result`, and a NaN never passes
/// for a solution.
#[inline(always)]
pub(super) fn solution(b: &mut [f64], n: usize) -> Option<&mut [f64]> {
    if b.len() < n {
        b.fill(f64::NAN);
        return None;
    }
    b.get_mut(..n)
}

/// The reciprocals of the diagonal of `a`.
#[inline(always)]
// i < n ≤ MAX_DIM: the storage's guarantee.
#[allow(clippy::indexing_slicing)]
pub(super) fn reciprocal_diagonal<S: Entries>(a: &S) -> [f64; MAX_DIM] {
    let mut inverse = [0.0; MAX_DIM];
    for i in 0..a.dim() {
        inverse[i] = 1.0 / a.at(i, i);
    }
    inverse
}

/// The fixed start of the inverse iterations, x_i = 1 + 0.1·i (i < n), with no symmetry so
/// that it is not orthogonal to any eigenvector of the structured matrices mechanisms
/// produce.
#[inline(always)]
pub(super) fn iteration_start(n: usize) -> [f64; MAX_DIM] {
    let mut x = [0.0; MAX_DIM];
    for (i, xi) in x.iter_mut().enumerate().take(n) {
        *xi = 1.0 + 0.1 * i as f64;
    }
    x
}

/// The Euclidean norm.
#[inline(always)]
pub(super) fn norm(x: &[f64]) -> f64 {
    libm::sqrt(x.iter().map(|v| v * v).sum::<f64>())
}

/// A lower bound of the smallest singular value of the triangular n×n matrix T stored in
/// `a` (its lower triangle if `lower`, else its upper; with a unit diagonal if `unit`):
/// σ_min = 1/‖T⁻¹‖₂ ≥ 1/‖T⁻¹‖_F, from the explicit inverse (n³/6 multiplications, its
/// columns independent). ∞ for n = 0; 0 or NaN for a zero pivot and NaN for non-finite
/// entries, neither of which clears a threshold.
#[inline(always)]
// Indices < n ≤ MAX_DIM into the scratch arrays: the storage's guarantee.
#[allow(clippy::indexing_slicing)]
pub(super) fn triangular_singular_value_lower_bound<S: Entries>(
    a: &S,
    lower: bool,
    unit: bool,
) -> f64 {
    let n = a.dim();
    if n == 0 {
        return f64::INFINITY;
    }
    // Entry (i, j) of T, read as a lower triangle (the transpose of an upper one has the
    // same singular values).
    let t = |i: usize, j: usize| if lower { a.at(i, j) } else { a.at(j, i) };
    let mut inverse = [0.0; MAX_DIM];
    for (i, v) in inverse.iter_mut().enumerate().take(n) {
        *v = if unit { 1.0 } else { 1.0 / t(i, i) };
    }
    // Column j of T⁻¹ by forward substitution of e_j; ‖T⁻¹‖_F² accumulated.
    let mut sum = 0.0;
    for j in 0..n {
        let mut column = [0.0; MAX_DIM];
        column[j] = inverse[j];
        sum += column[j] * column[j];
        for i in (j + 1)..n {
            let mut s = 0.0;
            for k in j..i {
                s -= t(i, k) * column[k];
            }
            column[i] = s * inverse[i];
            sum += column[i] * column[i];
        }
    }
    1.0 / libm::sqrt(sum)
}
