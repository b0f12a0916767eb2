//! The resolved mechanism: every name turned into an index, every parameter expression
//! turned into a number. This is what the validated spec means; code generation and the
//! runtime read only this, never the TOML.
//!
//! Conventions (the reference file's): SI units; every point and axis is expressed in the
//! frame of the body it belongs to; the fixed body is index 0 and its frame is the world.

/// Index of a body in [`Mechanism::bodies`]; body 0 is the fixed base.
pub type BodyId = usize;
/// Index of a generalised coordinate in [`Mechanism::coordinates`] (the order of q).
pub type CoordinateId = usize;
/// Index of a limb in [`Mechanism::limbs`].
pub type LimbId = usize;
/// Index of a dyad limb in [`Mechanism::dyads`].
pub type DyadId = usize;

/// A whole mechanism, ready for code generation.
#[derive(Debug, Clone, PartialEq)]
pub struct Mechanism {
    /// Identifier of the mechanism (`three_platform`); names the generated module.
    pub name: String,
    /// One line saying what the mechanism is.
    pub description: String,
    /// Every named parameter with its evaluated value, in declaration order.
    pub parameters: Vec<(String, f64)>,
    /// The generalised coordinates, in the order of q.
    pub coordinates: Vec<Coordinate>,
    /// Bodies; index 0 is the fixed base.
    pub bodies: Vec<Body>,
    /// The kinematic tree: every moving body is the child of exactly one joint. Ordered so
    /// that a joint's parent is the base or the child of an earlier joint.
    pub joints: Vec<Joint>,
    /// Length elements closing the loops (`kind = "length"`).
    pub limbs: Vec<Limb>,
    /// Crank-driven dyads closing the loops (`kind = "dyad"`), in spec order.
    pub dyads: Vec<Dyad>,
    /// Actuators in their numbering order (#1 first).
    pub actuators: Vec<Actuator>,
    /// The spec's named `[points]`, in spec order (limbs and dyads refer to them by their
    /// attachments; kept for drawings and reports).
    pub points: Vec<NamedPoint>,
    /// Gravitational acceleration in the base frame, m/s².
    pub gravity: [f64; 3],
    /// The body that carries the tool or payload: `[mechanism] end_effector`, or the
    /// deepest body of the tree (the last of equally deep ones).
    pub end_effector: BodyId,
    /// Where the spec wrote each item, so that later phases (the dynamics checks of the
    /// code generator) can report located errors too.
    pub locations: SpecLocations,
}

/// The spec's text and the spans of its items, for errors found after validation.
///
/// Locations are not part of what a mechanism *is*: two mechanisms that differ only in
/// where their spec wrote things compare equal.
#[derive(Debug, Clone, Default)]
pub struct SpecLocations {
    pub(crate) file: String,
    pub(crate) text: std::sync::Arc<str>,
    /// Span of each coordinate's `name` value, in the order of q.
    pub(crate) coordinates: Vec<std::ops::Range<usize>>,
    /// Span of each body's `name` value, in body order (the base first).
    pub(crate) bodies: Vec<std::ops::Range<usize>>,
    /// Span of each actuator's `number` value, in actuator numbering order.
    pub(crate) actuators: Vec<std::ops::Range<usize>>,
    /// Span of the mechanism's name, for problems of the whole spec.
    pub(crate) whole: std::ops::Range<usize>,
}

impl PartialEq for SpecLocations {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

/// An item of a spec whose place [`SpecLocations::locate`] finds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SpecItem {
    /// A coordinate (index into q): its `name`.
    Coordinate(usize),
    /// A body (body index): its `name`.
    Body(usize),
    /// An actuator (index in numbering order): its `number`.
    Actuator(usize),
    /// The spec as a whole: the mechanism's `name`.
    Whole,
}

/// Where an item is written in its spec.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SpecPlace {
    /// The file name the spec was read under.
    pub file: String,
    /// Line, 1-based.
    pub line: usize,
    /// Column in characters, 1-based.
    pub column: usize,
    /// The text of that line, without its line break.
    pub text: String,
}

