//! The joint tree: each joint's kind, each coordinate used by exactly one joint, each moving
//! body the child of exactly one joint, every body reached from the fixed one; the joints
//! ordered parent before child (spec order where the tree allows). And the end effector,
//! named or the deepest body of the tree.

use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap};

use super::bodies::BodyOrder;
use super::validator::Validator;
use crate::diagnostic::Span;
use crate::mechanism::{Joint, JointKind};
use crate::resolve::{DJoint, DJointKind, Draft};

/// The joints, parent before child; a joint in error is reported and left out.
#[allow(clippy::indexing_slicing)]
pub(super) fn joints(v: &mut Validator, d: &Draft, order: &BodyOrder) -> Vec<Joint> {
    let (base, remap) = (order.base, &order.remap);
    // Kinds, coordinate use, one parent joint per moving body.
    let mut kinds: Vec<Option<JointKind>> = Vec::with_capacity(d.joints.len());
    let mut used_by: Vec<Option<(usize, Span)>> = vec![None; d.coordinates.len()];
    let mut parent_joint: Vec<Option<usize>> = vec![None; d.bodies.len()];
    let mut tree_ok = true;
    for (ji, j) in d.joints.iter().enumerate() {
        kinds.push(joint_kind(v, j));
        claim_coordinates(v, d, ji, &mut used_by);
        tree_ok &= claim_child(v, d, ji, base, &mut parent_joint);
    }
    for (ci, c) in d.coordinates.iter().enumerate() {
        if used_by[ci].is_none() {
            v.diags.error_hint(
                c.name.span.clone(),
                format!("coordinate `{}` is not used by any joint", c.name.name),
                "give it to a joint's `coordinate` or `coordinates`, or remove it",
            );
        }
    }
    // Reachability from the base, and the joint order (spec order where the tree allows).
    let joint_order = match (base, tree_ok) {
        (Some(base), true) => joint_order(v, d, base, &parent_joint),
        _ => Vec::new(),
    };
    let mut joints = Vec::with_capacity(d.joints.len());
    for &ji in &joint_order {
        let j = &d.joints[ji];
        if let Some(kind) = kinds[ji].clone() {
            joints.push(Joint {
                name: j.name.name.clone(),
                parent: remap[j.parent.index],
                child: remap[j.child.index],
                parent_point: j.parent_point,
                child_point: j.child_point,
                kind,
            });
        }
    }
    joints
}

/// The mechanism's kind of joint `j`: unit axes, a universal joint's two not parallel.
fn joint_kind(v: &mut Validator, j: &DJoint) -> Option<JointKind> {
    match &j.kind {
        DJointKind::Revolute { axis, coordinate } => v.unit(axis).map(|axis| JointKind::Revolute {
            axis,
            coordinate: coordinate.index,
        }),
        DJointKind::Prismatic { axis, coordinate } => {
            v.unit(axis).map(|axis| JointKind::Prismatic {
                axis,
                coordinate: coordinate.index,
            })
        }
        DJointKind::Universal { axes, coordinates } => {
            let a = v.unit(&axes[0]);
            let b = v.unit(&axes[1]);
            match (a, b) {
                (Some(a), Some(b)) => {
                    let cross = [
                        a[1] * b[2] - a[2] * b[1],
                        a[2] * b[0] - a[0] * b[2],
                        a[0] * b[1] - a[1] * b[0],
                    ];
                    if cross.iter().map(|c| c * c).sum::<f64>().sqrt() < 1e-9 {
                        v.diags.error_hint(
                            axes[1].span.clone(),
                            format!("the axes of universal joint `{}` are parallel", j.name.name),
                            "a universal joint needs two independent axes",
                        );
                        None
                    } else {
                        Some(JointKind::Universal {
                            axes: [a, b],
                            coordinates: [coordinates[0].index, coordinates[1].index],
                        })
                    }
                }
                _ => None,
            }
        }
        DJointKind::Free { coordinates } => {
            let mut c = [0; 6];
            for (slot, r) in c.iter_mut().zip(coordinates) {
                *slot = r.index;
            }
            Some(JointKind::Free { coordinates: c })
        }
    }
}

