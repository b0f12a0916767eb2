//! Small dense linear algebra on row-major slices, allocation-free, for the control cycle.
//!
//! The matrices of a mechanism are tiny (5×5, 7×5), their sizes known only per mechanism;
//! these routines work on caller-owned storage of any size up to [`MAX_DIM`], so the same
//! code serves the compiled kernels (fixed-size arrays, flattened) and the interpreter
//! (vectors). Failures are typed and carry where they happened.

/// The largest dimension the stack-allocated scratch of these routines supports.
pub const MAX_DIM: usize = 16;

/// A numerical failure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LinalgError {
    /// The matrix is not positive definite: pivot `index` was `pivot` ≤ 0.
    NotPositiveDefinite {
        /// Row of the failing pivot.
        index: usize,
        /// Its value.
        pivot: f64,
    },
    /// The matrix is singular to working precision: no usable pivot in column `index`.
    Singular {
        /// Column without a usable pivot.
        index: usize,
    },
    /// A dimension exceeds [`MAX_DIM`].
    TooLarge {
        /// The dimension.
        dim: usize,
    },
    /// A slice is shorter than the dimension needs.
    Length {
        /// Which slice: `"matrix"` or `"pivots"`.
        what: &'static str,
        /// The length the dimension needs.
        needed: usize,
        /// The slice's length.
        len: usize,
    },
}

impl core::fmt::Display for LinalgError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            LinalgError::NotPositiveDefinite { index, pivot } => {
                write!(
                    f,
                    "matrix not positive definite (pivot {index} = {pivot:e})"
                )
            }
            LinalgError::Singular { index } => write!(f, "matrix singular at column {index}"),
            LinalgError::TooLarge { dim } => {
                write!(f, "dimension {dim} exceeds the supported {MAX_DIM}")
            }
            LinalgError::Length { what, needed, len } => {
                write!(f, "{what} holds {len} values where {needed} are needed")
            }
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for LinalgError {}

#[inline]
fn check_dim(n: usize) -> Result<(), LinalgError> {
    if n > MAX_DIM {
        Err(LinalgError::TooLarge { dim: n })
    } else {
        Ok(())
    }
}

/// `slice` holds at least `needed` values.
#[inline(always)]
fn check_len(what: &'static str, slice: usize, needed: usize) -> Result<(), LinalgError> {
    if slice < needed {
        Err(LinalgError::Length {
            what,
            needed,
            len: slice,
        })
    } else {
        Ok(())
    }
}

/// Whether an n×n matrix and an n-vector fit `a` and `b` (and n the scratch arrays):
/// the routines that return no `Result` check this on entry and, where it fails, fill
/// what they can of their output with NaN (or return NaN) instead of indexing out of
/// bounds. Every index below is then < n·n into `a` and < n into `b`.
#[inline(always)]
fn fits(a: &[f64], n: usize, b: usize) -> bool {
    n <= MAX_DIM && a.len() >= n * n && b >= n
}

/// Pivots from [`lu_in_place`]: at least n of them, each a row < n.
#[inline(always)]
fn pivots_fit(pivots: &[usize], n: usize) -> bool {
    pivots.get(..n).is_some_and(|p| p.iter().all(|&r| r < n))
}

/// Overwrites the lower triangle of the symmetric positive definite n×n matrix `a` with
/// its Cholesky factor L (A = L·Lᵀ); the strict upper triangle is left untouched.
#[inline(always)]
// Indices < n·n into `a`, checked on entry.
#[allow(clippy::indexing_slicing)]
pub fn cholesky_in_place(a: &mut [f64], n: usize) -> Result<(), LinalgError> {
    check_dim(n)?;
    check_len("matrix", a.len(), n * n)?;
    for j in 0..n {
        let mut d = a[j * n + j];
        for k in 0..j {
            d -= a[j * n + k] * a[j * n + k];
        }
        if d <= 0.0 || !d.is_finite() {
            return Err(LinalgError::NotPositiveDefinite { index: j, pivot: d });
        }
        let d = libm::sqrt(d);
        a[j * n + j] = d;
        for i in (j + 1)..n {
            let mut s = a[i * n + j];
            for k in 0..j {
                s -= a[i * n + k] * a[j * n + k];
            }
            a[i * n + j] = s / d;
        }
    }
    Ok(())
}