impl SpecLocations {
    /// Where `item` is written: file, line, column and the line's text, as the spec
    /// errors locate theirs (the mechanism's name where the item is unknown).
    pub fn locate(&self, item: SpecItem) -> SpecPlace {
        let span = match item {
            SpecItem::Coordinate(i) => self.coordinates.get(i),
            SpecItem::Body(i) => self.bodies.get(i),
            SpecItem::Actuator(i) => self.actuators.get(i),
            SpecItem::Whole => None,
        }
        .unwrap_or(&self.whole);
        let source = crate::diagnostic::Source::new(&self.text, &self.file);
        let (line, column) = source.line_col(span.start);
        let text = self
            .text
            .lines()
            .nth(line.saturating_sub(1))
            .unwrap_or("")
            .to_string();
        SpecPlace {
            file: self.file.clone(),
            line,
            column,
            text,
        }
    }

    /// An error at the `[[coordinate]]` entries of `coordinates` (indices into q), one
    /// diagnostic each, with `message` and `hint`; at the mechanism's name where no
    /// coordinate is given or the spec's text is unknown.
    pub fn error_at_coordinates(
        &self,
        coordinates: &[usize],
        message: &str,
        hint: &str,
    ) -> crate::diagnostic::SpecError {
        let spans: Vec<_> = coordinates
            .iter()
            .filter_map(|&i| self.coordinates.get(i).cloned())
            .collect();
        self.error_at(spans, message, hint)
    }

    /// An error at the `[[body]]` entries of `bodies` (body indices).
    pub fn error_at_bodies(
        &self,
        bodies: &[usize],
        message: &str,
        hint: &str,
    ) -> crate::diagnostic::SpecError {
        let spans: Vec<_> = bodies
            .iter()
            .filter_map(|&i| self.bodies.get(i).cloned())
            .collect();
        self.error_at(spans, message, hint)
    }

    /// An error at the `[[actuator]]` entries of `actuators` (indices in actuator
    /// numbering order: 0 for #1).
    pub fn error_at_actuators(
        &self,
        actuators: &[usize],
        message: &str,
        hint: &str,
    ) -> crate::diagnostic::SpecError {
        let spans: Vec<_> = actuators
            .iter()
            .filter_map(|&i| self.actuators.get(i).cloned())
            .collect();
        self.error_at(spans, message, hint)
    }

    fn error_at(
        &self,
        mut spans: Vec<std::ops::Range<usize>>,
        message: &str,
        hint: &str,
    ) -> crate::diagnostic::SpecError {
        if spans.is_empty() {
            spans.push(self.whole.clone());
        }
        let source = crate::diagnostic::Source::new(&self.text, &self.file);
        let mut diags = crate::diagnostic::Diags::default();
        for span in spans {
            diags.error_hint(span, message.to_string(), hint);
        }
        diags.into_error(&source)
    }
}

/// A generalised coordinate.
#[derive(Debug, Clone, PartialEq)]
pub struct Coordinate {
    /// Name as written in the spec (`beta`).
    pub name: String,
    /// Value at the home configuration (rad or m).
    pub home: f64,
    /// Workspace range `[min, max]` used for tests and sampling.
    pub range: [f64; 2],
}

/// A rigid body.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    /// Name as written in the spec.
    pub name: String,
    /// Inertial data; `None` for the fixed base.
    pub inertia: Option<RigidInertia>,
}

/// Mass properties of a rigid body, in its own frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidInertia {
    /// Mass, kg.
    pub mass: f64,
    /// Centre of mass in the body frame, m.
    pub com: [f64; 3],
    /// Inertia tensor about the centre of mass, in body axes, kg·m² (symmetric).
    pub inertia_com: [[f64; 3]; 3],
}

