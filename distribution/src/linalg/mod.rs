//! Small dense factorisations, allocation-free, for the control cycle and the tools.
//!
//! The matrices of a mechanism are tiny (5×5, 7×5). Each factorisation is a type made by
//! factorising a matrix in the storage it is given, offering the solves and estimates its
//! factors allow:
//!
//! * [`Cholesky`]: A = L·Lᵀ for a symmetric positive definite A (the distribution's Gram
//!   matrices, the forward kinematics' normal equations, the identification's Gauss–Newton
//!   step, the tuning's reflected inertia);
//! * [`Ldlt`]: A = L·D·Lᵀ, L unit lower triangular and D diagonal, for the same matrices
//!   without square roots (the plant's mass matrix);
//! * [`Lu`]: P·A = L·U with partial pivoting for a general square A (the distribution's
//!   J_nr);
//! * [`inverse`]: the explicit inverses A⁻¹ by LU and C⁻¹ of a Cholesky factor on
//!   fixed-size arrays, for the kernel cycle's distribution.
//!
//! The storage ([`Square`]) is either a fixed-size `[[f64; N]; N]`, the generated kernels'
//! arrays, or a [`RowMajor`] view of a caller's slice with n known only at run time, which
//! the interpreter's vectors and the distribution's scratch arrays give. The algorithms are
//! written once against the storage: a matrix gets the same floating-point operations in
//! the same order whichever storage holds it. Sizes are checked where the storage is made
//! (at run time by [`RowMajor::new`], at compile time for an array), so a factorisation
//! fails only numerically, with where: [`NotPositiveDefinite`] or [`Singular`].

mod cholesky;
pub mod inverse;
mod ldlt;
mod lu;
#[cfg(test)]
mod tests;

pub use cholesky::Cholesky;
pub use ldlt::Ldlt;
pub use lu::Lu;

/// The largest dimension the factorisations support (their estimates' stack scratch).
pub const MAX_DIM: usize = 16;

/// A symmetric matrix that is not positive definite: the pivot of row `index` (the value a
/// Cholesky factorisation would take the square root of, LDLᵀ's D_index) is not positive
/// and finite.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NotPositiveDefinite {
    /// Row of the failing pivot.
    pub index: usize,
    /// Its value.
    pub pivot: f64,
}

/// A matrix singular to working precision: no usable pivot in column `index` (every
/// candidate at most n·ε times the largest entry in magnitude, or not finite).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Singular {
    /// Column without a usable pivot.
    pub index: usize,
}

/// A numerical or size failure of the linear algebra.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LinalgError {
    /// A factorisation that needs a positive definite matrix met a pivot ≤ 0.
    NotPositiveDefinite(NotPositiveDefinite),
    /// A factorisation of a general matrix found no usable pivot.
    Singular(Singular),
    /// A dimension exceeds [`MAX_DIM`].
    TooLarge {
        /// The dimension.
        dim: usize,
    },
    /// A slice is shorter than the dimension needs.
    Length {
        /// Which slice: `"matrix"`.
        what: &'static str,
        /// The length the dimension needs.
        needed: usize,
        /// The slice's length.
        len: usize,
    },
}

impl From<NotPositiveDefinite> for LinalgError {
    fn from(e: NotPositiveDefinite) -> Self {
        LinalgError::NotPositiveDefinite(e)
    }
}

impl From<Singular> for LinalgError {
    fn from(e: Singular) -> Self {
        LinalgError::Singular(e)
    }
}

impl core::fmt::Display for NotPositiveDefinite {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let NotPositiveDefinite { index, pivot } = self;
        write!(
            f,
            "matrix not positive definite (pivot {index} = {pivot:e})"
        )
    }
}

impl core::fmt::Display for Singular {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "matrix singular at column {}", self.index)
    }
}

impl core::fmt::Display for LinalgError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            LinalgError::NotPositiveDefinite(e) => e.fmt(f),
            LinalgError::Singular(e) => e.fmt(f),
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
impl std::error::Error for NotPositiveDefinite {}

#[cfg(feature = "std")]
impl std::error::Error for Singular {}

#[cfg(feature = "std")]
impl std::error::Error for LinalgError {}

/// The entry access the algorithms are written against, private so that [`Square`] is
/// sealed: every storage guarantees n ≤ [`MAX_DIM`] and that (i, j) with i, j < n is in
/// bounds, which the algorithms' index arithmetic relies on.
mod storage {
    /// Reading entry (i, j), i, j < [`Entries::dim`], of an n×n matrix.
    pub trait Entries {
        /// n.
        fn dim(&self) -> usize;
        /// Entry (i, j).
        fn at(&self, i: usize, j: usize) -> f64;
    }

