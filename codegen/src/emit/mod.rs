//! From symbols to Rust source.

pub mod expr;
pub mod module;

pub use module::{
    EmitError, GeneratedModule, generate, generate_from, generate_module, module_index,
    module_index_in, spec_hash, type_name,
};
