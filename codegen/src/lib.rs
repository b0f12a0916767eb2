//! parakin's code generator: a symbolic engine ([`symbolic`]), the derivation of a
//! mechanism's kinematics and dynamics as symbols ([`mod@derive`]), the Rust emitter
//! ([`emit`]), and the build-script API ([`build`]) through which any crate turns its specs
//! into kernels.
//!
//! Data flows one way: `parakin_model::Mechanism` → [`derive::kernel_set`] (symbols) →
//! [`emit::generate`] (formatted Rust source).
#![deny(missing_docs)]
// No panics on user input: no unwrap, expect or unchecked index outside tests.
#![cfg_attr(
    not(test),
    warn(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)
)]
// Index loops mirror the matrix equations they implement (Mᵢⱼ = Σ Jᵀ·Λ·J).
#![allow(clippy::needless_range_loop)]
// The folding rules read as `(Some(x), _) if x == 0.0`: the identity they implement.
#![allow(clippy::redundant_guards)]

pub mod build;
pub mod check;
// The derivation indexes const-size arrays (3-vectors, 3×3 matrices, 6-D spatial vectors)
// with constant indices, and the mechanism's per-body, per-joint, per-coordinate and
// per-limb lists with the indices validation gave them (a tree, parent first): invariants
// of a validated `Mechanism`, not user input. Its one `expect` converts a parameter index
// to u16: validation caps a mechanism at `MAX_COORDINATES` (16) coordinates, hence at most
// 17 bodies, and `MAX_LIMBS` (64) limbs: a few hundred parameters (448 for a 16-coordinate
// serial chain with 64 limbs).
#[allow(clippy::indexing_slicing, clippy::expect_used)]
pub mod derive;
pub mod emit;
pub mod naming;
// The symbolic engine indexes its own arena by node ids it handed out (a node's operands
// exist before it) and const-size matrices by constant indices; its `expect`s are the
// arena's size limits (2^32 nodes, 2^16 inputs of a kind), which the mechanisms that
// validation admits stay far below: the largest, a 16-coordinate serial chain with 64
// limbs, derives in under 2 s into kernels of at most 12 341 operations.
#[allow(clippy::indexing_slicing, clippy::expect_used)]
pub mod symbolic;
