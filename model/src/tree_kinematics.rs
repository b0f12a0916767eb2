//! Numeric forward kinematics of the joint tree: every body's pose in the base frame at a
//! configuration q, through the tree joints alone (the limbs and dyads that close the loops
//! do not enter). Each joint maps a point x of its child to
//! `Trans(parent_point) · Motion(q) · Trans(−child_point) · x` in its parent, `Motion` the
//! product of the joint's elementary motions ([`JointKind::motions`](crate::JointKind::motions))
//! in order, each a rotation about or a translation along its axis, normalised here (a
//! mechanism built by hand need not give unit axes).
//!
//! This is parakin's one numeric tree kinematics: validation's check of the dyads at home,
//! the MJCF export, the picture of a mechanism, the reach checks along a swing and the naive
//! model of the benchmarks use it (the code generator derives the same chain as symbols).
//!
//! The arithmetic is on plain arrays (a rotation by rows) in the order of nalgebra's own
//! operations — Rodrigues' matrix as `Rotation3::from_axis_angle` builds it, sums of
//! products in index order, a norm as √((x² + y²) + z²) — so that it agrees to the bit with
//! the same chain composed of nalgebra's `Rotation3` and `Vector3`, which its users hold.
//!
//! ```
//! use parakin_model::tree_kinematics::body_poses;
//! let m = parakin_model::reference();
//! let poses = body_poses(&m, &m.home()).expect("a valid mechanism is a tree");
//! assert_eq!(poses.len(), m.bodies.len());
//! assert_eq!(poses[0], parakin_model::tree_kinematics::RigidTransform::IDENTITY);
//! ```

use crate::mechanism::{Body, ElementaryMotion, Joint, Mechanism};
use std::fmt;

/// A 3×3 matrix by rows.
type Matrix = [[f64; 3]; 3];

/// A rigid transform (a body's pose, a joint's, a motion's): a point x of the child frame
/// maps to `rotation·x + translation` in the parent frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidTransform {
    /// Orientation of the child frame in the parent frame, by rows.
    pub rotation: [[f64; 3]; 3],
    /// Origin of the child frame in the parent frame, m.
    pub translation: [f64; 3],
}

impl RigidTransform {
    /// The identity.
    pub const IDENTITY: RigidTransform = RigidTransform {
        rotation: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        translation: [0.0; 3],
    };

    /// The translation by `v`.
    #[inline]
    pub fn translation(v: [f64; 3]) -> RigidTransform {
        RigidTransform {
            translation: v,
            ..RigidTransform::IDENTITY
        }
    }

    /// The rotation by `angle` (rad) about the unit `axis` (Rodrigues' matrix); the identity
    /// for a zero angle.
    #[inline]
    pub fn rotation(axis: [f64; 3], angle: f64) -> RigidTransform {
        if angle == 0.0 {
            return RigidTransform::IDENTITY;
        }
        let [ux, uy, uz] = axis;
        let (sqx, sqy, sqz) = (ux * ux, uy * uy, uz * uz);
        let (sin, cos) = angle.sin_cos();
        let one_m_cos = 1.0 - cos;
        RigidTransform {
            rotation: [
                [
                    sqx + (1.0 - sqx) * cos,
                    ux * uy * one_m_cos - uz * sin,
                    ux * uz * one_m_cos + uy * sin,
                ],
                [
                    ux * uy * one_m_cos + uz * sin,
                    sqy + (1.0 - sqy) * cos,
                    uy * uz * one_m_cos - ux * sin,
                ],
                [
                    ux * uz * one_m_cos - uy * sin,
                    uy * uz * one_m_cos + ux * sin,
                    sqz + (1.0 - sqz) * cos,
                ],
            ],
            translation: [0.0; 3],
        }
    }

    /// `self · other`: the pose `other` relative to this one's child frame, in this one's
    /// parent frame.
    #[inline]
    pub fn then(&self, other: &RigidTransform) -> RigidTransform {
        let [[b00, b01, b02], [b10, b11, b12], [b20, b21, b22]] = other.rotation;
        let row = |[x, y, z]: [f64; 3]| {
            [
                x * b00 + y * b10 + z * b20,
                x * b01 + y * b11 + z * b21,
                x * b02 + y * b12 + z * b22,
            ]
        };
        let [r0, r1, r2] = self.rotation;
        RigidTransform {
            rotation: [row(r0), row(r1), row(r2)],
            translation: add(self.translation, self.rotate(other.translation)),
        }
    }

