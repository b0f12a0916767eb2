//! From symbols to Rust source.

pub mod expr;
pub mod module;

pub use module::{EmitError, GeneratedModule, generate, generate_from, module_index, spec_hash};
