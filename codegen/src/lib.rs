//! parakin's code generator: a symbolic engine ([`symbolic`]), the derivation of a
//! mechanism's kinematics and dynamics as symbols ([`derive`]), and the Rust emitter
//! ([`emit`]).
//!
//! Data flows one way: `parakin_model::Mechanism` → [`derive::kernel_set`] (symbols) →
//! [`emit::generate`] (formatted Rust source).
#![deny(missing_docs)]

pub mod derive;
pub mod emit;
pub mod naming;
pub mod symbolic;