/// Solves L·Lᵀ·x = b in place (`b` becomes x), with L from [`cholesky_in_place`].
/// Lengths that do not fit n fill `b` with NaN.
#[inline(always)]
// Indices < n·n into `l` and < n into `b`, checked on entry ([`fits`]).
#[allow(clippy::indexing_slicing)]
pub fn cholesky_solve_in_place(l: &[f64], n: usize, b: &mut [f64]) {
    if !fits(l, n, b.len()) {
        b.fill(f64::NAN);
        return;
    }
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= l[i * n + k] * b[k];
        }
        b[i] = s / l[i * n + i];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in (i + 1)..n {
            s -= l[k * n + i] * b[k];
        }
        b[i] = s / l[i * n + i];
    }
}

/// Estimates the smallest eigenvalue of the SPD matrix L·Lᵀ by inverse iteration with the
/// Cholesky factor: xₖ₊₁ = (L·Lᵀ)⁻¹·xₖ / ‖·‖, λ_min ≈ 1/‖(L·Lᵀ)⁻¹·xₖ‖ for unit xₖ.
/// `iterations` solves from a fixed start (deterministic). The estimate converges from
/// above at the rate λ_min/λ₂, fastest exactly when λ_min is small, which is when the
/// estimate is used (singularity checks).
/// NaN where `l` does not hold an n×n matrix or n > [`MAX_DIM`].
#[inline]
// Indices < n ≤ MAX_DIM into the scratch arrays and < n·n into `l`, checked on entry.
#[allow(clippy::indexing_slicing)]
pub fn smallest_eigenvalue_spd(l: &[f64], n: usize, iterations: usize) -> f64 {
    if !fits(l, n, n) {
        return f64::NAN;
    }
    let inverse = reciprocal_diagonal(l, n);
    let mut x = [0.0; MAX_DIM];
    // A fixed start with no symmetry, so that it is not orthogonal to any eigenvector of
    // the structured matrices mechanisms produce.
    for (i, xi) in x.iter_mut().enumerate().take(n) {
        *xi = 1.0 + 0.1 * i as f64;
    }
    // The estimate only feeds a threshold test: the solves multiply by the reciprocal
    // pivots (divisions dominate the cost at these sizes), and each iterate is normalised
    // by the 1/‖·‖ of the previous step.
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
                s -= l[i * n + k] * x[k];
            }
            x[i] = s * inverse[i];
        }
        for i in (0..n).rev() {
            let mut s = x[i];
            for k in (i + 1)..n {
                s -= l[k * n + i] * x[k];
            }
            x[i] = s * inverse[i];
        }
        scale = 1.0 / norm(x);
        lambda = scale;
    }
    lambda
}

/// The reciprocals of the diagonal of the n×n matrix `a` (n ≤ [`MAX_DIM`]).
#[inline(always)]
// Its callers checked `fits(a, n, n)`: i < n ≤ MAX_DIM, i·n + i < n·n.
#[allow(clippy::indexing_slicing)]
fn reciprocal_diagonal(a: &[f64], n: usize) -> [f64; MAX_DIM] {
    let mut inverse = [0.0; MAX_DIM];
    for (i, v) in inverse.iter_mut().enumerate().take(n) {
        *v = 1.0 / a[i * n + i];
    }
    inverse
}

/// The Euclidean norm.
#[inline(always)]
fn norm(x: &[f64]) -> f64 {
    libm::sqrt(x.iter().map(|v| v * v).sum::<f64>())
}