    /// Writing it.
    pub trait EntriesMut: Entries {
        /// Entry (i, j).
        fn at_mut(&mut self, i: usize, j: usize) -> &mut f64;
    }
}

use storage::{Entries, EntriesMut};

/// The storage of an n×n matrix that a factorisation overwrites with its factors (sealed):
/// a `[[f64; N]; N]` (N ≤ [`MAX_DIM`], checked at compile time) or a [`RowMajor`] slice.
pub trait Square: EntriesMut {}

impl<const N: usize> Entries for [[f64; N]; N] {
    #[inline(always)]
    fn dim(&self) -> usize {
        const { assert!(N <= MAX_DIM, "the factorisations support N ≤ MAX_DIM") };
        N
    }
    #[inline(always)]
    // i, j < N: the algorithms index below `dim`.
    #[allow(clippy::indexing_slicing)]
    fn at(&self, i: usize, j: usize) -> f64 {
        self[i][j]
    }
}

impl<const N: usize> EntriesMut for [[f64; N]; N] {
    #[inline(always)]
    // i, j < N: the algorithms index below `dim`.
    #[allow(clippy::indexing_slicing)]
    fn at_mut(&mut self, i: usize, j: usize) -> &mut f64 {
        &mut self[i][j]
    }
}

impl<const N: usize> Square for [[f64; N]; N] {}

/// An n×n matrix in the first n·n values of a slice, row-major (entry (i, j) at i·n + j),
/// with n ≤ [`MAX_DIM`] known at run time. `T` is `&mut [f64]` (or any other owner of a
/// mutable slice) for a factorisation.
#[derive(Debug, Clone, Copy)]
pub struct RowMajor<T> {
    entries: T,
    n: usize,
}

impl<T: AsRef<[f64]>> RowMajor<T> {
    /// The n×n matrix in `entries`: [`LinalgError::TooLarge`] for n > [`MAX_DIM`],
    /// [`LinalgError::Length`] when `entries` holds fewer than n·n values.
    #[inline(always)]
    pub fn new(entries: T, n: usize) -> Result<Self, LinalgError> {
        if n > MAX_DIM {
            return Err(LinalgError::TooLarge { dim: n });
        }
        let len = entries.as_ref().len();
        if len < n * n {
            return Err(LinalgError::Length {
                what: "matrix",
                needed: n * n,
                len,
            });
        }
        Ok(Self { entries, n })
    }
}

impl<T: AsRef<[f64]>> Entries for RowMajor<T> {
    #[inline(always)]
    fn dim(&self) -> usize {
        self.n
    }
    #[inline(always)]
    // i, j < n: i·n + j < n·n ≤ the slice's length, checked by `new`.
    #[allow(clippy::indexing_slicing)]
    fn at(&self, i: usize, j: usize) -> f64 {
        self.entries.as_ref()[i * self.n + j]
    }
}

impl<T: AsRef<[f64]> + AsMut<[f64]>> EntriesMut for RowMajor<T> {
    #[inline(always)]
    // i, j < n: i·n + j < n·n ≤ the slice's length, checked by `new`.
    #[allow(clippy::indexing_slicing)]
    fn at_mut(&mut self, i: usize, j: usize) -> &mut f64 {
        let n = self.n;
        &mut self.entries.as_mut()[i * n + j]
    }
}

impl<T: AsRef<[f64]> + AsMut<[f64]>> Square for RowMajor<T> {}

/// Whether a pivot of a factorisation of a symmetric positive definite matrix is usable:
/// positive and finite (a NaN is not). Written as two comparisons: with `is_finite` the
/// compiler merges the tests into a classification of the bits that costs about four
/// times the instructions, in the plant's innermost loop.
#[inline(always)]
fn positive_finite(pivot: f64) -> bool {
    pivot > 0.0 && pivot <= f64::MAX
}

/// The first n values of `b` for a solve with an n×n factor, or `None` (then `b` is filled
/// with NaN) when `b` is shorter: the solves return no `Result`, and a NaN never passes
/// for a solution.
#[inline(always)]
fn solution(b: &mut [f64], n: usize) -> Option<&mut [f64]> {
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
fn reciprocal_diagonal<S: Entries>(a: &S) -> [f64; MAX_DIM] {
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
fn iteration_start(n: usize) -> [f64; MAX_DIM] {
    let mut x = [0.0; MAX_DIM];
    for (i, xi) in x.iter_mut().enumerate().take(n) {
        *xi = 1.0 + 0.1 * i as f64;
    }
    x
}

/// The Euclidean norm.
#[inline(always)]
fn norm(x: &[f64]) -> f64 {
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
fn triangular_singular_value_lower_bound<S: Entries>(a: &S, lower: bool, unit: bool) -> f64 {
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
