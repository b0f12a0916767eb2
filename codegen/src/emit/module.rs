//! The generated module of one mechanism: header, constants, kernels and the
//! `Mechanism` trait implementation, built as tokens and formatted with prettyplease.

use super::constants::constants;
use super::expr::{InputNames, argument_name, inputs_read, kernel_body};
use super::trait_impl::trait_impl;
use crate::derive::{Kernel, KernelSet, Shape, kernel_set};
use crate::naming::identifier;
pub use crate::naming::type_name;
use crate::symbolic::{Input, OperationCount, Schedule};
use parakin_model::Mechanism;
use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};
use std::collections::HashMap;

/// The generated source of one mechanism.
#[derive(Debug, Clone)]
pub struct GeneratedModule {
    /// Module name (the mechanism's name unless the caller chose another).
    pub name: String,
    /// One-line description, for the module doc.
    pub description: String,
    /// Formatted Rust source, starting with the provenance header.
    pub source: String,
    /// Operation count of every kernel after CSE, in emission order.
    pub operation_counts: Vec<(String, OperationCount)>,
}

/// Why emission failed.
#[derive(Debug, Clone, PartialEq)]
pub enum EmitError {
    /// The emitted tokens did not parse as a Rust file (an emitter bug); carries the parse
    /// error and the tokens.
    Unparsable {
        /// syn's message.
        message: String,
        /// The tokens that failed to parse.
        tokens: String,
    },
}

impl std::fmt::Display for EmitError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            EmitError::Unparsable { message, tokens } => write!(
                f,
                "generated tokens do not parse as Rust ({message}); tokens:\n{tokens}"
            ),
        }
    }
}

impl std::error::Error for EmitError {}