/// A joint of the kinematic tree.
///
/// The pose of the child relative to the parent is
/// `T_parent_child = Trans(parent_point) · Motion(q) · Trans(−child_point)`:
/// the joint centre is `parent_point` in the parent frame and `child_point` in the child
/// frame, and `Motion(q)` is the joint's own rotation or translation about that centre.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// Name as written in the spec.
    pub name: String,
    /// Parent body.
    pub parent: BodyId,
    /// Child body.
    pub child: BodyId,
    /// The joint centre in the parent frame, m.
    pub parent_point: [f64; 3],
    /// The joint centre in the child frame, m.
    pub child_point: [f64; 3],
    /// What motion the joint allows.
    pub kind: JointKind,
}

/// The motion a joint allows. Axes are unit vectors.
#[derive(Debug, Clone, PartialEq)]
pub enum JointKind {
    /// Rotation by q about `axis` (parent frame).
    Revolute {
        /// Unit axis.
        axis: [f64; 3],
        /// Its coordinate.
        coordinate: CoordinateId,
    },
    /// Translation by q along `axis` (parent frame).
    Prismatic {
        /// Unit axis.
        axis: [f64; 3],
        /// Its coordinate.
        coordinate: CoordinateId,
    },
    /// Two revolutes in series: `Rot(axes[0], q0) · Rot(axes[1], q1)`; the second axis is
    /// expressed in the frame after the first rotation.
    Universal {
        /// Unit axes.
        axes: [[f64; 3]; 2],
        /// Their coordinates.
        coordinates: [CoordinateId; 2],
    },
    /// Six degrees of freedom: translation (x, y, z) along the parent axes, then rotations
    /// `Rx(q3) · Ry(q4) · Rz(q5)`.
    Free {
        /// Coordinates in the order x, y, z, rx, ry, rz.
        coordinates: [CoordinateId; 6],
    },
}

/// One elementary motion of a joint: a rotation about or a translation along a unit axis
/// (in the frame before it) by one coordinate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ElementaryMotion {
    /// A rotation (else a translation).
    pub rotation: bool,
    /// The unit axis.
    pub axis: [f64; 3],
    /// The coordinate.
    pub coordinate: CoordinateId,
}

impl JointKind {
    /// The joint's elementary motions in the order they compose (parent side first): one
    /// for a revolute or prismatic joint, two rotations for a universal joint, three
    /// translations then the rotations x, y, z for a free joint.
    pub fn motions(&self) -> Vec<ElementaryMotion> {
        self.each_motion().collect()
    }

    /// [`JointKind::motions`] one by one, without allocating (the numeric tree kinematics
    /// runs through them at every configuration).
    pub fn each_motion(&self) -> impl Iterator<Item = ElementaryMotion> {
        const X: [f64; 3] = [1.0, 0.0, 0.0];
        const Y: [f64; 3] = [0.0, 1.0, 0.0];
        const Z: [f64; 3] = [0.0, 0.0, 1.0];
        let motion = |rotation, axis, coordinate| ElementaryMotion {
            rotation,
            axis,
            coordinate,
        };
        // Up to six motions: the first `count` of the list.
        let (list, count) = match *self {
            JointKind::Revolute { axis, coordinate } => ([motion(true, axis, coordinate); 6], 1),
            JointKind::Prismatic { axis, coordinate } => ([motion(false, axis, coordinate); 6], 1),
            JointKind::Universal {
                axes: [a, b],
                coordinates: [p, q],
            } => {
                let (first, second) = (motion(true, a, p), motion(true, b, q));
                ([first, second, second, second, second, second], 2)
            }
            JointKind::Free {
                coordinates: [x, y, z, rx, ry, rz],
            } => (
                [
                    motion(false, X, x),
                    motion(false, Y, y),
                    motion(false, Z, z),
                    motion(true, X, rx),
                    motion(true, Y, ry),
                    motion(true, Z, rz),
                ],
                6,
            ),
        };
        list.into_iter().take(count)
    }
}

/// A point fixed on a body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Attachment {
    /// The body.
    pub body: BodyId,
    /// The point in the body's frame, m.
    pub point: [f64; 3],
}