/// LU factorisation with partial pivoting in place: `a` (n×n) becomes L (unit lower,
/// below the diagonal) and U; `pivots[i]` is the row swapped into row i.
#[inline(always)]
// Indices < n·n into `a` and < n into `pivots`, checked on entry.
#[allow(clippy::indexing_slicing)]
pub fn lu_in_place(a: &mut [f64], n: usize, pivots: &mut [usize]) -> Result<(), LinalgError> {
    check_dim(n)?;
    check_len("matrix", a.len(), n * n)?;
    check_len("pivots", pivots.len(), n)?;
    let scale = a[..n * n].iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let tiny = scale * f64::EPSILON * n as f64;
    for k in 0..n {
        let mut p = k;
        for i in (k + 1)..n {
            if a[i * n + k].abs() > a[p * n + k].abs() {
                p = i;
            }
        }
        pivots[k] = p;
        if a[p * n + k].abs() <= tiny || !a[p * n + k].is_finite() {
            return Err(LinalgError::Singular { index: k });
        }
        if p != k {
            for j in 0..n {
                a.swap(k * n + j, p * n + j);
            }
        }
        let d = a[k * n + k];
        for i in (k + 1)..n {
            let f = a[i * n + k] / d;
            a[i * n + k] = f;
            for j in (k + 1)..n {
                a[i * n + j] -= f * a[k * n + j];
            }
        }
    }
    Ok(())
}

/// Solves A·x = b in place with the factors of [`lu_in_place`]. Lengths that do not fit
/// n, or pivots that are not rows < n, fill `b` with NaN.
#[inline(always)]
// Indices < n·n into `lu`, < n into `b` and `pivots`, pivots < n: checked on entry.
#[allow(clippy::indexing_slicing)]
pub fn lu_solve_in_place(lu: &[f64], n: usize, pivots: &[usize], b: &mut [f64]) {
    if !fits(lu, n, b.len()) || !pivots_fit(pivots, n) {
        b.fill(f64::NAN);
        return;
    }
    for k in 0..n {
        b.swap(k, pivots[k]);
    }
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= lu[i * n + k] * b[k];
        }
        b[i] = s;
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in (i + 1)..n {
            s -= lu[i * n + k] * b[k];
        }
        b[i] = s / lu[i * n + i];
    }
}

/// Solves Aᵀ·x = b in place with the factors of A from [`lu_in_place`]
/// (Aᵀ = Uᵀ·Lᵀ·P). Lengths that do not fit n, or pivots that are not rows < n, fill `b`
/// with NaN.
#[inline(always)]
// Indices < n·n into `lu`, < n into `b` and `pivots`, pivots < n: checked on entry.
#[allow(clippy::indexing_slicing)]
pub fn lu_solve_transpose_in_place(lu: &[f64], n: usize, pivots: &[usize], b: &mut [f64]) {
    if !fits(lu, n, b.len()) || !pivots_fit(pivots, n) {
        b.fill(f64::NAN);
        return;
    }
    // Uᵀ·y = b
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= lu[k * n + i] * b[k];
        }
        b[i] = s / lu[i * n + i];
    }
    // Lᵀ·z = y
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in (i + 1)..n {
            s -= lu[k * n + i] * b[k];
        }
        b[i] = s;
    }
    // x = Pᵀ·z
    for k in (0..n).rev() {
        b.swap(k, pivots[k]);
    }
}

