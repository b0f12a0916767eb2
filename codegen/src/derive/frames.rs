//! The tree as a chain of elementary frames, for the recursive dynamics of the rigid bodies.
//!
//! Every joint `Trans(parent_point) · Motion(q) · Trans(−child_point)` becomes a sequence of
//! frames, each related to its parent by one elementary step: a rotation by qₖ about a
//! constant unit axis e (same origin; x_parent = Rot(e, qₖ)·x_child), or a translation
//! (same axes; the child origin at the offset r = r₀ + Σ qₖ·eₖ of the parent, consecutive
//! constant and prismatic translations merged). Body frames are frames of the chain.
//! Vectors of a frame are expressed in its own axes, so every transform between
//! neighbouring frames is an elementary rotation (a few products for a coordinate axis) or a
//! shift — the reason the recursive passes below are cheap.
//!
//! * [`Frames::forward`]: angular velocity ω, origin velocity v, angular acceleration α and
//!   origin acceleration a of every frame, from the base's (ω, v, α) = 0 and a given base
//!   acceleration (−g for gravity):
//!   rotation: ω = Rᵀω_p + e·q̇, v = Rᵀv_p, α = Rᵀα_p + (Rᵀω_p) × e·q̇ + e·q̈, a = Rᵀa_p;
//!   translation: δ = ω × r + ṙ, v = v_p + δ, a = a_p + α × r + ω × (δ + ṙ) + r̈.
//! * [`Frames::backward`]: the generalised forces of wrenches (n about the frame origin, f)
//!   given per frame: rotation: τₖ = e·n, (n, f)_p += (R·n, R·f); translation: τₖ = eₖ·f,
//!   (n, f)_p += (n + r × f, f).
//! * [`Frames::composite_mass_matrix`]: the composite-rigid-body algorithm: inertias
//!   (m, h, J) (mass, first moment and rotational inertia about the frame origin) summed
//!   leaves first — rotation: h_p = R·h, J_p = R·J·Rᵀ; translation: h_p = h + m·r,
//!   J_p = J + (r·(h + h_p))·1 − r·h_pᵀ − h·rᵀ — and M_ij = s_i·(I^c_j·s_j), the force
//!   I^c_j·s_j (rotation: (J·e, e × h); prismatic: (h × e, m·e)) carried from frame j to
//!   every frame above it like a wrench.

use crate::symbolic::linalg::{
    Mat3, Vec3, mat3_transpose_vec, mat3_vec, rotation_about_axis, vec3_add, vec3_const,
    vec3_cross, vec3_scale, vec3_sub,
};
use crate::symbolic::{Graph, Id};
use parakin_model::{ElementaryMotion, Mechanism};

/// One elementary step from a frame to its child.
#[derive(Debug, Clone)]
pub enum Step {
    /// The child's axes are the parent's rotated by qₖ about `axis` (the same unit vector in
    /// both frames); same origin. `rotation` is Rot(axis, qₖ), child → parent.
    Rotation {
        /// Unit axis.
        axis: [f64; 3],
        /// Its coordinate k.
        coordinate: usize,
        /// Rot(axis, qₖ).
        rotation: Mat3,
    },
    /// Same axes; the child's origin at `offset` in the parent. `prismatic` lists the
    /// coordinates k with their unit axes eₖ: offset = r₀ + Σ qₖ·eₖ.
    Translation {
        /// r
        offset: Vec3,
        /// (k, eₖ)
        prismatic: Vec<(usize, [f64; 3])>,
    },
}

/// A frame of the chain.
#[derive(Debug, Clone)]
pub struct Frame {
    /// Index of the parent frame (frame 0, the base, has none and an unused step).
    pub parent: usize,
    /// The step from the parent.
    pub step: Step,
}

/// Motion of a frame, in its own axes.
#[derive(Debug, Clone, Copy)]
pub struct FrameMotion {
    /// ω
    pub angular_velocity: Vec3,
    /// Velocity of the origin.
    pub velocity: Vec3,
    /// α = ω̇
    pub angular_acceleration: Vec3,
    /// Acceleration of the origin.
    pub acceleration: Vec3,
}

/// A wrench in a frame's axes: moment about its origin and force.
#[derive(Debug, Clone, Copy)]
pub struct Wrench {
    /// n
    pub moment: Vec3,
    /// f
    pub force: Vec3,
}

