//! A MuJoCo MJCF model of any [`Mechanism`], for verification against MuJoCo.
//!
//! # How each element maps
//!
//! - **Bodies.** The fixed body 0 is `<worldbody>`; every other body becomes a `<body>` named
//!   as in the spec, nested under its tree parent. Its `pos`/`quat` are the pose relative to
//!   the parent at the **home configuration**, so that every body frame of the MJCF model is
//!   exactly the model's body frame. Inertial data become `<inertial>` with `mass`, `pos`
//!   (the centre of mass) and `diaginertia` when the tensor is diagonal, `fullinertia`
//!   otherwise. A zero principal inertia (the axisymmetric links' axial one) is raised to
//!   [`MjcfOptions::min_inertia`] (1e-8 kg·m², which the reference file allows). Geoms are
//!   visual only (`inertiafromgeom="false"`, contacts disabled).
//! - **Tree joints.** Every coordinate becomes one scalar MuJoCo joint named after the
//!   coordinate, with `ref` = its home value, so that **MuJoCo's qpos of that joint is the
//!   coordinate itself** and its qvel the coordinate's rate: revolute → `hinge`, prismatic →
//!   `slide`, universal → two `hinge`s in the same body (MuJoCo composes the joints of a body
//!   in order, each about its axis in the frame left by the previous ones, exactly as
//!   `Rot(a0, q0)·Rot(a1, q1)`), free → three `slide`s and three `hinge`s in one body
//!   (translation along the parent axes, then `Rx·Ry·Rz`). A MuJoCo `freejoint` would
//!   store a quaternion and a body-frame angular velocity, which is not the model's q; the
//!   six scalar joints are the model's coordinates one to one. Because the body is written
//!   at the home pose, the axes are given in that pose's child frame: joint k's axis is
//!   `(R_{k+1}(h)…R_K(h))ᵀ·a_k`, the rotations after it at their home values undone.
//!   Every joint's `pos` is the joint centre in the child frame.
//! - **Limbs.** A limb `l` from body F (point `from`) to body T (point `to`) becomes a body
//!   `l.lower` nested in F at `from`, its z axis along the limb at home, with a `ball` joint
//!   `l.ball` at its origin and the lower link's mass at `(0, 0, com_distance)`; inside it a
//!   body `l.upper` at `(0, 0, L0)` with a `slide` joint `l.slide` along z (`ref` = L0, so
//!   **qpos of `l.slide` is the limb length**) and the upper link's mass at
//!   `(0, 0, −com_distance)`. Both links have inertia `diag(I⊥, I⊥, min_inertia)`. Site
//!   `l.end` is the upper link's end, site `l.to` the point `to` on T and site `l.from` the
//!   point `from` on F; the equality `<connect name="l" site1="l.end" site2="l.to"/>` closes
//!   the loop. The ball joint has a spin degree of freedom the model does not have; with the
//!   links axisymmetric it carries (almost) no inertia and no coupling.
//! - **Dyads.** A dyad `d` becomes a body `d.crank` in the world at its pivot B, its x axis
//!   along the crank and z along the driven axis at home, on a `hinge` `d.crank` about z
//!   (`ref` = θ at home, so **qpos of `d.crank` is the crank angle θ**), its mass at
//!   `(com, 0, 0)` and inertia `diag(floor, I, I)`; in it a body `d.distal` at the crank
//!   tip `(a, 0, 0)`, its z axis along the distal link at home, on a `ball` joint `d.ball`
//!   (also for an RRR dyad: a hinge would make the connect's rows dependent),
//!   with the link's mass at `(0, 0, com)`, inertia `diag(I⊥, I⊥, floor)` and the site
//!   `d.end` at `(0, 0, b)`; the site `d.to` is P on its body, and `<connect name="d">`
//!   closes the loop. A dyad actuator is a `<motor>` on `d.crank` (ctrl the torque).
//!   `<custom>` holds `parakin:dyad:i` and `parakin:dyad_geometry:i` = (a, b, σ, zero).
//! - **Actuators.** In numbering order (so `ctrl[i]` is actuator #i+1): a limb actuator is a
//!   `<motor>` on `l.slide` with gear 1, so ctrl is the axial force, positive pushing the
//!   ends apart; a coordinate actuator is a `<motor>` on that coordinate's joint (torque or
//!   force of the joint, acting on the child, reaction on the parent). No control limits.
//! - **Options.** Gravity from the spec; a small time step; the `implicitfast` integrator;
//!   the Newton solver with a tight tolerance; contacts disabled; the connect equalities as
//!   stiff as MuJoCo allows (`solimp` 0.9999, `solref` timeconst twice the step).
//! - **Metadata.** `<custom>` texts `parakin:coordinate:i` (coordinate names in the order
//!   of q), `parakin:limb:i` and `parakin:actuator:i`, and numerics `parakin:range:i` (the
//!   coordinates' workspace ranges), so that a script can map parakin's vectors onto
//!   MuJoCo's and sample states without knowing the spec.
//!
//! # Where it is written
//!
//! `plan.rs` computes and checks everything first (the poses at home from
//! [`parakin_model::tree_kinematics`], the limbs' axes, the dyads' angles, the names);
//! `bodies.rs` writes the body tree, `document.rs` the document around it.

mod bodies;
mod document;
mod options;
mod plan;
#[cfg(test)]
mod tests;

pub use options::{Integrator, MjcfOptions};

use crate::ExportError;
use parakin_model::Mechanism;
use plan::Plan;

/// The MJCF model of `mechanism` (see the module documentation for the mapping).
pub fn mjcf(mechanism: &Mechanism, options: &MjcfOptions) -> Result<String, ExportError> {
    if !(options.timestep > 0.0 && options.min_inertia > 0.0) {
        return Err(ExportError::Invalid(
            "time step and inertia floor must be positive".into(),
        ));
    }
    if !mechanism.gravity.iter().all(|g| g.is_finite()) {
        return Err(ExportError::Invalid("gravity is not finite".into()));
    }
    let plan = Plan::new(mechanism, options)?;
    plan.check_names()?;
    plan.write()
}
