//! LU of J_nr in a fixed pivot order: J_nr's rows taken in the order Π chosen once
//! ([`pivot_order`]), factorised without row exchanges, so that every index is a constant
//! of the unrolled code and the factors stay in registers.
//!
//! Partial pivoting exchanges rows so that every multiplier |l_ik| ≤ 1; its choices
//! change only where the configuration moves far (they are comparisons of entries of
//! J_r). The fixed order keeps its factors while each multiplier stays under
//! [`GROWTH`] — threshold pivoting with the threshold 1/[`GROWTH`], which bounds the
//! growth of the factors as partial pivoting does, up to a constant — and refuses
//! otherwise, for the caller to pivot.
//!
//! The rank certificate is the determinant bound (Hong and Pan, 1992): with the singular
//! values σ₁ ≥ … ≥ σ_N, |det J_nr| = Π σ_i and, by the mean inequality,
//! Π_{i<N} σ_i ≤ (Σ_{i<N} σ_i² / (N − 1))^((N−1)/2) ≤ (‖J_nr‖_F² / (N − 1))^((N−1)/2), so
//!
//! ```text
//!     σ_N² ≥ det² · ((N − 1) / ‖J_nr‖_F²)^(N−1),     det = Π u_kk
//! ```
//!
//! from the pivots and the entries alone (no inverse). It is weaker than 1/‖J_nr⁻¹‖_F by
//! the spread of the other singular values, which for a Jacobian away from singularity
//! is a factor far above any threshold's margin; where it does not certify, the caller's
//! exact rule decides.

// Every index below is a loop variable i, j, k < N (or < R) into an array of that size,
// an entry of `pivots` (checked to be a permutation of 0..N) or a partition row checked
// against A by the caller.
#![allow(clippy::indexing_slicing)]

use crate::linalg::inverse::lu_factor;

/// The largest multiplier |l_ik| the fixed order accepts (threshold pivoting at 1/4:
/// partial pivoting's bound 1 with room for the order to serve a neighbourhood of the
/// configuration it was chosen at).
pub const GROWTH: f64 = 4.0;

/// Partial pivoting's row order of J_nr (the `position` rows of `jr`), as a permutation
/// of 0..N: entry r is the position row that becomes pivot r
/// ([`lu_factor`]'s P). The natural order 0, 1, …, N − 1
/// where J_nr is singular or not finite, or a `position` row is past A (any order gives
/// correct results; a good one only saves the pivoting).
// Every index is a `position` entry, checked below A first.
#[allow(clippy::indexing_slicing)]
pub fn pivot_order<const N: usize, const A: usize>(
    jr: &[[f64; N]; A],
    position: &[usize; N],
) -> [usize; N] {
    let natural: [usize; N] = core::array::from_fn(|r| r);
    if position.iter().any(|&row| row >= A) {
        return natural;
    }
    let j_nr: [[f64; N]; N] = core::array::from_fn(|r| jr[position[r]]);
    lu_factor(j_nr).map_or(natural, |(_, _, order)| order)
}

/// Whether the kernel cycle's distribution keeps the fixed order `pivots` at `jr`
/// (every multiplier under [`GROWTH`], the determinant bound certifying `threshold`), as
/// [`super::cycle_forces`] decides it; `false` means it pivots instead (the same values,
/// more time). For tests and benchmarks of a mechanism's workspace; `position` rows must be
/// below A.
pub fn stands<const N: usize, const A: usize>(
    jr: &[[f64; N]; A],
    position: &[usize; N],
    pivots: &[usize; N],
    threshold: f64,
) -> bool {
    position.iter().all(|&row| row < A)
        && Factors::new(jr, position, pivots).is_some_and(|f| f.certifies(threshold))
}

/// Π·J_nr = L·U in the fixed order: `lu` holds L below its diagonal (unit diagonal
/// implied) and U on and above it, `reciprocal` the 1/u_kk, `order` Π (row r of Π·J_nr is
/// position row `order[r]`).
pub(super) struct Factors<const N: usize> {
    lu: [[f64; N]; N],
    reciprocal: [f64; N],
    order: [usize; N],
    /// ‖J_nr‖_F².
    frobenius_squared: f64,
}