/// A point of the spec's `[points]`: its name and where it is.
#[derive(Debug, Clone, PartialEq)]
pub struct NamedPoint {
    /// Name as written in the spec.
    pub name: String,
    /// The body and the point in its frame.
    pub at: Attachment,
}

/// The joint at one end of a limb; the model does not distinguish them dynamically (a limb
/// is a two-force member), they are kept for export and documentation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EndJoint {
    /// Revolute.
    Revolute,
    /// Universal.
    Universal,
    /// Spherical.
    Spherical,
}

/// A length element between two bodies, made of two telescoping spin-free axisymmetric
/// links. Its length is `‖to − from‖`.
#[derive(Debug, Clone, PartialEq)]
pub struct Limb {
    /// Name as written in the spec.
    pub name: String,
    /// The end of the lower link.
    pub from: Attachment,
    /// The end of the upper link.
    pub to: Attachment,
    /// Joint types at the two ends (`from`, `to`).
    pub end_joints: [EndJoint; 2],
    /// The link attached at `from`.
    pub lower_link: LimbLink,
    /// The link attached at `to`.
    pub upper_link: LimbLink,
}

/// One link of a limb: axisymmetric, centre of mass on the limb axis, zero axial inertia.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LimbLink {
    /// Mass, kg.
    pub mass: f64,
    /// Distance of the centre of mass from the link's own end, towards the other end, m.
    pub com_distance: f64,
    /// Inertia about any axis through the centre of mass perpendicular to the limb, kg·m².
    pub inertia_perpendicular: f64,
}

/// Which of a dyad's two assemblies the mechanism is in (see [`Dyad`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Branch {
    /// n · (crank × (P − crank tip)) > 0.
    Positive,
    /// n · (crank × (P − crank tip)) < 0.
    Negative,
}

impl Branch {
    /// +1 for [`Branch::Positive`], −1 for [`Branch::Negative`].
    pub fn sign(self) -> f64 {
        match self {
            Branch::Positive => 1.0,
            Branch::Negative => -1.0,
        }
    }
}

/// A dyad's crank: a rigid link turning about the driven joint's axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CrankLink {
    /// Mass, kg.
    pub mass: f64,
    /// Distance of the centre of mass from the pivot, along the crank, m.
    pub com_distance: f64,
    /// Inertia about the axis through the centre of mass parallel to the driven axis, kg·m².
    pub inertia: f64,
}

/// A rotary-actuated limb: a driven revolute at the point B (`from`, on the fixed base), a
/// crank of length a (`proximal`) and a distal link of length b (`distal`) to the point P
/// (`to`, on a moving body).
///
/// The crank is a·(cos θ·z + sin θ·(n × z)) with n = `axis` and z = `zero` (unit,
/// perpendicular, in the base frame); θ is the actuator coordinate, in (−π, π]. P fixes θ
/// through |P − (B + crank)| = b, a circle–sphere intersection with two solutions:
/// [`Branch`] picks one.
///
/// The driven joint's body must be the fixed base: the crank then turns about a fixed
/// axis, its dynamics are those of (m·d, I_pivot) alone.
#[derive(Debug, Clone, PartialEq)]
pub struct Dyad {
    /// Name as written in the spec.
    pub name: String,
    /// B, the driven joint's centre, on the base.
    pub from: Attachment,
    /// P, the distal link's far joint centre.
    pub to: Attachment,
    /// n, the unit axis of the driven joint (base frame).
    pub axis: [f64; 3],
    /// z, the unit direction of the crank at θ = 0, perpendicular to n.
    pub zero: [f64; 3],
    /// a, the crank's length, m (> 0).
    pub proximal: f64,
    /// b, the distal link's length, m (> 0).
    pub distal: f64,
    /// The assembly mode.
    pub branch: Branch,
    /// The joints at B, at the crank tip and at P (the first is revolute; they are kept for
    /// export and documentation, the distal link is a two-force member).
    pub joints: [EndJoint; 3],
    /// The crank.
    pub proximal_link: CrankLink,
    /// The distal link (spin-free, axisymmetric; its `com_distance` from the crank tip).
    pub distal_link: LimbLink,
}