/// Estimates the smallest singular value of A from its LU factors by inverse iteration on
/// (Aᵀ·A)⁻¹ = A⁻¹·A⁻ᵀ (see [`smallest_eigenvalue_spd`] for the convergence remark).
/// NaN where `lu` does not hold an n×n matrix or n > [`MAX_DIM`].
#[inline]
// Indices < n ≤ MAX_DIM into the scratch arrays and < n·n into `lu`, checked on entry.
#[allow(clippy::indexing_slicing)]
pub fn smallest_singular_value_lu(lu: &[f64], n: usize, iterations: usize) -> f64 {
    if !fits(lu, n, n) {
        return f64::NAN;
    }
    // σ(A) does not depend on the row order (the pivots): (Aᵀ·A)⁻¹ = U⁻¹·L⁻¹·L⁻ᵀ·U⁻ᵀ.
    let inverse = reciprocal_diagonal(lu, n);
    let mut x = [0.0; MAX_DIM];
    for (i, xi) in x.iter_mut().enumerate().take(n) {
        *xi = 1.0 + 0.1 * i as f64;
    }
    // As in `smallest_eigenvalue_spd`: reciprocal pivots, normalisation by the previous
    // step's 1/‖·‖.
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
                s -= lu[k * n + i] * b[k];
            }
            b[i] = s * inverse[i];
        }
        for i in (0..n).rev() {
            let mut s = b[i];
            for k in (i + 1)..n {
                s -= lu[k * n + i] * b[k];
            }
            b[i] = s;
        }
        // (Pᵀ, then P of A·z = y, cancel.) A·z = y: L, then U.
        for i in 0..n {
            let mut s = b[i];
            for k in 0..i {
                s -= lu[i * n + k] * b[k];
            }
            b[i] = s;
        }
        for i in (0..n).rev() {
            let mut s = b[i];
            for k in (i + 1)..n {
                s -= lu[i * n + k] * b[k];
            }
            b[i] = s * inverse[i];
        }
        scale = 1.0 / norm(b);
        sigma = libm::sqrt(scale);
    }
    sigma
}