    /// R·v: a direction of the child frame in the parent frame.
    #[inline]
    pub fn rotate(&self, v: [f64; 3]) -> [f64; 3] {
        let [r0, r1, r2] = self.rotation;
        [dot(r0, v), dot(r1, v), dot(r2, v)]
    }

    /// Rᵀ·v: a direction of the parent frame in the child frame.
    #[inline]
    pub fn unrotate(&self, v: [f64; 3]) -> [f64; 3] {
        let [c0, c1, c2] = transpose(&self.rotation);
        [dot(c0, v), dot(c1, v), dot(c2, v)]
    }

    /// The image in the parent frame of a point of the child frame.
    #[inline]
    pub fn apply(&self, point: [f64; 3]) -> [f64; 3] {
        add(self.rotate(point), self.translation)
    }
}

/// a·b, summed in index order.
#[inline]
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    let ([a0, a1, a2], [b0, b1, b2]) = (a, b);
    a0 * b0 + a1 * b1 + a2 * b2
}

#[inline]
fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    let ([a0, a1, a2], [b0, b1, b2]) = (a, b);
    [a0 + b0, a1 + b1, a2 + b2]
}

#[inline]
fn transpose(m: &Matrix) -> Matrix {
    let [[a, b, c], [d, e, f], [g, h, i]] = *m;
    [[a, d, g], [b, e, h], [c, f, i]]
}

/// `v / |v|`, `None` for a vector without a direction (zero, tiny or not finite).
#[inline]
fn unit(v: [f64; 3]) -> Option<[f64; 3]> {
    let norm = dot(v, v).sqrt();
    let [x, y, z] = v;
    (norm.is_finite() && norm > 1e-12).then(|| [x / norm, y / norm, z / norm])
}

impl ElementaryMotion {
    /// The motion by `value`: the rotation by `value` about the axis, or the translation by
    /// `value` along it (the axis taken as a unit vector).
    #[inline]
    pub fn pose(&self, value: f64) -> RigidTransform {
        if self.rotation {
            RigidTransform::rotation(self.axis, value)
        } else {
            let [x, y, z] = self.axis;
            RigidTransform::translation([x * value, y * value, z * value])
        }
    }
}

/// Why a mechanism's joints give no body poses at a configuration: a configuration of the
/// wrong length, or joints that are not a tree (possible only in a mechanism built by hand;
/// validation refuses such a spec).
#[derive(Debug, Clone, PartialEq)]
pub enum TreeError {
    /// The configuration has `len` values, the mechanism `dof` coordinates.
    Configuration {
        /// Values given.
        len: usize,
        /// The mechanism's coordinates.
        dof: usize,
    },
    /// The mechanism has no bodies, not even the fixed one.
    NoBodies,
    /// A joint's child is the fixed body or no body at all.
    ChildNotMoving {
        /// The joint.
        joint: String,
    },
    /// A joint's child is the child of an earlier joint too.
    SecondParent {
        /// The joint.
        joint: String,
    },
    /// A joint's parent is neither the fixed body nor the child of an earlier joint.
    ParentNotPlaced {
        /// The joint.
        joint: String,
    },
    /// A joint's axis has no direction.
    NoDirection {
        /// The joint.
        joint: String,
        /// The axis.
        axis: [f64; 3],
    },
    /// A joint moves by a coordinate the configuration does not have.
    Coordinate {
        /// The joint.
        joint: String,
        /// The coordinate's index.
        coordinate: usize,
        /// The configuration's length.
        of: usize,
    },
    /// No joint places a moving body.
    Unplaced {
        /// The body.
        body: String,
    },
}