impl<const N: usize> Factors<N> {
    /// The factors of J_nr (the `position` rows of `jr`) in the order `pivots`, or `None`
    /// where `pivots` is not a permutation of 0..N, a pivot vanishes or a multiplier
    /// exceeds [`GROWTH`] (or is not finite).
    #[inline(always)]
    pub(super) fn new<const A: usize>(
        jr: &[[f64; N]; A],
        position: &[usize; N],
        pivots: &[usize; N],
    ) -> Option<Self> {
        if !is_permutation(pivots) {
            return None;
        }
        let mut lu: [[f64; N]; N] = core::array::from_fn(|r| jr[position[pivots[r]]]);
        let frobenius_squared = lu.iter().flatten().map(|v| v * v).sum();
        let mut reciprocal = [0.0; N];
        let mut stands = true;
        for k in 0..N {
            let d = 1.0 / lu[k][k];
            reciprocal[k] = d;
            for i in (k + 1)..N {
                let f = lu[i][k] * d;
                // False for a NaN or infinite multiplier (a zero pivot) as well.
                stands &= f.abs() <= GROWTH;
                lu[i][k] = f;
                for j in (k + 1)..N {
                    lu[i][j] -= f * lu[k][j];
                }
            }
        }
        // A vanishing last pivot has no multiplier to show it: 1/0 is not finite.
        stands &= reciprocal.last().is_none_or(|r| r.is_finite());
        stands.then_some(Self {
            lu,
            reciprocal,
            order: *pivots,
            frobenius_squared,
        })
    }

    /// Whether the determinant bound of the module doc shows σ_min(J_nr) ≥ `threshold`.
    #[inline(always)]
    pub(super) fn certifies(&self, threshold: f64) -> bool {
        let det_squared: f64 = (0..N).map(|k| self.lu[k][k] * self.lu[k][k]).product();
        let ratio = (N as f64 - 1.0) / self.frobenius_squared;
        let bound_squared = (1..N).fold(det_squared, |b, _| b * ratio);
        bound_squared >= threshold * threshold
    }

    /// x = J_nr⁻ᵀ·b: Uᵀ·z = b forward, Lᵀ·w = z backward, x = Πᵀ·w (x at position row
    /// order[r] is w_r), with the reciprocals of the pivots.
    #[inline(always)]
    fn solve_transposed(&self, b: &[f64; N]) -> [f64; N] {
        let mut z = [0.0; N];
        for k in 0..N {
            let s: f64 = (0..k).map(|i| self.lu[i][k] * z[i]).sum();
            z[k] = (b[k] - s) * self.reciprocal[k];
        }
        for k in (0..N).rev() {
            let s: f64 = ((k + 1)..N).map(|i| self.lu[i][k] * z[i]).sum();
            z[k] -= s;
        }
        let mut x = [0.0; N];
        for (r, &row) in self.order.iter().enumerate() {
            x[row] = z[r];
        }
        x
    }

    /// f_nr = J_nr⁻ᵀ·τ and K_c = J_nr⁻ᵀ·J_Rᵀ, J_R the `force` rows of `jr`.
    #[inline(always)]
    pub(super) fn solve_forces<const A: usize, const R: usize>(
        &self,
        jr: &[[f64; N]; A],
        tau: &[f64; N],
        force: &[usize; R],
        f_nr: &mut [f64; N],
        kc: &mut [[f64; R]; N],
    ) {
        *f_nr = self.solve_transposed(tau);
        for (c, &row) in force.iter().enumerate() {
            let column = self.solve_transposed(&jr[row]);
            for i in 0..N {
                kc[i][c] = column[i];
            }
        }
    }
}

/// Whether `order` holds each of 0..N once.
#[inline(always)]
fn is_permutation<const N: usize>(order: &[usize; N]) -> bool {
    let mut seen = [false; N];
    for &r in order {
        match seen.get_mut(r) {
            Some(s) if !*s => *s = true,
            _ => return false,
        }
    }
    true
}
