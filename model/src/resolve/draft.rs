//! The draft: the spec with every parameter and value a number and every reference an
//! index, still carrying the spans validation needs for its diagnostics.

use crate::diagnostic::Span;
use crate::mechanism::{Branch, Driven, EndJoint, Role};

/// A number with the span it was written at.
#[derive(Debug, Clone)]
pub(crate) struct Num {
    pub(crate) v: f64,
    pub(crate) span: Span,
}

/// A 3-vector with the span it was written at.
#[derive(Debug, Clone)]
pub(crate) struct Vec3 {
    pub(crate) v: [f64; 3],
    pub(crate) span: Span,
}

/// A name with the span it was written at.
#[derive(Debug, Clone)]
pub(crate) struct Named {
    pub(crate) name: String,
    pub(crate) span: Span,
}

/// A reference resolved to an index, with the span of the reference.
#[derive(Debug, Clone)]
pub(crate) struct Ref {
    pub(crate) index: usize,
    pub(crate) span: Span,
}

/// The spec with names and parameters resolved; indices are in spec order.
#[derive(Debug)]
pub(crate) struct Draft {
    pub(crate) name: Named,
    pub(crate) description: String,
    pub(crate) gravity: [f64; 3],
    pub(crate) parameters: Vec<(String, f64)>,
    pub(crate) coordinates: Vec<DCoordinate>,
    pub(crate) bodies: Vec<DBody>,
    pub(crate) joints: Vec<DJoint>,
    pub(crate) limbs: Vec<DLimb>,
    /// The `[points]` that resolved, by name, in spec order.
    pub(crate) points: Vec<(String, DPoint)>,
    pub(crate) drives: Vec<DDrive>,
    pub(crate) actuators: Vec<DActuator>,
    /// `end_effector`, where given.
    pub(crate) end_effector: Option<Ref>,
    /// Where to point a problem of the spec as a whole (the mechanism name).
    pub(crate) whole: Span,
}

/// A coordinate.
#[derive(Debug)]
pub(crate) struct DCoordinate {
    pub(crate) name: Named,
    pub(crate) home: Num,
    /// `[min, max]` and the span of the list, where given.
    pub(crate) range: Option<([Num; 2], Span)>,
}

/// A body.
#[derive(Debug)]
pub(crate) struct DBody {
    pub(crate) name: Named,
    /// The span of `fixed = true`, for the fixed body.
    pub(crate) fixed: Option<Span>,
    /// Mass properties of a moving body.
    pub(crate) inertia: Option<DInertia>,
}

/// Mass properties as written.
#[derive(Debug)]
pub(crate) struct DInertia {
    pub(crate) mass: Num,
    pub(crate) com: [f64; 3],
    pub(crate) tensor: [[f64; 3]; 3],
    pub(crate) tensor_span: Span,
}

/// A joint.
#[derive(Debug)]
pub(crate) struct DJoint {
    pub(crate) name: Named,
    pub(crate) parent: Ref,
    pub(crate) child: Ref,
    pub(crate) parent_point: [f64; 3],
    pub(crate) child_point: [f64; 3],
    pub(crate) kind: DJointKind,
}

/// A joint's motion; axes not yet normalised.
#[derive(Debug)]
pub(crate) enum DJointKind {
    Revolute {
        axis: Vec3,
        coordinate: Ref,
    },
    Prismatic {
        axis: Vec3,
        coordinate: Ref,
    },
    Universal {
        axes: [Vec3; 2],
        coordinates: [Ref; 2],
    },
    Free {
        coordinates: [Ref; 6],
    },
}

impl DJointKind {
    /// The coordinates the joint uses.
    pub(crate) fn coordinates(&self) -> &[Ref] {
        match self {
            DJointKind::Revolute { coordinate, .. } | DJointKind::Prismatic { coordinate, .. } => {
                std::slice::from_ref(coordinate)
            }
            DJointKind::Universal { coordinates, .. } => coordinates,
            DJointKind::Free { coordinates } => coordinates,
        }
    }
}

/// A point on a body.
#[derive(Debug, Clone)]
pub(crate) struct DPoint {
    pub(crate) body: usize,
    pub(crate) at: [f64; 3],
}

/// A limb.
#[derive(Debug)]
pub(crate) struct DLimb {
    pub(crate) name: Named,
    pub(crate) from: (DPoint, Span),
    pub(crate) to: (DPoint, Span),
    pub(crate) kind: DLimbKind,
}

/// What kind of limb, with the fields of that kind.
#[derive(Debug)]
pub(crate) enum DLimbKind {
    Length {
        end_joints: [EndJoint; 2],
        lower: DLink,
        upper: DLink,
    },
    Dyad(DDyad),
}

/// A dyad limb's own fields.
#[derive(Debug)]
pub(crate) struct DDyad {
    pub(crate) axis: Vec3,
    pub(crate) zero: Vec3,
    pub(crate) proximal: Num,
    pub(crate) distal: Num,
    pub(crate) branch: Branch,
    pub(crate) joints: ([EndJoint; 3], Span),
    pub(crate) crank: DCrank,
    pub(crate) distal_link: DLink,
}

/// A dyad's crank as written.
#[derive(Debug, Clone)]
pub(crate) struct DCrank {
    pub(crate) mass: Num,
    pub(crate) com: Num,
    pub(crate) inertia: Num,
}

/// A limb link.
#[derive(Debug, Clone)]
pub(crate) struct DLink {
    pub(crate) mass: Num,
    pub(crate) com: Num,
    pub(crate) inertia: Num,
}

/// A transmission as written.
#[derive(Debug, Clone)]
pub(crate) enum DTransmission {
    BallScrew { lead: Num },
    Gear { ratio: Num },
}

/// A drive.
#[derive(Debug, Clone)]
pub(crate) struct DDrive {
    pub(crate) name: Named,
    pub(crate) transmission: DTransmission,
    pub(crate) efficiency: Num,
    pub(crate) rotor_inertia: Num,
    pub(crate) viscous_damping: Num,
    pub(crate) coulomb_friction: Num,
    pub(crate) stiffness: Num,
    pub(crate) damping: Num,
}

/// An actuator.
#[derive(Debug)]
pub(crate) struct DActuator {
    pub(crate) number: (i64, Span),
    pub(crate) name: Named,
    pub(crate) driven: Driven,
    pub(crate) role: Role,
    /// Span of the `role` value.
    pub(crate) role_span: Span,
    pub(crate) limit: Num,
    /// Index into [`Draft::drives`].
    pub(crate) drive: Option<usize>,
    /// `stroke = [min, max]` and the span of the list, where given.
    pub(crate) stroke: Option<([Num; 2], Span)>,
}
