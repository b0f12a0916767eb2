//! Validation: the checks that need the whole resolved spec (the kinematic tree, coordinate
//! use, actuator numbering) and the physical ranges of values; builds the [`Mechanism`].
//!
//! Bodies are reindexed so that the fixed body is 0 (the others keep spec order) and joints
//! are ordered parent before child (spec order where the tree allows).

use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap};

use crate::diagnostic::{Diags, Source, Span};
use crate::mechanism::{
    Actuator, Attachment, Body, Coordinate, CrankLink, Drive, Driven, Dyad, Joint, JointKind, Limb,
    LimbLink, Mechanism, NamedPoint, RigidInertia, Role, SpecLocations, Transmission,
};
use crate::resolve::{
    DActuator, DDyad, DJointKind, DLimbKind, DLink, DTransmission, Draft, Num, Vec3,
};

/// Rust keywords (strict, reserved and edition-dependent), which cannot name a module.
const KEYWORDS: &[&str] = &[
    "as", "async", "await", "break", "const", "continue", "crate", "dyn", "else", "enum", "extern",
    "false", "fn", "for", "gen", "if", "impl", "in", "let", "loop", "match", "mod", "move", "mut",
    "pub", "ref", "return", "self", "static", "struct", "super", "trait", "true", "try", "type",
    "unsafe", "use", "where", "while", "abstract", "become", "box", "do", "final", "macro",
    "override", "priv", "typeof", "unsized", "virtual", "yield",
];

/// Whether `name` is a snake_case Rust identifier usable as a module name.
pub(crate) fn is_snake_case_identifier(name: &str) -> bool {
    let mut chars = name.chars();
    let first_ok = matches!(chars.next(), Some(c) if c.is_ascii_lowercase() || c == '_');
    first_ok
        && name
            .chars()
            .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
        && name.chars().any(|c| c != '_')
        && !KEYWORDS.contains(&name)
}

struct Validator<'s, 't> {
    source: &'s Source<'t>,
    diags: Diags,
}

impl Validator<'_, '_> {
    fn line(&self, span: &Span) -> usize {
        self.source.line(span.start)
    }

    /// Reports `what` unless `ok`.
    fn require(&mut self, ok: bool, num: &Num, message: String, hint: &str) -> bool {
        if !ok {
            self.diags.error_hint(num.span.clone(), message, hint);
        }
        ok
    }

    fn positive(&mut self, what: &str, num: &Num) -> bool {
        self.require(
            num.v > 0.0,
            num,
            format!("{what} must be positive, found {}", num.v),
            "give a value greater than 0",
        )
    }

    fn non_negative(&mut self, what: &str, num: &Num) -> bool {
        self.require(
            num.v >= 0.0,
            num,
            format!("{what} must not be negative, found {}", num.v),
            "give a value of 0 or more",
        )
    }

    /// A unit vector along `axis`, or an error for a zero-length one.
    fn unit(&mut self, axis: &Vec3) -> Option<[f64; 3]> {
        let [x, y, z] = axis.v;
        let norm = (x * x + y * y + z * z).sqrt();
        if norm.is_nan() || norm <= 1e-12 || !norm.is_finite() {
            self.diags.error_hint(
                axis.span.clone(),
                "axis has zero length",
                "give a direction, e.g. `[0, 0, 1]`; it is normalised",
            );
            return None;
        }
        Some([x / norm, y / norm, z / norm])
    }

