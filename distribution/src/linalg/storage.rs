//! The storage of the matrices the factorisations overwrite with their factors: [`Square`],
//! a fixed-size array or a [`RowMajor`] slice. The entry access the algorithms are written
//! against ([`Entries`], [`EntriesMut`]) is private (this module is) so that [`Square`] is
//! sealed: every storage guarantees n ≤ [`MAX_DIM`] and that (i, j) with i, j < n is in
//! bounds, which the algorithms' index arithmetic relies on.

use super::error::{LinalgError, MAX_DIM};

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
