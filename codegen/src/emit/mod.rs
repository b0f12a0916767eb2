//! From symbols to Rust source.

mod constants;
pub mod expr;
pub mod module;
mod trait_impl;

pub use module::{
    EmitError, GeneratedModule, generate, generate_from, generate_module, module_index,
    module_index_in, spec_hash, type_name,
};