impl Wrench {
    /// The zero wrench.
    pub fn zero(g: &mut Graph) -> Self {
        let z = g.zero();
        Self {
            moment: [z; 3],
            force: [z; 3],
        }
    }

    /// a + b
    pub fn add(g: &mut Graph, a: &Self, b: &Self) -> Self {
        Self {
            moment: vec3_add(g, a.moment, b.moment),
            force: vec3_add(g, a.force, b.force),
        }
    }
}

/// Mass, first moment and rotational inertia about a frame's origin, in its axes.
#[derive(Debug, Clone, Copy)]
pub struct Inertia {
    /// m
    pub mass: Id,
    /// h = m·c
    pub first_moment: Vec3,
    /// J (symmetric)
    pub inertia: Mat3,
}

impl Inertia {
    /// The zero inertia.
    pub fn zero(g: &mut Graph) -> Self {
        let z = g.zero();
        Self {
            mass: z,
            first_moment: [z; 3],
            inertia: [[z; 3]; 3],
        }
    }

    /// a + b (upper triangle computed, mirrored).
    pub fn add(g: &mut Graph, a: &Self, b: &Self) -> Self {
        let mut inertia = a.inertia;
        for i in 0..3 {
            for j in i..3 {
                let v = g.add(a.inertia[i][j], b.inertia[i][j]);
                inertia[i][j] = v;
                inertia[j][i] = v;
            }
        }
        Self {
            mass: g.add(a.mass, b.mass),
            first_moment: vec3_add(g, a.first_moment, b.first_moment),
            inertia,
        }
    }

    /// A point mass λ at the constant point x: (λ, λ·x, λ·(|x|²·1 − x·xᵀ)).
    pub fn point(g: &mut Graph, lambda: Id, x: [f64; 3]) -> Self {
        let mut inertia = [[g.zero(); 3]; 3];
        for i in 0..3 {
            for j in i..3 {
                let geometric = if i == j {
                    let (a, b) = ((i + 1) % 3, (i + 2) % 3);
                    x[a] * x[a] + x[b] * x[b]
                } else {
                    -x[i] * x[j]
                };
                let v = g.scale(geometric, lambda);
                inertia[i][j] = v;
                inertia[j][i] = v;
            }
        }
        let first_moment = x.map(|xi| g.scale(xi, lambda));
        Self {
            mass: lambda,
            first_moment,
            inertia,
        }
    }

    /// The wrench the body needs at the motion `m` of its frame:
    /// f = m·a + α × h + ω × (ω × h), n = J·α + ω × (J·ω) + h × a.
    pub fn newton_euler(&self, g: &mut Graph, m: &FrameMotion) -> Wrench {
        let (w, al, a) = (m.angular_velocity, m.angular_acceleration, m.acceleration);
        let h = self.first_moment;
        let ma = vec3_scale(g, self.mass, a);
        let ah = vec3_cross(g, al, h);
        let wh = vec3_cross(g, w, h);
        let wwh = vec3_cross(g, w, wh);
        let f = vec3_add(g, ma, ah);
        let force = vec3_add(g, f, wwh);
        let ja = mat3_vec(g, &self.inertia, al);
        let jw = mat3_vec(g, &self.inertia, w);
        let wjw = vec3_cross(g, w, jw);
        let ha = vec3_cross(g, h, a);
        let n = vec3_add(g, ja, wjw);
        let moment = vec3_add(g, n, ha);
        Wrench { moment, force }
    }
}

/// The frame chain of a mechanism.
#[derive(Debug, Clone)]
pub struct Frames {
    /// Frames in tree order (a parent before its children); frame 0 is the base.
    pub frames: Vec<Frame>,
    /// The frame of each body.
    pub body_frame: Vec<usize>,
}

fn push_translation(
    g: &mut Graph,
    frames: &mut Vec<Frame>,
    current: &mut usize,
    offset: Vec3,
    prismatic: Vec<(usize, [f64; 3])>,
) {
    let constant_zero = offset.iter().all(|&x| g.constant_value(x) == Some(0.0));
    if constant_zero && prismatic.is_empty() {
        return;
    }
    frames.push(Frame {
        parent: *current,
        step: Step::Translation { offset, prismatic },
    });
    *current = frames.len() - 1;
}