impl fmt::Display for TreeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TreeError::Configuration { len, dof } => write!(
                f,
                "configuration has {len} values, the mechanism {dof} coordinates"
            ),
            TreeError::NoBodies => write!(f, "no bodies"),
            TreeError::ChildNotMoving { joint } => {
                write!(f, "joint `{joint}`: child is not a moving body")
            }
            TreeError::SecondParent { joint } => {
                write!(f, "joint `{joint}`: child already has a parent joint")
            }
            TreeError::ParentNotPlaced { joint } => {
                write!(
                    f,
                    "joint `{joint}`: parent is not placed by an earlier joint"
                )
            }
            TreeError::NoDirection { joint, axis } => {
                write!(f, "joint `{joint}`: axis {axis:?} has no direction")
            }
            TreeError::Coordinate {
                joint,
                coordinate,
                of,
            } => write!(f, "joint `{joint}` uses coordinate {coordinate} of {of}"),
            TreeError::Unplaced { body } => write!(f, "body `{body}` is not in the tree"),
        }
    }
}

impl std::error::Error for TreeError {}

/// `motion` of `joint` as the kinematics applies it: its axis normalised, its coordinate
/// one of `dof`.
fn checked(
    joint: &Joint,
    motion: ElementaryMotion,
    dof: usize,
) -> Result<ElementaryMotion, TreeError> {
    let axis = unit(motion.axis).ok_or_else(|| TreeError::NoDirection {
        joint: joint.name.clone(),
        axis: motion.axis,
    })?;
    if motion.coordinate >= dof {
        return Err(TreeError::Coordinate {
            joint: joint.name.clone(),
            coordinate: motion.coordinate,
            of: dof,
        });
    }
    Ok(ElementaryMotion { axis, ..motion })
}

/// The elementary motions of `joint` in the order they compose, as the kinematics applies
/// them: unit axes, each coordinate one of `dof`.
pub fn joint_motions(joint: &Joint, dof: usize) -> Result<Vec<ElementaryMotion>, TreeError> {
    joint
        .kind
        .each_motion()
        .map(|m| checked(joint, m, dof))
        .collect()
}

/// The pose of `joint`'s child frame in its parent's frame at the configuration `q`:
/// `Trans(parent_point) · Motion(q) · Trans(−child_point)`.
pub fn joint_pose(joint: &Joint, q: &[f64]) -> Result<RigidTransform, TreeError> {
    let mut pose = RigidTransform::translation(joint.parent_point);
    for motion in joint.kind.each_motion() {
        let motion = checked(joint, motion, q.len())?;
        // Checked against q.
        let value = q.get(motion.coordinate).copied().unwrap_or(f64::NAN);
        pose = pose.then(&motion.pose(value));
    }
    Ok(pose.then(&RigidTransform::translation(joint.child_point.map(|x| -x))))
}

/// The base-frame pose of every body of `m` at the configuration `q` (body 0, the fixed
/// base, is the identity).
pub fn body_poses(m: &Mechanism, q: &[f64]) -> Result<Vec<RigidTransform>, TreeError> {
    if q.len() != m.dof() {
        return Err(TreeError::Configuration {
            len: q.len(),
            dof: m.dof(),
        });
    }
    tree_poses(&m.joints, &m.bodies, q)
}