    fn inertia(&mut self, body: &str, tensor: &[[f64; 3]; 3], span: &Span) -> bool {
        let t = tensor;
        let scale = t
            .iter()
            .flatten()
            .fold(0.0f64, |m, v| m.max(v.abs()))
            .max(1e-300);
        let tol = |order: i32| 1e-12 * scale.powi(order).max(1.0);
        let minors1 = [t[0][0], t[1][1], t[2][2]];
        let minors2 = [
            t[0][0] * t[1][1] - t[0][1] * t[0][1],
            t[0][0] * t[2][2] - t[0][2] * t[0][2],
            t[1][1] * t[2][2] - t[1][2] * t[1][2],
        ];
        let det = t[0][0] * (t[1][1] * t[2][2] - t[1][2] * t[2][1])
            - t[0][1] * (t[1][0] * t[2][2] - t[1][2] * t[2][0])
            + t[0][2] * (t[1][0] * t[2][1] - t[1][1] * t[2][0]);
        if minors1.iter().any(|&m| m < -tol(1))
            || minors2.iter().any(|&m| m < -tol(2))
            || det < -tol(3)
        {
            self.diags.error_hint(
                span.clone(),
                format!("inertia of body `{body}` is not positive semidefinite"),
                "moments must be ≥ 0 and the products of inertia small enough that every \
                 principal minor is ≥ 0",
            );
            return false;
        }
        let [xx, yy, zz] = minors1;
        let slack = 1e-9 * (xx + yy + zz) + 1e-15;
        for (a, b, c, names) in [
            (xx, yy, zz, ("Ixx", "Iyy", "Izz")),
            (xx, zz, yy, ("Ixx", "Izz", "Iyy")),
            (yy, zz, xx, ("Iyy", "Izz", "Ixx")),
        ] {
            if a + b < c - slack {
                self.diags.error_hint(
                    span.clone(),
                    format!(
                        "inertia of body `{body}` violates the triangle inequality: \
                         {} + {} = {} < {} = {c}",
                        names.0,
                        names.1,
                        a + b,
                        names.2
                    ),
                    "no rigid body has these moments: each must be at most the sum of the other two",
                );
                return false;
            }
        }
        true
    }

    fn link(&mut self, limb: &str, which: &str, l: &DLink) -> Option<LimbLink> {
        let ok = self.non_negative(&format!("{which} link mass of limb `{limb}`"), &l.mass)
            & self.non_negative(
                &format!("{which} link inertia_perpendicular of limb `{limb}`"),
                &l.inertia,
            );
        ok.then_some(LimbLink {
            mass: l.mass.v,
            com_distance: l.com.v,
            inertia_perpendicular: l.inertia.v,
        })
    }
}

/// An error at the first of `spans` past `limit`, if there is one, saying how many there
/// are and why (`why`) there may be no more.
fn check_count<'a>(
    v: &mut Validator,
    what: &str,
    spans: impl ExactSizeIterator<Item = &'a Span>,
    limit: usize,
    why: &str,
) {
    let count = spans.len();
    if let Some(first_extra) = spans.into_iter().nth(limit) {
        v.diags.error_hint(
            first_extra.clone(),
            format!(
                "{count} {what}: parakin supports at most {limit}, and this is number {}",
                limit + 1
            ),
            why,
        );
    }
}

/// Validates a draft and builds the mechanism; `Err` with every problem found.
pub(crate) fn validate(d: Draft, source: &Source) -> Result<Mechanism, Diags> {
    let mut v = Validator {
        source,
        diags: Diags::default(),
    };
    let mechanism = build(&mut v, d);
    match mechanism {
        Some(m) if v.diags.is_empty() => Ok(m),
        _ => {
            if v.diags.is_empty() {
                // Every failure reports before it returns `None`; keep it visible should
                // one ever not.
                v.diags.error(
                    0..0,
                    "internal error: validation failed without a diagnostic",
                );
            }
            Err(v.diags)
        }
    }
}