impl Frames {
    /// The chain of `m` with the coordinates `q`.
    pub fn new(g: &mut Graph, m: &Mechanism, q: &[Id]) -> Self {
        let zero = g.zero();
        let mut frames = vec![Frame {
            parent: 0,
            step: Step::Translation {
                offset: [zero; 3],
                prismatic: Vec::new(),
            },
        }];
        let mut body_frame = vec![0; m.bodies.len()];
        for joint in &m.joints {
            let mut current = body_frame[joint.parent];
            let mut offset = vec3_const(g, joint.parent_point);
            let mut prismatic = Vec::new();
            for ElementaryMotion {
                rotation: rotate,
                axis,
                coordinate: k,
            } in joint.kind.motions()
            {
                if rotate {
                    let pending = std::mem::take(&mut prismatic);
                    push_translation(g, &mut frames, &mut current, offset, pending);
                    offset = [zero; 3];
                    let rotation = rotation_about_axis(g, axis, q[k]);
                    frames.push(Frame {
                        parent: current,
                        step: Step::Rotation {
                            axis,
                            coordinate: k,
                            rotation,
                        },
                    });
                    current = frames.len() - 1;
                } else {
                    let a = vec3_const(g, axis);
                    let shift = vec3_scale(g, q[k], a);
                    offset = vec3_add(g, offset, shift);
                    prismatic.push((k, axis));
                }
            }
            let back = vec3_const(g, joint.child_point.map(|x| -x));
            offset = vec3_add(g, offset, back);
            push_translation(g, &mut frames, &mut current, offset, prismatic);
            body_frame[joint.child] = current;
        }
        Self { frames, body_frame }
    }

    /// The nearest frame at or above `frame` reached from it by constant translations only,
    /// and the constant point `point` of `frame` in its axes (same axes, shifted by the
    /// offsets). Loads and motions at a constant point are cheapest there.
    pub fn anchor(&self, g: &Graph, mut frame: usize, mut point: [f64; 3]) -> (usize, [f64; 3]) {
        while frame != 0 {
            let Step::Translation { offset, prismatic } = &self.frames[frame].step else {
                break;
            };
            let r = offset.map(|x| g.constant_value(x));
            let [Some(x), Some(y), Some(z)] = r else {
                break;
            };
            let r = [x, y, z];
            if !prismatic.is_empty() {
                break;
            }
            point = std::array::from_fn(|i| point[i] + r[i]);
            frame = self.frames[frame].parent;
        }
        (frame, point)
    }

    /// The frames from the base (exclusive) to `frame` (inclusive), outwards.
    fn path(&self, frame: usize) -> Vec<usize> {
        let mut path = Vec::new();
        let mut at = frame;
        while at != 0 {
            path.push(at);
            at = self.frames[at].parent;
        }
        path.reverse();
        path
    }

    /// A base-frame point (`point`) or free vector (`!point`) in the axes of `frame`,
    /// carried down the chain: rotation x ← Rᵀ·x, translation x ← x − r (points only).
    pub fn from_base(&self, g: &mut Graph, frame: usize, mut x: Vec3, point: bool) -> Vec3 {
        for f in self.path(frame) {
            match &self.frames[f].step {
                Step::Rotation { rotation, .. } => x = mat3_transpose_vec(g, rotation, x),
                Step::Translation { offset, .. } => {
                    if point {
                        x = vec3_sub(g, x, *offset);
                    }
                }
            }
        }
        x
    }