/// [`body_poses`] of the tree of `joints` over `bodies`, the joints parent before child.
pub(crate) fn tree_poses(
    joints: &[Joint],
    bodies: &[Body],
    q: &[f64],
) -> Result<Vec<RigidTransform>, TreeError> {
    let mut poses = vec![RigidTransform::IDENTITY; bodies.len()];
    let mut placed = vec![false; bodies.len()];
    *placed.first_mut().ok_or(TreeError::NoBodies)? = true;
    for joint in joints {
        let name = || joint.name.clone();
        match placed.get(joint.child) {
            _ if joint.child == 0 => return Err(TreeError::ChildNotMoving { joint: name() }),
            None => return Err(TreeError::ChildNotMoving { joint: name() }),
            Some(true) => return Err(TreeError::SecondParent { joint: name() }),
            Some(false) => {}
        }
        let parent = match (placed.get(joint.parent), poses.get(joint.parent)) {
            (Some(true), Some(pose)) => *pose,
            _ => return Err(TreeError::ParentNotPlaced { joint: name() }),
        };
        let pose = parent.then(&joint_pose(joint, q)?);
        if let (Some(slot), Some(flag)) = (poses.get_mut(joint.child), placed.get_mut(joint.child))
        {
            (*slot, *flag) = (pose, true);
        }
    }
    match bodies.iter().zip(&placed).find(|&(_, &placed)| !placed) {
        Some((body, _)) => Err(TreeError::Unplaced {
            body: body.name.clone(),
        }),
        None => Ok(poses),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mechanism::JointKind;
    use std::f64::consts::FRAC_PI_2;

    fn close(a: [f64; 3], b: [f64; 3]) -> bool {
        a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-12)
    }

    fn joint(parent: usize, child: usize, kind: JointKind) -> Joint {
        Joint {
            name: format!("j{child}"),
            parent,
            child,
            parent_point: [1.0, 0.0, 0.0],
            child_point: [0.5, 0.0, 0.0],
            kind,
        }
    }

    fn bodies(n: usize) -> Vec<Body> {
        (0..n)
            .map(|i| Body {
                name: format!("b{i}"),
                inertia: None,
            })
            .collect()
    }

    #[test]
    fn a_quarter_turn_about_z_takes_x_to_y() {
        let r = RigidTransform::rotation([0.0, 0.0, 1.0], FRAC_PI_2);
        assert!(close(r.rotate([1.0, 0.0, 0.0]), [0.0, 1.0, 0.0]));
        assert!(close(r.unrotate([0.0, 1.0, 0.0]), [1.0, 0.0, 0.0]));
        let moved = RigidTransform::translation([1.0, 2.0, 3.0]).then(&r);
        assert!(close(moved.apply([1.0, 0.0, 0.0]), [1.0, 3.0, 3.0]));
        assert_eq!(
            RigidTransform::rotation([0.0, 0.0, 1.0], 0.0),
            RigidTransform::IDENTITY
        );
    }

    #[test]
    fn a_joint_turns_its_child_about_the_joint_centre() {
        let hinge = joint(
            0,
            1,
            JointKind::Revolute {
                // Not a unit axis: normalised.
                axis: [0.0, 0.0, 2.0],
                coordinate: 0,
            },
        );
        let pose = joint_pose(&hinge, &[FRAC_PI_2]).expect("pose");
        // The child's joint centre sits on the parent's; its origin half a unit away.
        assert!(close(pose.apply(hinge.child_point), hinge.parent_point));
        assert!(close(pose.translation, [1.0, -0.5, 0.0]));
        assert_eq!(
            joint_pose(&hinge, &[]),
            Err(TreeError::Coordinate {
                joint: "j1".into(),
                coordinate: 0,
                of: 0
            })
        );
    }

    /// A chain composes parent before child; a universal joint turns about its first axis,
    /// then about its second in the turned frame; a free joint translates along the parent
    /// axes, then turns about x, y, z in turn.
    #[test]
    fn the_poses_compose_down_the_tree() {
        let universal = joint(
            0,
            1,
            JointKind::Universal {
                axes: [[0.0, 0.0, 1.0], [1.0, 0.0, 0.0]],
                coordinates: [0, 1],
            },
        );
        let free = joint(
            1,
            2,
            JointKind::Free {
                coordinates: [2, 3, 4, 5, 6, 7],
            },
        );
        let q = [FRAC_PI_2, FRAC_PI_2, 0.1, 0.2, 0.3, FRAC_PI_2, 0.0, 0.0];
        let poses = tree_poses(&[universal, free], &bodies(3), &q).expect("poses");
        assert_eq!(poses[0], RigidTransform::IDENTITY);
        // Rot(z, π/2)·Rot(x, π/2): x → y, y → z, z → x.
        let first = poses[1];
        assert!(close(first.rotate([1.0, 0.0, 0.0]), [0.0, 1.0, 0.0]));
        assert!(close(first.rotate([0.0, 1.0, 0.0]), [0.0, 0.0, 1.0]));
        assert!(close(first.translation, [1.0, -0.5, 0.0]));
        // The free joint's centre, (1, 0, 0) + (0.1, 0.2, 0.3) in body 1's frame, carries
        // body 2's point (0.5, 0, 0); body 2 turned a quarter about x more.
        let centre = first.apply([1.1, 0.2, 0.3]);
        assert!(close(poses[2].apply([0.5, 0.0, 0.0]), centre));
        assert!(close(
            poses[2].rotate([0.0, 1.0, 0.0]),
            first.rotate([0.0, 0.0, 1.0])
        ));
    }

    #[test]
    fn no_bodies_is_an_error() {
        assert_eq!(tree_poses(&[], &[], &[]), Err(TreeError::NoBodies));
    }
}
