//! The tree kinematics refuses what is not a tree: the reference robot's joints with one
//! left out, one doubled, the last body unplaced, an axis of zero length, the base made a
//! child, and a configuration of the wrong length.

use parakin_model::tree_kinematics::{TreeError, body_poses};
use parakin_model::{JointKind, Mechanism, reference};

/// The body poses of `m` with its joints replaced by `joints`, at home.
fn poses(m: &Mechanism, joints: Vec<parakin_model::Joint>) -> Result<(), TreeError> {
    let edited = Mechanism {
        joints,
        ..m.clone()
    };
    body_poses(&edited, &edited.home()).map(|_| ())
}

#[test]
fn what_is_not_a_tree_is_an_error() {
    let m = reference();
    assert_eq!(
        body_poses(&m, &[0.0]).map(|_| ()),
        Err(TreeError::Configuration { len: 1, dof: 5 })
    );
    assert!(poses(&m, m.joints.clone()).is_ok());
    let err = poses(&m, m.joints[1..].to_vec()).expect_err("an orphan");
    assert!(matches!(err, TreeError::ParentNotPlaced { .. }), "{err}");
    let err = poses(&m, [m.joints.clone(), m.joints[..1].to_vec()].concat()).expect_err("twice");
    assert!(matches!(err, TreeError::SecondParent { .. }), "{err}");
    let err = poses(&m, m.joints[..m.joints.len() - 1].to_vec()).expect_err("a body left out");
    assert!(matches!(err, TreeError::Unplaced { .. }), "{err}");
    let mut flat = m.joints.clone();
    flat[1].kind = JointKind::Prismatic {
        axis: [0.0; 3],
        coordinate: 2,
    };
    let err = poses(&m, flat).expect_err("no axis");
    assert!(err.to_string().contains("has no direction"), "{err}");
    let mut rooted = m.joints.clone();
    rooted[0].child = 0;
    let err = poses(&m, rooted).expect_err("the base as a child");
    assert!(matches!(err, TreeError::ChildNotMoving { .. }), "{err}");
}