    /// The motion of every frame (see the module doc); `qdd` = None means q̈ = 0.
    pub fn forward(
        &self,
        g: &mut Graph,
        qd: &[Id],
        qdd: Option<&[Id]>,
        base_acceleration: Vec3,
    ) -> Vec<FrameMotion> {
        let zero = g.zero();
        let mut out = vec![
            FrameMotion {
                angular_velocity: [zero; 3],
                velocity: [zero; 3],
                angular_acceleration: [zero; 3],
                acceleration: base_acceleration,
            };
            self.frames.len()
        ];
        for (f, frame) in self.frames.iter().enumerate().skip(1) {
            let p = out[frame.parent];
            out[f] = match &frame.step {
                Step::Rotation {
                    axis,
                    coordinate,
                    rotation,
                } => {
                    let k = *coordinate;
                    let e = vec3_const(g, *axis);
                    let eq = vec3_scale(g, qd[k], e);
                    let wp = mat3_transpose_vec(g, rotation, p.angular_velocity);
                    let angular_velocity = vec3_add(g, wp, eq);
                    let velocity = mat3_transpose_vec(g, rotation, p.velocity);
                    let ap = mat3_transpose_vec(g, rotation, p.angular_acceleration);
                    let carried = vec3_cross(g, wp, eq);
                    let mut angular_acceleration = vec3_add(g, ap, carried);
                    if let Some(qdd) = qdd {
                        let eqq = vec3_scale(g, qdd[k], e);
                        angular_acceleration = vec3_add(g, angular_acceleration, eqq);
                    }
                    let acceleration = mat3_transpose_vec(g, rotation, p.acceleration);
                    FrameMotion {
                        angular_velocity,
                        velocity,
                        angular_acceleration,
                        acceleration,
                    }
                }
                Step::Translation { offset, prismatic } => {
                    let mut rate = [zero; 3];
                    let mut second = [zero; 3];
                    for &(k, axis) in prismatic {
                        let e = vec3_const(g, axis);
                        let t = vec3_scale(g, qd[k], e);
                        rate = vec3_add(g, rate, t);
                        if let Some(qdd) = qdd {
                            let t = vec3_scale(g, qdd[k], e);
                            second = vec3_add(g, second, t);
                        }
                    }
                    let w = p.angular_velocity;
                    let wr = vec3_cross(g, w, *offset);
                    let delta = vec3_add(g, wr, rate);
                    let velocity = vec3_add(g, p.velocity, delta);
                    let ar = vec3_cross(g, p.angular_acceleration, *offset);
                    let dr = vec3_add(g, delta, rate);
                    let wdr = vec3_cross(g, w, dr);
                    let a = vec3_add(g, p.acceleration, ar);
                    let a = vec3_add(g, a, wdr);
                    let acceleration = vec3_add(g, a, second);
                    FrameMotion {
                        angular_velocity: w,
                        velocity,
                        angular_acceleration: p.angular_acceleration,
                        acceleration,
                    }
                }
            };
        }
        out
    }

    /// The generalised forces of the wrenches `wrench` given per frame (see the module doc).
    pub fn backward(&self, g: &mut Graph, n: usize, mut wrench: Vec<Wrench>) -> Vec<Id> {
        let mut tau = vec![g.zero(); n];
        for f in (1..self.frames.len()).rev() {
            let frame = &self.frames[f];
            let w = wrench[f];
            let up = self.carry(g, frame, w, &mut |g, k, s| {
                tau[k] = Spatial6::dot(g, s, &w);
            });
            let p = frame.parent;
            if p != 0 {
                wrench[p] = Wrench::add(g, &wrench[p], &up);
            }
        }
        tau
    }

    /// Calls `visit(k, s_k)` for the coordinates of `frame`'s step (their motion axes in the
    /// frame's axes) and returns `w` carried to the parent frame.
    fn carry(
        &self,
        g: &mut Graph,
        frame: &Frame,
        w: Wrench,
        visit: &mut dyn FnMut(&mut Graph, usize, &Spatial6),
    ) -> Wrench {
        match &frame.step {
            Step::Rotation {
                axis,
                coordinate,
                rotation,
            } => {
                let s = Spatial6::rotation(*axis);
                visit(g, *coordinate, &s);
                Wrench {
                    moment: mat3_vec(g, rotation, w.moment),
                    force: mat3_vec(g, rotation, w.force),
                }
            }
            Step::Translation { offset, prismatic } => {
                for &(k, axis) in prismatic {
                    visit(g, k, &Spatial6::translation(axis));
                }
                let rf = vec3_cross(g, *offset, w.force);
                Wrench {
                    moment: vec3_add(g, w.moment, rf),
                    force: w.force,
                }
            }
        }
    }

