//! The generated module of one mechanism: header, constants, kernels and the
//! `Mechanism` trait implementation, built as tokens and formatted with prettyplease.

use super::expr::{InputNames, argument_name, inputs_read, kernel_body, number};
use crate::derive::{Kernel, KernelSet, Shape, kernel_set};
use crate::naming::{camel_case, identifier};
use crate::symbolic::{Input, OperationCount, Schedule};
use parakin_model::{Driven, Mechanism, Role, Transmission};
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

fn strings<'a>(items: impl IntoIterator<Item = &'a str>) -> TokenStream {
    let items: Vec<_> = items.into_iter().collect();
    quote!([#(#items),*])
}

fn numbers(items: impl IntoIterator<Item = f64>) -> TokenStream {
    let items: Vec<_> = items.into_iter().map(number).collect();
    quote!([#(#items),*])
}

/// `[min, max]` as a literal; an infinite end as `f64::INFINITY` or `f64::NEG_INFINITY`
/// (a float literal cannot be infinite).
fn bounds(range: [f64; 2]) -> TokenStream {
    let ends = range.map(|v| {
        if v == f64::INFINITY {
            quote!(f64::INFINITY)
        } else if v == f64::NEG_INFINITY {
            quote!(f64::NEG_INFINITY)
        } else {
            number(v)
        }
    });
    let [lo, hi] = ends;
    quote!([#lo, #hi])
}

fn constants(m: &Mechanism, set: &KernelSet) -> TokenStream {
    let dof = Literal::usize_unsuffixed(m.dof());
    let na = Literal::usize_unsuffixed(m.actuators.len());
    let np = Literal::usize_unsuffixed(set.parameters.len());
    // Validation guarantees at least one actuator per coordinate.
    let nr = Literal::usize_unsuffixed(m.actuators.len().saturating_sub(m.dof()));
    let coordinate_names = strings(m.coordinates.iter().map(|c| c.name.as_str()));
    let home = numbers(m.coordinates.iter().map(|c| c.home));
    let ranges = m.coordinates.iter().map(|c| numbers(c.range));
    let actuator_names = strings(m.actuators.iter().map(|a| a.name.as_str()));
    let roles = m.actuators.iter().map(|a| match a.role {
        Role::Position => quote!(::parakin_kernel::Role::Position),
        Role::Force => quote!(::parakin_kernel::Role::Force),
    });
    let limits = numbers(m.actuators.iter().map(|a| a.limit));
    let strokes = m.actuators.iter().map(|a| bounds(a.stroke_or_unbounded()));
    let drives = m.actuators.iter().map(|a| match &a.drive {
        None => quote!(None),
        Some(d) => {
            let transmission = match d.transmission {
                Transmission::BallScrew { lead } => {
                    let lead = number(lead);
                    quote!(::parakin_kernel::Transmission::BallScrew { lead: #lead })
                }
                Transmission::Gear { ratio } => {
                    let ratio = number(ratio);
                    quote!(::parakin_kernel::Transmission::Gear { ratio: #ratio })
                }
            };
            let [e, j, b, c, k, d] = [
                d.efficiency,
                d.rotor_inertia,
                d.viscous_damping,
                d.coulomb_friction,
                d.stiffness,
                d.damping,
            ]
            .map(number);
            quote!(Some(::parakin_kernel::Drive {
                transmission: #transmission,
                efficiency: #e,
                rotor_inertia: #j,
                viscous_damping: #b,
                coulomb_friction: #c,
                stiffness: #k,
                damping: #d,
            }))
        }
    });
    let wrapped = m
        .actuators
        .iter()
        .map(|a| matches!(a.driven, Driven::Dyad(_)));
    let parameter_names = strings(set.parameters.iter().map(|p| p.name.as_str()));
    let nominal = numbers(set.parameters.iter().map(|p| p.nominal));
    let body_names = strings(m.bodies.iter().map(|b| b.name.as_str()));
    let limb_names = strings(m.limbs.iter().map(|l| l.name.as_str()));
    let dyad_names = strings(m.dyads.iter().map(|d| d.name.as_str()));
    let nd = Literal::usize_unsuffixed(m.dyads.len());
    let gravity = numbers(m.gravity);
    let driven_docs: Vec<String> = m
        .actuators
        .iter()
        .map(|a| match a.driven {
            Driven::Limb(l) => format!(
                "#{}: length of limb `{}`",
                a.number,
                m.limbs.get(l).map_or("?", |l| l.name.as_str())
            ),
            Driven::Dyad(d) => format!(
                "#{}: crank angle of dyad `{}`",
                a.number,
                m.dyads.get(d).map_or("?", |d| d.name.as_str())
            ),
            Driven::Coordinate(c) => format!(
                "#{}: coordinate `{}`",
                a.number,
                m.coordinates.get(c).map_or("?", |c| c.name.as_str())
            ),
        })
        .collect();
    let actuator_doc = format!(
        " Actuator names, in numbering order: {}.",
        driven_docs.join("; ")
    );
    let nb = Literal::usize_unsuffixed(m.bodies.len());
    let end_effector = Literal::usize_unsuffixed(m.end_effector);
    let end_effector_doc = format!(
        " The body that carries the tool or payload: `{}`.",
        m.bodies.get(m.end_effector).map_or("", |b| b.name.as_str())
    );
    let nl = Literal::usize_unsuffixed(m.limbs.len());
    quote! {
        /// Number of generalised coordinates (degrees of freedom).
        pub const DOF: usize = #dof;
        /// Number of actuators.
        pub const ACTUATORS: usize = #na;
        /// Number of inertial parameters π.
        pub const PARAMETERS: usize = #np;
        /// Number of redundant actuators, ACTUATORS − DOF.
        pub const REDUNDANT: usize = #nr;
        /// Names of the generalised coordinates, in the order of q.
        pub const COORDINATE_NAMES: [&str; DOF] = #coordinate_names;
        /// The home configuration q0.
        pub const HOME: [f64; DOF] = #home;
        /// Workspace range of each coordinate, `[min, max]`.
        pub const RANGES: [[f64; 2]; DOF] = [#(#ranges),*];
        #[doc = #actuator_doc]
        pub const ACTUATOR_NAMES: [&str; ACTUATORS] = #actuator_names;
        /// Control role of each actuator.
        pub const ROLES: [::parakin_kernel::Role; ACTUATORS] = [#(#roles),*];
        /// Force (N) or torque (N·m) limit of each actuator.
        pub const LIMITS: [f64; ACTUATORS] = #limits;
        /// Stroke of each actuator, `[min, max]` of its coordinate L (m for a limb's
        /// length, m or rad for a coordinate); `[−∞, +∞]` where the spec gives none.
        pub const STROKES: [[f64; 2]; ACTUATORS] = [#(#strokes),*];
        /// Drivetrain of each actuator.
        pub const DRIVES: [Option<::parakin_kernel::Drive>; ACTUATORS] = [#(#drives),*];
        /// Which actuator coordinates are angles wrapped to (−π, π] (dyad cranks).
        pub const WRAPPED: [bool; ACTUATORS] = [#(#wrapped),*];
        /// Names of the inertial parameters π: per body m, h = m·c (body frame) and the
        /// inertia tensor I about the body origin (body axes: xx, yy, zz, xy, xz, yz); per
        /// limb link μ₀ = m, μ₁ = m·d, μ₂ = I⊥ + m·d². Those that are zero in the spec are
        /// not inputs: the kernels use the constant 0 for them.
        pub const PARAMETER_NAMES: [&str; PARAMETERS] = #parameter_names;
        /// The spec's inertial parameters π.
        pub const NOMINAL_PARAMETERS: [f64; PARAMETERS] = #nominal;
        /// Body names; body 0 is the fixed base.
        pub const BODY_NAMES: [&str; #nb] = #body_names;
        #[doc = #end_effector_doc]
        pub const END_EFFECTOR: usize = #end_effector;
        /// Limb names.
        pub const LIMB_NAMES: [&str; #nl] = #limb_names;
        /// Dyad limb names.
        pub const DYAD_NAMES: [&str; #nd] = #dyad_names;
        /// Gravitational acceleration in the base frame, m/s².
        pub const GRAVITY: [f64; 3] = #gravity;
    }
}

fn trait_impl(m: &Mechanism, module_name: &str, spec_name: &str, hash: u64) -> TokenStream {
    let ty = format_ident!("{}", type_name(module_name));
    let name = &m.name;
    let type_doc = format!(
        " The `{name}` mechanism as a type, for code generic over mechanisms \
         (see `parakin_kernel::Mechanism`)."
    );
    let pose_arms = m.bodies.iter().enumerate().skip(1).map(|(i, b)| {
        let f = format_ident!("body_pose_{}", identifier(&b.name));
        quote!(#i => #f(q, &mut rotation, &mut origin),)
    });
    let jacobian_arms = m.bodies.iter().enumerate().skip(1).map(|(i, b)| {
        let f = format_ident!("body_jacobian_{}", identifier(&b.name));
        quote!(#i => #f(q, &mut jacobian),)
    });
    let limb_arms = m.limbs.iter().enumerate().map(|(i, l)| {
        let f = format_ident!("limb_pose_{}", identifier(&l.name));
        quote!(#i => #f(q, &mut ends, &mut axis),)
    });
    let dyad_arms = m.dyads.iter().enumerate().map(|(i, d)| {
        let f = format_ident!("dyad_pose_{}", identifier(&d.name));
        quote!(#i => #f(q, &mut points, &mut margin),)
    });
    let limb_pose = if m.limbs.is_empty() {
        quote! {
            fn limb_pose(_: &[f64; DOF], _: usize) -> Option<([[f64; 3]; 2], [f64; 3])> {
                None
            }
        }
    } else {
        quote! {
            fn limb_pose(q: &[f64; DOF], limb: usize) -> Option<([[f64; 3]; 2], [f64; 3])> {
                let mut ends = [[0.0; 3]; 2];
                let mut axis = [0.0; 3];
                match limb {
                    #(#limb_arms)*
                    _ => return None,
                }
                Some((ends, axis))
            }
        }
    };
    let dyad_pose = if m.dyads.is_empty() {
        quote! {
            fn dyad_pose(_: &[f64; DOF], _: usize) -> Option<([[f64; 3]; 3], f64)> {
                None
            }
        }
    } else {
        quote! {
            fn dyad_pose(q: &[f64; DOF], dyad: usize) -> Option<([[f64; 3]; 3], f64)> {
                let mut points = [[0.0; 3]; 3];
                let mut margin = [0.0; 1];
                match dyad {
                    #(#dyad_arms)*
                    _ => return None,
                }
                Some((points, margin[0]))
            }
        }
    };
    quote! {
        #[doc = #type_doc]
        #[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
        pub struct #ty;

        impl ::parakin_kernel::Mechanism<DOF, ACTUATORS, PARAMETERS> for #ty {
            const NAME: &'static str = #name;
            const SPEC_FILE: &'static str = #spec_name;
            const SPEC_HASH: u64 = #hash;
            const COORDINATE_NAMES: [&'static str; DOF] = COORDINATE_NAMES;
            const HOME: [f64; DOF] = HOME;
            const RANGES: [[f64; 2]; DOF] = RANGES;
            const ACTUATOR_NAMES: [&'static str; ACTUATORS] = ACTUATOR_NAMES;
            const ROLES: [::parakin_kernel::Role; ACTUATORS] = ROLES;
            const LIMITS: [f64; ACTUATORS] = LIMITS;
            const STROKES: [[f64; 2]; ACTUATORS] = STROKES;
            const DRIVES: [Option<::parakin_kernel::Drive>; ACTUATORS] = DRIVES;
            const WRAPPED: [bool; ACTUATORS] = WRAPPED;
            const PARAMETER_NAMES: [&'static str; PARAMETERS] = PARAMETER_NAMES;
            const NOMINAL_PARAMETERS: [f64; PARAMETERS] = NOMINAL_PARAMETERS;
            const BODY_NAMES: &'static [&'static str] = &BODY_NAMES;
            const END_EFFECTOR: usize = END_EFFECTOR;
            const LIMB_NAMES: &'static [&'static str] = &LIMB_NAMES;
            const DYAD_NAMES: &'static [&'static str] = &DYAD_NAMES;
            const GRAVITY: [f64; 3] = GRAVITY;

            fn actuator_coordinates(q: &[f64; DOF], coordinates: &mut [f64; ACTUATORS]) {
                actuator_coordinates(q, coordinates)
            }
            fn actuator_jacobian(q: &[f64; DOF], jacobian: &mut [[f64; DOF]; ACTUATORS]) {
                actuator_jacobian(q, jacobian)
            }
            fn actuator_jacobian_rate_times_qd(
                q: &[f64; DOF],
                qd: &[f64; DOF],
                rate: &mut [f64; ACTUATORS],
            ) {
                actuator_jacobian_rate_times_qd(q, qd, rate)
            }
            fn mass_matrix(
                q: &[f64; DOF],
                params: &[f64; PARAMETERS],
                mass_matrix_out: &mut [[f64; DOF]; DOF],
            ) {
                mass_matrix(q, params, mass_matrix_out)
            }
            fn coriolis_forces(
                q: &[f64; DOF],
                qd: &[f64; DOF],
                params: &[f64; PARAMETERS],
                forces: &mut [f64; DOF],
            ) {
                coriolis_forces(q, qd, params, forces)
            }
            fn gravity_forces(q: &[f64; DOF], params: &[f64; PARAMETERS], forces: &mut [f64; DOF]) {
                gravity_forces(q, params, forces)
            }
            fn inverse_dynamics(
                q: &[f64; DOF],
                qd: &[f64; DOF],
                qdd: &[f64; DOF],
                params: &[f64; PARAMETERS],
                forces: &mut [f64; DOF],
            ) {
                inverse_dynamics(q, qd, qdd, params, forces)
            }
            fn inverse_dynamics_regressor(
                q: &[f64; DOF],
                qd: &[f64; DOF],
                qdd: &[f64; DOF],
                regressor: &mut [[f64; PARAMETERS]; DOF],
            ) {
                inverse_dynamics_regressor(q, qd, qdd, regressor)
            }
            #[allow(clippy::too_many_arguments)]
            fn dynamics_cycle(
                q: &[f64; DOF],
                qd: &[f64; DOF],
                qdd: &[f64; DOF],
                params: &[f64; PARAMETERS],
                coordinates: &mut [f64; ACTUATORS],
                jacobian: &mut [[f64; DOF]; ACTUATORS],
                mass_matrix_out: &mut [[f64; DOF]; DOF],
                coriolis: &mut [f64; DOF],
                gravity: &mut [f64; DOF],
                tau: &mut [f64; DOF],
            ) {
                dynamics_cycle(
                    q,
                    qd,
                    qdd,
                    params,
                    coordinates,
                    jacobian,
                    mass_matrix_out,
                    coriolis,
                    gravity,
                    tau,
                )
            }
            fn forward_dynamics_terms(
                q: &[f64; DOF],
                qd: &[f64; DOF],
                params: &[f64; PARAMETERS],
                coordinates: &mut [f64; ACTUATORS],
                jacobian: &mut [[f64; DOF]; ACTUATORS],
                mass_matrix_out: &mut [[f64; DOF]; DOF],
                bias: &mut [f64; DOF],
            ) {
                forward_dynamics_terms(q, qd, params, coordinates, jacobian, mass_matrix_out, bias)
            }
            fn potential_energy(q: &[f64; DOF], params: &[f64; PARAMETERS]) -> f64 {
                potential_energy(q, params)
            }
            fn kinetic_energy(q: &[f64; DOF], qd: &[f64; DOF], params: &[f64; PARAMETERS]) -> f64 {
                kinetic_energy(q, qd, params)
            }
            fn body_pose(q: &[f64; DOF], body: usize) -> Option<::parakin_kernel::Pose> {
                let mut rotation = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
                let mut origin = [0.0; 3];
                match body {
                    0 => {}
                    #(#pose_arms)*
                    _ => return None,
                }
                Some((rotation, origin))
            }
            fn body_jacobian(q: &[f64; DOF], body: usize) -> Option<[[f64; DOF]; 6]> {
                let mut jacobian = [[0.0; DOF]; 6];
                match body {
                    0 => {}
                    #(#jacobian_arms)*
                    _ => return None,
                }
                Some(jacobian)
            }
            #limb_pose
            #dyad_pose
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

/// The mechanism type's name in a module called `module_name`: `three_platform` →
/// `ThreePlatform`.
pub fn type_name(module_name: &str) -> String {
    camel_case(module_name)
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
