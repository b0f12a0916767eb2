//! parakin's code generator: a symbolic engine ([`symbolic`]), the derivation of a
//! mechanism's kinematics and dynamics as symbols ([`mod@derive`]), the Rust emitter
//! ([`emit`]), and the build-script API ([`build`]) through which any crate turns its specs
//! into kernels.
//!
//! Data flows one way: `parakin_model::Mechanism` → [`derive::kernel_set`] (symbols) →
//! [`emit::generate`] (formatted Rust source).
#![deny(missing_docs)]
// Index loops mirror the matrix equations they implement (Mᵢⱼ = Σ Jᵀ·Λ·J).
#![allow(clippy::needless_range_loop)]
// The folding rules read as `(Some(x), _) if x == 0.0`: the identity they implement.
#![allow(clippy::redundant_guards)]

pub mod build;
pub mod check;
pub mod derive;
pub mod emit;
pub mod naming;
pub mod symbolic;