/// Marks the coordinates of joint `ji` as used by it in `used_by`; a coordinate used before
/// is reported.
#[allow(clippy::indexing_slicing)]
fn claim_coordinates(
    v: &mut Validator,
    d: &Draft,
    ji: usize,
    used_by: &mut [Option<(usize, Span)>],
) {
    let j = &d.joints[ji];
    for r in j.kind.coordinates() {
        match &used_by[r.index] {
            Some((other, first)) => {
                let line = v.line(first);
                v.diags.error_hint(
                    r.span.clone(),
                    format!(
                        "coordinate `{}` is already used by joint `{}`",
                        d.coordinates[r.index].name.name, d.joints[*other].name.name
                    ),
                    format!("each coordinate belongs to exactly one joint; the first use is at line {line}"),
                );
            }
            None => used_by[r.index] = Some((ji, r.span.clone())),
        }
    }
}

/// Makes joint `ji` the parent joint of its child in `parent_joint`; false (reported) when
/// the child is the fixed body, the parent itself, or the child of another joint.
#[allow(clippy::indexing_slicing)]
fn claim_child(
    v: &mut Validator,
    d: &Draft,
    ji: usize,
    base: Option<usize>,
    parent_joint: &mut [Option<usize>],
) -> bool {
    let j = &d.joints[ji];
    let (parent, child) = (j.parent.index, j.child.index);
    if Some(child) == base {
        v.diags.error_hint(
            j.child.span.clone(),
            format!(
                "joint `{}` has the fixed body `{}` as its child",
                j.name.name, d.bodies[child].name.name
            ),
            "the fixed body is the root of the tree: make it the parent",
        );
        false
    } else if parent == child {
        v.diags.error(
            j.child.span.clone(),
            format!(
                "joint `{}` connects body `{}` to itself",
                j.name.name, d.bodies[child].name.name
            ),
        );
        false
    } else if let Some(other) = parent_joint[child] {
        let line = v.line(&d.joints[other].name.span);
        v.diags.error_hint(
            j.child.span.clone(),
            format!(
                "body `{}` is already the child of joint `{}`",
                d.bodies[child].name.name, d.joints[other].name.name
            ),
            format!(
                "every moving body is the child of exactly one joint; `{}` is at line {line}; close loops with limbs",
                d.joints[other].name.name
            ),
        );
        false
    } else {
        parent_joint[child] = Some(ji);
        true
    }
}

/// The joints in tree order: from the fixed body `base` down, the joint written first among
/// those ready; the bodies it does not reach are reported.
#[allow(clippy::indexing_slicing)]
fn joint_order(
    v: &mut Validator,
    d: &Draft,
    base: usize,
    parent_joint: &[Option<usize>],
) -> Vec<usize> {
    let mut joint_order = Vec::with_capacity(d.joints.len());
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); d.bodies.len()];
    for (ji, j) in d.joints.iter().enumerate() {
        children[j.parent.index].push(ji);
    }
    let mut reached = vec![false; d.bodies.len()];
    reached[base] = true;
    let mut ready: BinaryHeap<Reverse<usize>> =
        children[base].iter().map(|&j| Reverse(j)).collect();
    while let Some(Reverse(ji)) = ready.pop() {
        joint_order.push(ji);
        let child = d.joints[ji].child.index;
        reached[child] = true;
        ready.extend(children[child].iter().map(|&j| Reverse(j)));
    }
    report_unreached(v, d, base, parent_joint, &reached);
    joint_order
}