    /// The composite-rigid-body mass matrix (lower triangle mirrored) of the inertias
    /// `inertia` given per frame (see the module doc).
    pub fn composite_mass_matrix(
        &self,
        g: &mut Graph,
        n: usize,
        mut inertia: Vec<Inertia>,
    ) -> Vec<Vec<Id>> {
        // Composites, leaves first.
        for f in (1..self.frames.len()).rev() {
            let frame = &self.frames[f];
            let c = inertia[f];
            let up = match &frame.step {
                Step::Rotation { rotation, .. } => {
                    let first_moment = mat3_vec(g, rotation, c.first_moment);
                    // R·J·Rᵀ, upper triangle.
                    let mut rj = [[g.zero(); 3]; 3];
                    for i in 0..3 {
                        for j in 0..3 {
                            let col = [c.inertia[0][j], c.inertia[1][j], c.inertia[2][j]];
                            rj[i][j] = g.dot(&rotation[i], &col);
                        }
                    }
                    let mut j = [[g.zero(); 3]; 3];
                    for a in 0..3 {
                        for b in a..3 {
                            let v = g.dot(&rj[a], &rotation[b]);
                            j[a][b] = v;
                            j[b][a] = v;
                        }
                    }
                    Inertia {
                        mass: c.mass,
                        first_moment,
                        inertia: j,
                    }
                }
                Step::Translation { offset, .. } => shift(g, &c, *offset),
            };
            let p = frame.parent;
            if p != 0 {
                inertia[p] = Inertia::add(g, &inertia[p], &up);
            }
        }
        let zero = g.zero();
        let mut lower: Vec<Vec<Option<Id>>> = vec![vec![None; n]; n];
        for f in 1..self.frames.len() {
            let frame = &self.frames[f];
            let c = inertia[f];
            let mut columns: Vec<(usize, Wrench)> = Vec::new();
            match &frame.step {
                Step::Rotation {
                    axis, coordinate, ..
                } => {
                    let e = vec3_const(g, *axis);
                    let moment = mat3_vec(g, &c.inertia, e);
                    let force = vec3_cross(g, e, c.first_moment);
                    columns.push((*coordinate, Wrench { moment, force }));
                }
                Step::Translation { prismatic, .. } => {
                    for &(k, axis) in prismatic {
                        let e = vec3_const(g, axis);
                        let moment = vec3_cross(g, c.first_moment, e);
                        let force = vec3_scale(g, c.mass, e);
                        columns.push((k, Wrench { moment, force }));
                    }
                }
            }
            for (j, mut w) in columns {
                let mut at = f;
                while at != 0 {
                    let here = &self.frames[at];
                    let current = w;
                    w = self.carry(g, here, current, &mut |g, i, s| {
                        let (r, c) = if i >= j { (i, j) } else { (j, i) };
                        if lower[r][c].is_none() {
                            lower[r][c] = Some(Spatial6::dot(g, s, &current));
                        }
                    });
                    at = here.parent;
                }
            }
        }
        let mut m: Vec<Vec<Id>> = lower
            .iter()
            .map(|row| row.iter().map(|e| e.unwrap_or(zero)).collect())
            .collect();
        for i in 0..n {
            for j in (i + 1)..n {
                m[i][j] = m[j][i];
            }
        }
        m
    }
}

/// The inertia `c` about a point at `r` less far: seen from the parent of a translation
/// by r. h_p = h + m·r, J_p = J + (r·(h + h_p))·1 − r·h_pᵀ − h·rᵀ.
fn shift(g: &mut Graph, c: &Inertia, r: Vec3) -> Inertia {
    let mr = vec3_scale(g, c.mass, r);
    let hp = vec3_add(g, c.first_moment, mr);
    let s = vec3_add(g, c.first_moment, hp);
    let rs = [0, 1, 2].map(|i| g.mul(r[i], s[i]));
    let mut j = c.inertia;
    for a in 0..3 {
        for b in a..3 {
            let v = if a == b {
                let other = g.add(rs[(a + 1) % 3], rs[(a + 2) % 3]);
                g.add(c.inertia[a][a], other)
            } else {
                let x = g.mul(r[a], hp[b]);
                let y = g.mul(c.first_moment[a], r[b]);
                let xy = g.add(x, y);
                g.sub(c.inertia[a][b], xy)
            };
            j[a][b] = v;
            j[b][a] = v;
        }
    }
    Inertia {
        mass: c.mass,
        first_moment: hp,
        inertia: j,
    }
}

/// A constant unit motion axis in a frame's axes: (e, 0) for a rotation, (0, e) for a
/// translation.
struct Spatial6 {
    angular: [f64; 3],
    linear: [f64; 3],
}

impl Spatial6 {
    fn rotation(axis: [f64; 3]) -> Self {
        Self {
            angular: axis,
            linear: [0.0; 3],
        }
    }

    fn translation(axis: [f64; 3]) -> Self {
        Self {
            angular: [0.0; 3],
            linear: axis,
        }
    }

    /// s·w = e_ω·n + e_v·f.
    fn dot(g: &mut Graph, s: &Self, w: &Wrench) -> Id {
        let a = vec3_const(g, s.angular);
        let l = vec3_const(g, s.linear);
        let x = g.dot(&a, &w.moment);
        let y = g.dot(&l, &w.force);
        g.add(x, y)
    }
}