// The indices are into the draft's lists, as resolution produced them: a reference's
// `index` is the position of the named item in its own list (bodies, joints, coordinates,
// points), and the per-body and per-joint vectors here have those lists' lengths. An
// invariant of resolution, whatever the spec says (the seeded mutations of
// tests/robustness.rs and the fuzzer exercise it).
#[allow(clippy::indexing_slicing)]
fn build(v: &mut Validator, d: Draft) -> Option<Mechanism> {
    if !is_snake_case_identifier(&d.name.name) {
        v.diags.error_hint(
            d.name.span.clone(),
            format!(
                "mechanism name `{}` is not a snake_case Rust identifier",
                d.name.name
            ),
            "it names a generated module: use lowercase ASCII letters, digits and `_`, \
             e.g. `three_platform`",
        );
    }

    // Sizes: past these the kernels could be derived but not controlled (see
    // [`crate::MAX_ACTUATORS`]); each first item past a limit is located.
    check_count(
        v,
        "coordinates",
        d.coordinates.iter().map(|c| &c.name.span),
        crate::MAX_COORDINATES,
        "the controllers' solves hold at most this many degrees of freedom",
    );
    check_count(
        v,
        "actuators",
        d.actuators.iter().map(|a| &a.number.1),
        crate::MAX_ACTUATORS,
        "the redundant force distribution solves in stack scratch of this many rows",
    );
    check_count(
        v,
        "limbs",
        d.limbs.iter().map(|l| &l.name.span),
        crate::MAX_LIMBS,
        "every limb adds a constraint to the derivation; split the spec or merge passive limbs",
    );

    if d.coordinates.is_empty() {
        v.diags.error_hint(
            d.whole.clone(),
            "the mechanism has no coordinates: nothing can move",
            "add a `[[coordinate]]` for each degree of freedom, and the joints that use them",
        );
    }
    // Coordinates.
    let mut coordinates = Vec::new();
    for c in &d.coordinates {
        let (range, span) = match &c.range {
            Some((r, span)) => ([r[0].v, r[1].v], span.clone()),
            None => ([c.home.v - 0.2, c.home.v + 0.2], c.home.span.clone()),
        };
        if range[0] >= range[1] {
            v.diags.error_hint(
                span,
                format!(
                    "range of coordinate `{}` is empty: min {} is not below max {}",
                    c.name.name, range[0], range[1]
                ),
                "write `range = [min, max]` with min < max",
            );
        } else if c.home.v < range[0] || c.home.v > range[1] {
            v.diags.error_hint(
                c.home.span.clone(),
                format!(
                    "home {} of coordinate `{}` is outside its range [{}, {}]",
                    c.home.v, c.name.name, range[0], range[1]
                ),
                "the home configuration must lie within the range",
            );
        }
        coordinates.push(Coordinate {
            name: c.name.name.clone(),
            home: c.home.v,
            range,
        });
    }

    // Bodies: exactly one fixed; it becomes index 0.
    let fixed: Vec<usize> = (0..d.bodies.len())
        .filter(|&i| d.bodies[i].fixed.is_some())
        .collect();
    let base = match fixed.as_slice() {
        [] => {
            let span = d
                .bodies
                .first()
                .map_or(d.whole.clone(), |b| b.name.span.clone());
            v.diags.error_hint(
                span,
                "no fixed body",
                "mark the base body with `fixed = true`",
            );
            None
        }
        [first, rest @ ..] => {
            for &other in rest {
                let first_body = &d.bodies[*first];
                let line = v.line(&first_body.name.span);
                let span = d.bodies[other].fixed.clone().unwrap_or_default();
                v.diags.error_hint(
                    span,
                    format!(
                        "body `{}` is fixed, but `{}` is fixed already",
                        d.bodies[other].name.name, first_body.name.name
                    ),
                    format!(
                        "exactly one body is fixed; `{}` is at line {line}",
                        first_body.name.name
                    ),
                );
            }
            Some(*first)
        }
    };
    let base_spec = base.unwrap_or(0);
    // Spec index -> mechanism index.
    let mut remap = vec![0usize; d.bodies.len()];
    let mut order = Vec::with_capacity(d.bodies.len());
    if base.is_some() {
        order.push(base_spec);
    }
    order.extend((0..d.bodies.len()).filter(|&i| Some(i) != base));
    for (new, &old) in order.iter().enumerate() {
        remap[old] = new;
    }
    let mut bodies = Vec::with_capacity(order.len());
    for &i in &order {
        let b = &d.bodies[i];
        let inertia = match &b.inertia {
            None => None,
            Some(inertia) => {
                // A body may be massless (a carriage composing a planar joint): whether the
                // mechanism still has inertia in every coordinate is the code generator's
                // check of M(q) at home.
                v.non_negative(&format!("mass of body `{}`", b.name.name), &inertia.mass);
                v.inertia(&b.name.name, &inertia.tensor, &inertia.tensor_span);
                Some(RigidInertia {
                    mass: inertia.mass.v,
                    com: inertia.com,
                    inertia_com: inertia.tensor,
                })
            }
        };
        bodies.push(Body {
            name: b.name.name.clone(),
            inertia,
        });
    }

    // Joints: kinds, coordinate use, one parent joint per moving body.
    let mut kinds: Vec<Option<JointKind>> = Vec::with_capacity(d.joints.len());
    let mut used_by: Vec<Option<(usize, Span)>> = vec![None; d.coordinates.len()];
    let mut parent_joint: Vec<Option<usize>> = vec![None; d.bodies.len()];
    let mut tree_ok = true;
    for (ji, j) in d.joints.iter().enumerate() {
        let kind = match &j.kind {
            DJointKind::Revolute { axis, coordinate } => {
                v.unit(axis).map(|axis| JointKind::Revolute {
                    axis,
                    coordinate: coordinate.index,
                })
            }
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
                                format!(
                                    "the axes of universal joint `{}` are parallel",
                                    j.name.name
                                ),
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
        };
        kinds.push(kind);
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
        let (parent, child) = (j.parent.index, j.child.index);
        if Some(child) == base {
            tree_ok = false;
            v.diags.error_hint(
                j.child.span.clone(),
                format!(
                    "joint `{}` has the fixed body `{}` as its child",
                    j.name.name, d.bodies[child].name.name
                ),
                "the fixed body is the root of the tree: make it the parent",
            );
        } else if parent == child {
            tree_ok = false;
            v.diags.error(
                j.child.span.clone(),
                format!(
                    "joint `{}` connects body `{}` to itself",
                    j.name.name, d.bodies[child].name.name
                ),
            );
        } else if let Some(other) = parent_joint[child] {
            tree_ok = false;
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
        } else {
            parent_joint[child] = Some(ji);
        }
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
    let mut joint_order = Vec::with_capacity(d.joints.len());
    if let (Some(base), true) = (base, tree_ok) {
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
            // Walk up the parent joints until a reported, reached or repeated body.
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
    }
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

    // Limbs: length limbs and dyads, each in spec order; `limb_index[i]` is what the
    // spec's limb i became.
    let mut limbs = Vec::with_capacity(d.limbs.len());
    let mut dyads = Vec::new();
    let mut limb_index: Vec<Driven> = Vec::with_capacity(d.limbs.len());
    for l in &d.limbs {
        if l.from.0.body == l.to.0.body {
            v.diags.error_hint(
                l.to.1.clone(),
                format!(
                    "limb `{}` has both ends on body `{}`",
                    l.name.name, d.bodies[l.to.0.body].name.name
                ),
                "a limb connects two different bodies",
            );
        }
        let from = Attachment {
            body: remap[l.from.0.body],
            point: l.from.0.at,
        };
        let to = Attachment {
            body: remap[l.to.0.body],
            point: l.to.0.at,
        };
        match &l.kind {
            DLimbKind::Length {
                end_joints,
                lower,
                upper,
            } => {
                limb_index.push(Driven::Limb(limbs.len()));
                let lower = v.link(&l.name.name, "lower", lower);
                let upper = v.link(&l.name.name, "upper", upper);
                if let (Some(lower_link), Some(upper_link)) = (lower, upper) {
                    limbs.push(Limb {
                        name: l.name.name.clone(),
                        from,
                        to,
                        end_joints: *end_joints,
                        lower_link,
                        upper_link,
                    });
                }
            }
            DLimbKind::Dyad(dy) => {
                limb_index.push(Driven::Dyad(dyads.len()));
                if from.body != 0 {
                    v.diags.error_hint(
                        l.from.1.clone(),
                        format!(
                            "the driven joint of dyad `{}` is on the moving body `{}`",
                            l.name.name, d.bodies[l.from.0.body].name.name
                        ),
                        "a dyad's `from` point is on the fixed body: its motor is on the base",
                    );
                }
                if let Some(dyad) = dyad(v, &l.name.name, from, to, dy) {
                    dyads.push(dyad);
                }
            }
        }
    }
    // Each dyad's home: P at home within reach and away from the fold.
    if v.diags.is_empty() {
        let home: Vec<f64> = coordinates.iter().map(|c| c.home).collect();
        let dyad_specs = d
            .limbs
            .iter()
            .filter(|l| matches!(l.kind, DLimbKind::Dyad(_)));
        for (dy, l) in dyads.iter().zip(dyad_specs) {
            let p = home_point(&joints, &home, dy.to);
            let margin = dy.margin(p);
            let dist = (0..3)
                .map(|i| (p[i] - dy.from.point[i]).powi(2))
                .sum::<f64>()
                .sqrt();
            let (a, b) = (dy.proximal, dy.distal);
            if margin < 0.0 {
                v.diags.error_hint(
                    l.name.span.clone(),
                    format!(
                        "at home, dyad `{}` cannot reach its far point: |P − B| = {dist:.6} m, \
                         its reach is [{:.6}, {:.6}] m (|a − b|, a + b) and the circle of the \
                         crank tip misses the sphere of radius b = {b} about P",
                        l.name.name,
                        (a - b).abs(),
                        a + b
                    ),
                    "change `proximal`, `distal`, the points or the home coordinates",
                );
            } else if margin < Dyad::FOLD_MARGIN {
                v.diags.error_hint(
                    l.name.span.clone(),
                    format!(
                        "at home, dyad `{}` is at its own singularity: the crank and the distal \
                         link are aligned (in one plane with the axis), θ(q) has no derivative",
                        l.name.name
                    ),
                    "choose a home where the crank and the distal link make an angle",
                );
            }
        }
    }

    // Drives.
    let mut drives = Vec::with_capacity(d.drives.len());
    for dr in &d.drives {
        let n = &dr.name.name;
        let transmission = match &dr.transmission {
            DTransmission::BallScrew { lead } => {
                v.positive(&format!("lead of drive `{n}`"), lead);
                Transmission::BallScrew { lead: lead.v }
            }
            DTransmission::Gear { ratio } => {
                v.positive(&format!("ratio of drive `{n}`"), ratio);
                Transmission::Gear { ratio: ratio.v }
            }
        };
        let e = &dr.efficiency;
        v.require(
            e.v > 0.0 && e.v <= 1.0,
            e,
            format!("efficiency of drive `{n}` must be in (0, 1], found {}", e.v),
            "an efficiency is a fraction: 0.9 for 90 %",
        );
        // The motor's equation of motion divides by it (the runtime's drive model refuses 0).
        v.positive(&format!("rotor_inertia of drive `{n}`"), &dr.rotor_inertia);
        v.non_negative(
            &format!("viscous_damping of drive `{n}`"),
            &dr.viscous_damping,
        );
        v.non_negative(
            &format!("coulomb_friction of drive `{n}`"),
            &dr.coulomb_friction,
        );
        v.positive(&format!("stiffness of drive `{n}`"), &dr.stiffness);
        v.non_negative(&format!("damping of drive `{n}`"), &dr.damping);
        drives.push(Drive {
            transmission,
            efficiency: e.v,
            rotor_inertia: dr.rotor_inertia.v,
            viscous_damping: dr.viscous_damping.v,
            coulomb_friction: dr.coulomb_friction.v,
            stiffness: dr.stiffness.v,
            damping: dr.damping.v,
        });
    }

    // Actuators: numbered 1..=n, at least one per degree of freedom.
    let n = d.actuators.len();
    let mut first_with: HashMap<i64, Span> = HashMap::new();
    for a in &d.actuators {
        let (number, span) = &a.number;
        if *number < 1 {
            v.diags.error_hint(
                span.clone(),
                format!("actuator number {number} is not positive"),
                "actuators are numbered 1, 2, 3, ...",
            );
        } else if let Some(first) = first_with.get(number) {
            let line = v.line(first);
            v.diags.error_hint(
                span.clone(),
                format!("duplicate actuator number {number}"),
                format!("the first actuator #{number} is at line {line}"),
            );
        } else {
            first_with.insert(*number, span.clone());
        }
    }
    let missing: Vec<i64> = (1..=n as i64)
        .filter(|k| !first_with.contains_key(k))
        .collect();
    if let Some(&first_missing) = missing.first() {
        for a in &d.actuators {
            let (number, span) = &a.number;
            if *number > n as i64 {
                v.diags.error_hint(
                    span.clone(),
                    format!("actuator number {number} leaves a gap: {first_missing} is missing"),
                    format!("with {n} actuators the numbers are 1 to {n}, each once"),
                );
            }
        }
    }
    for a in &d.actuators {
        v.positive(&format!("limit of actuator #{}", a.number.0), &a.limit);
        // Both ends are finite (resolution rejects anything else), so `>=` is exact.
        if let Some(([lo, hi], span)) = &a.stroke
            && lo.v >= hi.v
        {
            v.diags.error_hint(
                span.clone(),
                format!(
                    "stroke of actuator #{} is empty: min {} is not below max {}",
                    a.number.0, lo.v, hi.v
                ),
                "write `stroke = [min, max]` with min < max (m for a limb's length, \
                 m or rad for a coordinate)",
            );
        }
    }
    let dof = coordinates.len();
    if n < dof {
        let span = d
            .actuators
            .last()
            .map_or(d.whole.clone(), |a| a.number.1.clone());
        v.diags.error_hint(
            span,
            format!("actuator count {n} is below the {dof} degrees of freedom"),
            "a mechanism needs at least one actuator per coordinate",
        );
    }
    let mut actuators: Vec<Actuator> = d
        .actuators
        .iter()
        .map(|a| Actuator {
            number: u32::try_from(a.number.0).unwrap_or(0),
            name: a.name.name.clone(),
            driven: match a.driven {
                Driven::Limb(i) | Driven::Dyad(i) => limb_index.get(i).copied().unwrap_or(a.driven),
                Driven::Coordinate(c) => Driven::Coordinate(c),
            },
            role: a.role,
            limit: a.limit.v,
            drive: a.drive.and_then(|i| drives.get(i).copied()),
            stroke: a.stroke.as_ref().map(|([lo, hi], _)| [lo.v, hi.v]),
        })
        .collect();
    actuators.sort_by_key(|a| a.number);
    // The position actuators' rows form J_nr, which the controllers invert: exactly one
    // position actuator per degree of freedom.
    let position: Vec<&DActuator> = d
        .actuators
        .iter()
        .filter(|a| a.role == Role::Position)
        .collect();
    if n >= dof && position.len() != dof {
        let (span, message) = match position.get(dof) {
            Some(extra) => (
                extra.role_span.clone(),
                format!(
                    "{} position actuators for {dof} degrees of freedom: actuator #{} is one \
                     too many",
                    position.len(),
                    extra.number.0
                ),
            ),
            None => (
                position
                    .last()
                    .copied()
                    .or(d.actuators.last())
                    .map_or(d.whole.clone(), |a| a.role_span.clone()),
                format!(
                    "{} position actuator{} for {dof} degrees of freedom",
                    position.len(),
                    if position.len() == 1 { "" } else { "s" }
                ),
            ),
        };
        v.diags.error_hint(
            span,
            message,
            format!(
                "exactly {dof} actuators (one per coordinate) have `role = \"position\"`; \
                 the others are redundant and have `role = \"force\"`"
            ),
        );
    }

    // The end effector: named, or the deepest body of the tree (the last of equals).
    let end_effector = match &d.end_effector {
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
            let mut depth = vec![0usize; bodies.len()];
            for j in &joints {
                depth[j.child] = depth[j.parent] + 1;
            }
            (0..bodies.len())
                .max_by_key(|&b| (depth[b], b))
                .unwrap_or(0)
        }
    };
    let locations = SpecLocations {
        file: v.source.name.clone(),
        text: std::sync::Arc::from(v.source.text),
        coordinates: d.coordinates.iter().map(|c| c.name.span.clone()).collect(),
        bodies: order
            .iter()
            .map(|&i| d.bodies[i].name.span.clone())
            .collect(),
        actuators: {
            let mut spans: Vec<(i64, Span)> =
                d.actuators.iter().map(|a| a.number.clone()).collect();
            spans.sort_by_key(|(number, _)| *number);
            spans.into_iter().map(|(_, span)| span).collect()
        },
        whole: d.name.span.clone(),
    };
    Some(Mechanism {
        name: d.name.name,
        description: d.description,
        parameters: d.parameters,
        coordinates,
        bodies,
        joints,
        limbs,
        dyads,
        actuators,
        points: d
            .points
            .iter()
            .filter_map(|(name, p)| {
                Some(NamedPoint {
                    name: name.clone(),
                    at: Attachment {
                        body: *remap.get(p.body)?,
                        point: p.at,
                    },
                })
            })
            .collect(),
        gravity: d.gravity,
        end_effector,
        locations,
    })
}