impl Dyad {
    /// The reach margin below which a dyad counts as folded, its crank and distal link
    /// aligned ([`Dyad::margin`] is the squared sine of the angle: 1e-6 is 0.06°): the
    /// home pose must be above it, and the tools report a pose below it.
    pub const FOLD_MARGIN: f64 = 1e-6;

    /// The reach margin of the dyad with its far point at `p` (base frame):
    /// (ρ² − k²)/b², with d = p − B, ρ² = |d|² − (n·d)², k = (|d|² + a² − b²)/(2a).
    /// Negative: P is out of reach; 0: crank and distal link in one plane with the axis
    /// (folded or stretched, the dyad's own singularity); otherwise the squared sine of
    /// the distal link's angle to that plane.
    pub fn margin(&self, p: [f64; 3]) -> f64 {
        let [px, py, pz] = p;
        let [bx, by, bz] = self.from.point;
        let d = [px - bx, py - by, pz - bz];
        let dd: f64 = d.iter().map(|x| x * x).sum();
        let dn: f64 = d.iter().zip(&self.axis).map(|(x, n)| x * n).sum();
        let (a, b) = (self.proximal, self.distal);
        let k = (dd + a * a - b * b) / (2.0 * a);
        (dd - dn * dn - k * k) / (b * b)
    }
}

/// What an actuator drives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Driven {
    /// The length of a limb.
    Limb(LimbId),
    /// The crank angle θ of a dyad limb (rad; the actuator's force is a torque, N·m).
    Dyad(DyadId),
    /// A generalised coordinate directly (a motor in a tree joint).
    Coordinate(CoordinateId),
}

/// An actuator.
#[derive(Debug, Clone, PartialEq)]
pub struct Actuator {
    /// Its number (#1 is the first).
    pub number: u32,
    /// Name as written in the spec.
    pub name: String,
    /// The limb or coordinate it drives.
    pub driven: Driven,
    /// Control role.
    pub role: Role,
    /// Force (N) or torque (N·m) limit, symmetric: |f| ≤ limit.
    pub limit: f64,
    /// Drivetrain, where the spec gives one.
    pub drive: Option<Drive>,
    /// Stroke: the range `[min, max]` of the actuator coordinate (a limb's length in m, a
    /// coordinate in m or rad), where the spec gives one (`stroke = [min, max]`), with
    /// min < max, both finite. The model has no kinematics, so whether home lies within
    /// the stroke is checked where L(q) is evaluated (`parakin workspace`), not here.
    pub stroke: Option<[f64; 2]>,
}

impl Actuator {
    /// The stroke `[min, max]`, `[−∞, +∞]` where the spec gives none.
    pub fn stroke_or_unbounded(&self) -> [f64; 2] {
        self.stroke.unwrap_or([f64::NEG_INFINITY, f64::INFINITY])
    }
}

/// The actuators' vocabulary is the kernel interface's (defined once, for the spec and for
/// the generated kernels that carry it): how the controller treats an actuator, the
/// transmission between motor and joint, and a servo drive.
pub use parakin_kernel::{Drive, Role, Transmission};

impl Mechanism {
    /// Number of generalised coordinates (degrees of freedom of the tree).
    pub fn dof(&self) -> usize {
        self.coordinates.len()
    }

    /// The home configuration q0.
    pub fn home(&self) -> Vec<f64> {
        self.coordinates.iter().map(|c| c.home).collect()
    }

    /// Index of a body by name.
    pub fn body_index(&self, name: &str) -> Option<BodyId> {
        self.bodies.iter().position(|b| b.name == name)
    }

    /// The value of a named parameter.
    pub fn parameter(&self, name: &str) -> Option<f64> {
        self.parameters
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| *v)
    }
}
