//! The generated module's constants: its sizes, the coordinates' names, home and ranges,
//! the actuators' names, roles, limits, strokes and drives, the inertial parameters, the
//! bodies, limbs and dyads, and gravity.

use super::expr::number;
use crate::derive::KernelSet;
use parakin_model::{Drive, Driven, Mechanism, Role, Transmission};
use proc_macro2::{Literal, TokenStream};
use quote::quote;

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

/// The constants of mechanism `m`, whose inertial parameters are those of `set`.
pub(super) fn constants(m: &Mechanism, set: &KernelSet) -> TokenStream {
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
    let drives = m.actuators.iter().map(|a| drive(a.drive.as_ref()));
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
    let actuator_doc = actuator_doc(m);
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

/// An actuator's drivetrain as an `Option<parakin_kernel::Drive>` literal.
fn drive(drive: Option<&Drive>) -> TokenStream {
    match drive {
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
    }
}

/// The doc of `ACTUATOR_NAMES`: what each actuator drives, in numbering order.
fn actuator_doc(m: &Mechanism) -> String {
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
    format!(
        " Actuator names, in numbering order: {}.",
        driven_docs.join("; ")
    )
}