/// FNV-1a 64-bit hash: names the spec in the header; deterministic across platforms.
pub fn spec_hash(text: &str) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.as_bytes() {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

fn input_names(m: &Mechanism, set: &KernelSet) -> InputNames {
    let coords: Vec<String> = m.coordinates.iter().map(|c| identifier(&c.name)).collect();
    let mut names = HashMap::new();
    names.insert(Input::Q, coords.clone());
    names.insert(
        Input::Qd,
        coords.iter().map(|c| format!("{c}_dot")).collect(),
    );
    names.insert(
        Input::Qdd,
        coords.iter().map(|c| format!("{c}_ddot")).collect(),
    );
    names.insert(
        Input::Param,
        set.parameters
            .iter()
            .map(|p| format!("p_{}", identifier(&p.name)))
            .collect(),
    );
    InputNames { names }
}

fn array_type(shape: Shape) -> TokenStream {
    match shape {
        Shape::Scalar => quote!(f64),
        Shape::Vector(n) => {
            let n = Literal::usize_unsuffixed(n);
            quote!([f64; #n])
        }
        Shape::Matrix(r, c) => {
            let (r, c) = (Literal::usize_unsuffixed(r), Literal::usize_unsuffixed(c));
            quote!([[f64; #c]; #r])
        }
    }
}

fn kernel_fn(set: &KernelSet, names: &InputNames, kernel: &Kernel) -> TokenStream {
    let name = format_ident!("{}", kernel.name);
    let doc = format!(" {}", kernel.doc);
    let read = inputs_read(&set.graph, kernel);
    let inputs = kernel.inputs.iter().map(|&i| {
        // An input the kernel never reads (q of a body that only translates, say) is named
        // `_q`, so that the generated code compiles without warnings in any crate.
        let arg = if read.contains(&i) {
            format_ident!("{}", argument_name(i))
        } else {
            format_ident!("_{}", argument_name(i))
        };
        let len = match i {
            Input::Param => quote!(PARAMETERS),
            _ => quote!(DOF),
        };
        quote!(#arg: &[f64; #len])
    });
    let body = kernel_body(&set.graph, names, kernel);
    let scalar = matches!(kernel.outputs.as_slice(), [only] if only.shape == Shape::Scalar);
    if scalar {
        quote! {
            #[doc = #doc]
            #[must_use]
            pub fn #name(#(#inputs),*) -> f64 { #body }
        }
    } else {
        let outputs = kernel.outputs.iter().map(|o| {
            let arg = format_ident!("{}", o.name);
            let ty = array_type(o.shape);
            quote!(#arg: &mut #ty)
        });
        // Clippy's default limit is seven arguments; the combined kernel takes more.
        let allow = (kernel.inputs.len() + kernel.outputs.len() > 7)
            .then(|| quote!(#[allow(clippy::too_many_arguments)]));
        quote! {
            #[doc = #doc]
            #allow
            pub fn #name(#(#inputs,)* #(#outputs),*) { #body }
        }
    }
}

/// Generates the module of mechanism `m`, read from the spec text `spec_text` that is
/// reported as `spec_name` in the header.
pub fn generate(
    m: &Mechanism,
    spec_text: &str,
    spec_name: &str,
) -> Result<GeneratedModule, EmitError> {
    let set = kernel_set(m);
    generate_from(m, &set, spec_text, spec_name)
}

/// As [`generate`], from an already derived kernel set.
pub fn generate_from(
    m: &Mechanism,
    set: &KernelSet,
    spec_text: &str,
    spec_name: &str,
) -> Result<GeneratedModule, EmitError> {
    generate_module(m, set, spec_text, spec_name, &m.name)
}

/// As [`generate_from`], for a module called `module_name` (a Rust identifier, usually the
/// mechanism's name): the mechanism type is then [`type_name`]`(module_name)`, and
/// [`GeneratedModule::name`] is `module_name`. The kernels and constants do not depend on
/// the name; `Mechanism::NAME` stays the spec's mechanism name.
pub fn generate_module(
    m: &Mechanism,
    set: &KernelSet,
    spec_text: &str,
    spec_name: &str,
    module_name: &str,
) -> Result<GeneratedModule, EmitError> {
    let hash = spec_hash(spec_text);
    let names = input_names(m, set);
    let consts = constants(m, set);
    let kernels: Vec<TokenStream> = set
        .kernels
        .iter()
        .map(|k| kernel_fn(set, &names, k))
        .collect();
    let imp = trait_impl(m, module_name, spec_name, hash);
    let hash_doc =
        format!(" FNV-1a 64 hash of the spec `{spec_name}` this module was generated from.");
    let tokens = quote! {
        #[doc = #hash_doc]
        pub const SPEC_HASH: u64 = #hash;
        #consts
        #(#kernels)*
        #imp
    };
    let file: syn::File = syn::parse2(tokens.clone()).map_err(|e| EmitError::Unparsable {
        message: e.to_string(),
        tokens: tokens.to_string(),
    })?;
    let body = prettyplease::unparse(&file);
    let header = format!(
        "// @generated by parakin-codegen {} — do not edit; edit the spec and rebuild.\n\
         // Spec: {spec_name} (FNV-1a 64: {hash:#018x})\n\
         // Mechanism: {} — {}\n\n",
        env!("CARGO_PKG_VERSION"),
        m.name,
        m.description
    );
    let operation_counts = set
        .kernels
        .iter()
        .map(|k| {
            let schedule = Schedule::new(&set.graph, &k.exprs());
            (k.name.clone(), schedule.operation_count(&set.graph))
        })
        .collect();
    Ok(GeneratedModule {
        name: module_name.to_string(),
        description: m.description.clone(),
        source: header + &body,
        operation_counts,
    })
}

/// The index of all generated modules: `pub mod NAME { include!(FILE) }` for each, with
/// the mechanism's description as the module doc, the files taken from `OUT_DIR`.
pub fn module_index(modules: &[GeneratedModule]) -> Result<String, EmitError> {
    module_index_in(modules, None)
}

/// As [`module_index`], with the files taken from `dir` (an absolute path) instead of
/// `OUT_DIR` where given.
pub fn module_index_in(
    modules: &[GeneratedModule],
    dir: Option<&std::path::Path>,
) -> Result<String, EmitError> {
    let items = modules.iter().map(|m| {
        let ident = format_ident!("{}", m.name);
        let description = format!(" {}", m.description);
        let file = format!("{}.rs", m.name);
        let path = match dir {
            None => {
                let file = format!("/{file}");
                quote!(concat!(env!("OUT_DIR"), #file))
            }
            Some(dir) => {
                let path = dir.join(&file).display().to_string();
                quote!(#path)
            }
        };
        // A binary crate that includes the index uses only some of a module's items.
        quote! {
            #[doc = #description]
            #[allow(dead_code)]
            pub mod #ident {
                include!(#path);
            }
        }
    });
    let registry = registry(modules);
    let tokens = quote!(#(#items)* #registry);
    let file: syn::File = syn::parse2(tokens.clone()).map_err(|e| EmitError::Unparsable {
        message: e.to_string(),
        tokens: tokens.to_string(),
    })?;
    Ok(prettyplease::unparse(&file))
}

/// The index's registry: the module names, and `visit_mechanism` / `visit_spec`, which
/// hand a `parakin_kernel::MechanismVisitor` the compiled mechanism chosen at run time by
/// module name or by the FNV-1a hash of its spec's text.
fn registry(modules: &[GeneratedModule]) -> TokenStream {
    let names: Vec<&str> = modules.iter().map(|m| m.name.as_str()).collect();
    let count = Literal::usize_unsuffixed(names.len());
    let visit = |m: &GeneratedModule| {
        let module = format_ident!("{}", m.name);
        let ty = format_ident!("{}", type_name(&m.name));
        quote! {
            visitor.visit::<
                #module::#ty,
                { #module::DOF },
                { #module::ACTUATORS },
                { #module::PARAMETERS },
                { #module::REDUNDANT },
            >()
        }
    };
    let by_name = modules.iter().map(|m| {
        let name = &m.name;
        let call = visit(m);
        quote!(#name => Some(#call),)
    });
    let by_hash = modules.iter().map(|m| {
        let module = format_ident!("{}", m.name);
        let call = visit(m);
        quote! {
            if hash == #module::SPEC_HASH {
                return Some(#call);
            }
        }
    });
    quote! {
        /// The modules of this index.
        #[allow(dead_code)]
        pub const MECHANISMS: [&str; #count] = [#(#names),*];

        /// Calls `visitor` with the compiled mechanism of module `name`; `None` for a name
        /// not in [`MECHANISMS`].
        #[allow(dead_code)]
        pub fn visit_mechanism<V: ::parakin_kernel::MechanismVisitor>(
            name: &str,
            visitor: V,
        ) -> Option<V::Output> {
            match name {
                #(#by_name)*
                _ => None,
            }
        }

        /// Calls `visitor` with the compiled mechanism generated from the spec text whose
        /// FNV-1a 64 hash is `hash` (its module's `SPEC_HASH`); `None` if none was.
        #[allow(dead_code)]
        pub fn visit_spec<V: ::parakin_kernel::MechanismVisitor>(
            hash: u64,
            visitor: V,
        ) -> Option<V::Output> {
            #(#by_hash)*
            None
        }
    }
}