/// A dyad from its resolved fields: unit axis and zero direction (perpendicular), positive
/// lengths, non-negative masses and inertias; `None` after an error.
fn dyad(
    v: &mut Validator,
    name: &str,
    from: Attachment,
    to: Attachment,
    dy: &DDyad,
) -> Option<Dyad> {
    let axis = v.unit(&dy.axis);
    let zero = v.unit(&dy.zero);
    let mut ok = v.positive(&format!("proximal length of dyad `{name}`"), &dy.proximal)
        & v.positive(&format!("distal length of dyad `{name}`"), &dy.distal);
    ok &= v.non_negative(
        &format!("proximal link mass of dyad `{name}`"),
        &dy.crank.mass,
    ) & v.non_negative(
        &format!("proximal link inertia of dyad `{name}`"),
        &dy.crank.inertia,
    );
    let distal_link = v.link(name, "distal", &dy.distal_link);
    let (axis, zero) = (axis?, zero?);
    let cos = axis.iter().zip(&zero).map(|(a, z)| a * z).sum::<f64>();
    if cos.abs() > 1e-9 {
        v.diags.error_hint(
            dy.zero.span.clone(),
            format!(
                "`zero` of dyad `{name}` is not perpendicular to its `axis`: the angle between \
                 them is {:.6}°",
                cos.clamp(-1.0, 1.0).acos().to_degrees()
            ),
            "`zero` is the crank's direction at θ = 0, in the plane the crank turns in",
        );
        ok = false;
    }
    let distal_link = distal_link?;
    ok.then(|| Dyad {
        name: name.to_string(),
        from,
        to,
        axis,
        zero,
        proximal: dy.proximal.v,
        distal: dy.distal.v,
        branch: dy.branch,
        joints: dy.joints.0,
        proximal_link: CrankLink {
            mass: dy.crank.mass.v,
            com_distance: dy.crank.com.v,
            inertia: dy.crank.inertia.v,
        },
        distal_link,
    })
}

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
fn home_point(joints: &[Joint], q: &[f64], at: Attachment) -> [f64; 3] {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn snake_case() {
        assert!(is_snake_case_identifier("three_platform"));
        assert!(is_snake_case_identifier("robot2"));
        assert!(!is_snake_case_identifier("ThreePlatform"));
        assert!(!is_snake_case_identifier("2robot"));
        assert!(!is_snake_case_identifier("three-platform"));
        assert!(!is_snake_case_identifier("mod"));
        assert!(!is_snake_case_identifier("_"));
        assert!(!is_snake_case_identifier(""));
    }
}
