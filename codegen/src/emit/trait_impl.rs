//! The generated mechanism type and its `parakin_kernel::Mechanism` implementation: the
//! associated constants, the kernels as methods, and the poses and Jacobians of the bodies,
//! limbs and dyads chosen by index.

use crate::naming::{identifier, type_name};
use parakin_model::Mechanism;
use proc_macro2::TokenStream;
use quote::{format_ident, quote};

/// The unit type of module `module_name` (the mechanism `m` of spec `spec_name`, whose text
/// hashes to `hash`) and its `parakin_kernel::Mechanism` implementation.
pub(super) fn trait_impl(
    m: &Mechanism,
    module_name: &str,
    spec_name: &str,
    hash: u64,
) -> TokenStream {
    let ty = format_ident!("{}", type_name(module_name));
    let name = &m.name;
    let type_doc = format!(
        " The `{name}` mechanism as a type, for code generic over mechanisms \
         (see `parakin_kernel::Mechanism`)."
    );
    let constants = associated_constants(name, spec_name, hash);
    let kernels = kernel_methods();
    let bodies = body_methods(m);
    let limb_pose = limb_pose_method(m);
    let dyad_pose = dyad_pose_method(m);
    quote! {
        #[doc = #type_doc]
        #[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
        pub struct #ty;

        impl ::parakin_kernel::Mechanism<DOF, ACTUATORS, PARAMETERS> for #ty {
            #constants
            #kernels
            #bodies
            #limb_pose
            #dyad_pose
        }
    }
}

/// The associated constants: the mechanism's name, its spec's file and hash, and the
/// module's constants.
fn associated_constants(name: &str, spec_name: &str, hash: u64) -> TokenStream {
    quote! {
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
    }
}

/// The kernels as the trait's methods, each calling the module's function of its name.
fn kernel_methods() -> TokenStream {
    quote! {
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
            rate: &mut [f64; ACTUATORS],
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
                rate,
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
    }
}

/// `body_pose` and `body_jacobian`: the kernel of the body chosen by index (the base's pose
/// is the identity, its Jacobian zero); `None` past the last body.
fn body_methods(m: &Mechanism) -> TokenStream {
    let pose_arms = m.bodies.iter().enumerate().skip(1).map(|(i, b)| {
        let f = format_ident!("body_pose_{}", identifier(&b.name));
        quote!(#i => #f(q, &mut rotation, &mut origin),)
    });
    let jacobian_arms = m.bodies.iter().enumerate().skip(1).map(|(i, b)| {
        let f = format_ident!("body_jacobian_{}", identifier(&b.name));
        quote!(#i => #f(q, &mut jacobian),)
    });
    quote! {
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
    }
}

/// `limb_pose`: the kernel of the length limb chosen by index; `None` past the last one.
fn limb_pose_method(m: &Mechanism) -> TokenStream {
    let limb_arms = m.limbs.iter().enumerate().map(|(i, l)| {
        let f = format_ident!("limb_pose_{}", identifier(&l.name));
        quote!(#i => #f(q, &mut ends, &mut axis),)
    });
    if m.limbs.is_empty() {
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
    }
}

/// `dyad_pose`: the kernel of the dyad chosen by index; `None` past the last one.
fn dyad_pose_method(m: &Mechanism) -> TokenStream {
    let dyad_arms = m.dyads.iter().enumerate().map(|(i, d)| {
        let f = format_ident!("dyad_pose_{}", identifier(&d.name));
        quote!(#i => #f(q, &mut points, &mut margin),)
    });
    if m.dyads.is_empty() {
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
    }
}
