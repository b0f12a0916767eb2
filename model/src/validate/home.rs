//! Numeric forward kinematics of the joint tree, for the checks of the home pose.

use crate::mechanism::{Attachment, Joint};

/// R·x for a rotation by `angle` about the unit `axis` (Rodrigues).
fn rotate(axis: [f64; 3], angle: f64, x: [f64; 3]) -> [f64; 3] {
    let (s, c) = angle.sin_cos();
    let [ax, ay, az] = axis;
    let [x0, x1, x2] = x;
    let dot = ax * x0 + ay * x1 + az * x2;
    let cross = [ay * x2 - az * x1, az * x0 - ax * x2, ax * x1 - ay * x0];
    let mut out = [0.0; 3];
    for (((o, xi), ci), ai) in out.iter_mut().zip(x).zip(cross).zip(axis) {
        *o = xi * c + ci * s + ai * dot * (1.0 - c);
    }
    out
}

/// a + s·b.
fn add_scaled(a: [f64; 3], s: f64, b: [f64; 3]) -> [f64; 3] {
    let [a0, a1, a2] = a;
    let [b0, b1, b2] = b;
    [a0 + s * b0, a1 + s * b1, a2 + s * b2]
}

/// The base-frame position at the coordinates `q` of the point `at` (numeric forward
/// kinematics of the tree, for the checks of the home pose): each joint maps a point x of
/// its child to Trans(parent_point)·Motion(q)·Trans(−child_point)·x in its parent.
pub(super) fn home_point(joints: &[Joint], q: &[f64], at: Attachment) -> [f64; 3] {
    let (mut body, mut x) = (at.body, at.point);
    while body != 0 {
        let Some(j) = joints.iter().find(|j| j.child == body) else {
            break;
        };
        x = add_scaled(x, -1.0, j.child_point);
        // The motions compose left to right, so a point is carried through the last first.
        for m in j.kind.motions().iter().rev() {
            // Validation built every joint's coordinates from the coordinate list.
            let value = q.get(m.coordinate).copied().unwrap_or(0.0);
            x = if m.rotation {
                rotate(m.axis, value, x)
            } else {
                add_scaled(x, value, m.axis)
            };
        }
        x = add_scaled(x, 1.0, j.parent_point);
        body = j.parent;
    }
    x
}