/// A lower bound of the smallest singular value of the triangular n×n matrix stored in
/// `a` (the lower triangle if `lower`, else the upper; with a unit diagonal if `unit`):
/// σ_min = 1/‖T⁻¹‖₂ ≥ 1/‖T⁻¹‖_F, from the explicit inverse (n³/6 multiplications, its
/// columns independent). 0 for a zero pivot, NaN for non-finite entries, and NaN where
/// `a` does not hold an n×n matrix or n > [`MAX_DIM`].
#[inline(always)]
// Indices < n ≤ MAX_DIM into the scratch arrays and < n·n into `a`, checked on entry.
#[allow(clippy::indexing_slicing)]
pub fn triangular_singular_value_lower_bound(a: &[f64], n: usize, lower: bool, unit: bool) -> f64 {
    if n == 0 {
        return f64::INFINITY;
    }
    if !fits(a, n, n) {
        return f64::NAN;
    }
    // Entry (i, j) of T, read as a lower triangle (the transpose of an upper one has the
    // same singular values).
    let t = |i: usize, j: usize| if lower { a[i * n + j] } else { a[j * n + i] };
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

/// A lower bound of the smallest singular value of A from its LU factors
/// ([`lu_in_place`]): σ_min(A) ≥ σ_min(L)·σ_min(U), each bounded by
/// [`triangular_singular_value_lower_bound`]. A cheap certificate: when it clears a
/// threshold, so does σ_min, and no inverse iteration is needed.
#[inline(always)]
pub fn singular_value_lower_bound_lu(lu: &[f64], n: usize) -> f64 {
    triangular_singular_value_lower_bound(lu, n, true, true)
        * triangular_singular_value_lower_bound(lu, n, false, false)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cholesky_solves_an_spd_system() {
        let a = [4.0, 2.0, 0.4, 2.0, 3.0, 0.5, 0.4, 0.5, 2.0];
        let mut l = a;
        cholesky_in_place(&mut l, 3).unwrap();
        let mut x = [1.0, 2.0, 3.0];
        cholesky_solve_in_place(&l, 3, &mut x);
        for i in 0..3 {
            let r: f64 = (0..3).map(|j| a[i * 3 + j] * x[j]).sum();
            assert!((r - [1.0, 2.0, 3.0][i]).abs() < 1e-14);
        }
    }

    #[test]
    fn cholesky_rejects_an_indefinite_matrix() {
        let mut a = [1.0, 2.0, 2.0, 1.0];
        assert!(matches!(
            cholesky_in_place(&mut a, 2),
            Err(LinalgError::NotPositiveDefinite { index: 1, .. })
        ));
    }

    #[test]
    fn lu_solves_both_a_and_its_transpose() {
        let a = [0.0, 2.0, 1.0, 1.0, 1.0, 0.0, 3.0, 0.5, 4.0];
        let mut lu = a;
        let mut piv = [0; 3];
        lu_in_place(&mut lu, 3, &mut piv).unwrap();
        let b = [1.0, -2.0, 0.5];
        let mut x = b;
        lu_solve_in_place(&lu, 3, &piv, &mut x);
        let mut y = b;
        lu_solve_transpose_in_place(&lu, 3, &piv, &mut y);
        for i in 0..3 {
            let r: f64 = (0..3).map(|j| a[i * 3 + j] * x[j]).sum();
            let rt: f64 = (0..3).map(|j| a[j * 3 + i] * y[j]).sum();
            assert!((r - b[i]).abs() < 1e-14 && (rt - b[i]).abs() < 1e-14);
        }
    }

    #[test]
    fn smallest_singular_values_match_a_diagonal_case() {
        let a = [3.0, 0.0, 0.0, 0.0, 1e-4, 0.0, 0.0, 0.0, 2.0];
        let mut lu = a;
        let mut piv = [0; 3];
        lu_in_place(&mut lu, 3, &mut piv).unwrap();
        let s = smallest_singular_value_lu(&lu, 3, 8);
        assert!((s - 1e-4).abs() < 1e-12, "{s}");
        let g = [9.0, 0.0, 0.0, 0.0, 1e-8, 0.0, 0.0, 0.0, 4.0];
        let mut l = g;
        cholesky_in_place(&mut l, 3).unwrap();
        let e = smallest_eigenvalue_spd(&l, 3, 8);
        assert!((e - 1e-8).abs() < 1e-16, "{e}");
    }

    #[test]
    fn singular_matrices_are_typed_errors() {
        let mut a = [1.0, 2.0, 2.0, 4.0];
        let mut piv = [0; 2];
        assert_eq!(
            lu_in_place(&mut a, 2, &mut piv),
            Err(LinalgError::Singular { index: 1 })
        );
    }

    #[test]
    fn lower_bounds_are_below_the_singular_values() {
        // σ_min of [[2, 0, 0], [1, 3, 0], [0.5, −1, 1e-3]] and of an LU factorisation.
        let t = [2.0, 0.0, 0.0, 1.0, 3.0, 0.0, 0.5, -1.0, 1e-3];
        let mut l = t;
        // L·Lᵀ with L = t: the exact σ_min(t) is √λ_min(t·tᵀ), by inverse iteration.
        let sigma = libm::sqrt(smallest_eigenvalue_spd(&l, 3, 50));
        let bound = triangular_singular_value_lower_bound(&t, 3, true, false);
        assert!(bound <= sigma && bound > 0.5 * sigma, "{bound} vs {sigma}");
        // The same matrix as an upper triangle (its transpose).
        for i in 0..3 {
            for j in 0..3 {
                l[i * 3 + j] = t[j * 3 + i];
            }
        }
        assert_eq!(
            triangular_singular_value_lower_bound(&l, 3, false, false),
            bound
        );
        let a = [0.0, 2.0, 1.0, 1.0, 1.0, 0.0, 3.0, 0.5, 4.0];
        let mut lu = a;
        let mut piv = [0; 3];
        lu_in_place(&mut lu, 3, &mut piv).unwrap();
        let sigma = smallest_singular_value_lu(&lu, 3, 50);
        let bound = singular_value_lower_bound_lu(&lu, 3);
        assert!(bound <= sigma && bound > 0.05 * sigma, "{bound} vs {sigma}");
        let mut singular = [1.0, 2.0, 2.0, 4.0 + 1e-13];
        let mut piv = [0; 2];
        lu_in_place(&mut singular, 2, &mut piv).unwrap();
        assert!(singular_value_lower_bound_lu(&singular, 2) < 1e-12);
    }
}