/// Reports the bodies not `reached` from the fixed body `base`: those without a parent joint
/// and, once, each cycle of joints.
#[allow(clippy::indexing_slicing)]
fn report_unreached(
    v: &mut Validator,
    d: &Draft,
    base: usize,
    parent_joint: &[Option<usize>],
    reached: &[bool],
) {
    // Unreached bodies: without a parent joint (reported), below one of those (not
    // reported again), or on or below a cycle (the cycle is reported).
    let mut reported = vec![false; d.bodies.len()];
    for b in 0..d.bodies.len() {
        if !reached[b] && d.bodies[b].fixed.is_none() && parent_joint[b].is_none() {
            reported[b] = true;
            v.diags.error_hint(
                d.bodies[b].name.span.clone(),
                format!(
                    "body `{}` is not reached from the fixed body `{}`",
                    d.bodies[b].name.name, d.bodies[base].name.name
                ),
                "no joint has it as its child: connect it with a joint",
            );
        }
    }
    for b in 0..d.bodies.len() {
        if reached[b] || reported[b] || d.bodies[b].fixed.is_some() {
            continue;
        }
        report_cycle_above(v, d, base, b, parent_joint, reached, &mut reported);
    }
}

/// Walks up the parent joints from body `b` until a reported, reached or repeated body,
/// reporting the cycle of a repeated one, and marks the bodies walked as `reported`.
#[allow(clippy::indexing_slicing)]
fn report_cycle_above(
    v: &mut Validator,
    d: &Draft,
    base: usize,
    b: usize,
    parent_joint: &[Option<usize>],
    reached: &[bool],
    reported: &mut [bool],
) {
    let mut path: Vec<usize> = Vec::new();
    let mut on_path: HashMap<usize, usize> = HashMap::new();
    let mut at = b;
    loop {
        if reported[at] || reached[at] || d.bodies[at].fixed.is_some() {
            break;
        }
        if let Some(&pos) = on_path.get(&at) {
            // `path` walks child -> parent; the cycle in tree order (parent ->
            // child), starting at the joint written first.
            let mut cycle: Vec<usize> = path[pos..].iter().rev().copied().collect();
            let joint_of = |body: usize| parent_joint[body].unwrap_or(0);
            let start = (0..cycle.len())
                .min_by_key(|&i| joint_of(cycle[i]))
                .unwrap_or(0);
            cycle.rotate_left(start);
            let first = joint_of(cycle[0]);
            let joint_names: Vec<String> = cycle
                .iter()
                .map(|&body| format!("`{}`", d.joints[joint_of(body)].name.name))
                .collect();
            // Each joint's child, preceded by the first joint's parent.
            let mut names = vec![format!(
                "`{}`",
                d.bodies[d.joints[first].parent.index].name.name
            )];
            names.extend(
                cycle
                    .iter()
                    .map(|&body| format!("`{}`", d.bodies[body].name.name)),
            );
            v.diags.error_hint(
                d.joints[first].name.span.clone(),
                format!(
                    "joints {} form a cycle: {}",
                    joint_names.join(", "),
                    names.join(" -> ")
                ),
                format!(
                    "the joints must form a tree rooted at the fixed body `{}`; close loops with limbs",
                    d.bodies[base].name.name
                ),
            );
            break;
        }
        on_path.insert(at, path.len());
        path.push(at);
        match parent_joint[at] {
            Some(j) => at = d.joints[j].parent.index,
            None => {
                // The chain ends at a body without a parent joint: reported there.
                break;
            }
        }
    }
    for body in path {
        reported[body] = true;
    }
}

/// The end effector: named, or the deepest body of the tree (the last of equals).
#[allow(clippy::indexing_slicing)]
pub(super) fn end_effector(
    v: &mut Validator,
    d: &Draft,
    remap: &[usize],
    body_count: usize,
    joints: &[Joint],
) -> usize {
    match &d.end_effector {
        Some(r) if remap[r.index] == 0 => {
            v.diags.error_hint(
                r.span.clone(),
                format!(
                    "end effector `{}` is the fixed base",
                    d.bodies[r.index].name.name
                ),
                "name a moving body: the one that carries the tool or payload",
            );
            0
        }
        Some(r) => remap[r.index],
        None => {
            let mut depth = vec![0usize; body_count];
            for j in joints {
                depth[j.child] = depth[j.parent] + 1;
            }
            (0..body_count).max_by_key(|&b| (depth[b], b)).unwrap_or(0)
        }
    }
}
