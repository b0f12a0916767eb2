//! The linear algebra's limit, [`MAX_DIM`], and its failures: numerical
//! ([`NotPositiveDefinite`], [`Singular`]) or of size ([`LinalgError`]).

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
