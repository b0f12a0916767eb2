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
mod error;
pub mod inverse;
mod ldlt;
mod lu;
mod shared;
mod storage;
#[cfg(test)]
mod tests;

pub use cholesky::Cholesky;
pub use error::{LinalgError, MAX_DIM, NotPositiveDefinite, Singular};
pub use ldlt::Ldlt;
pub use lu::Lu;
pub use storage::{RowMajor, Square};
