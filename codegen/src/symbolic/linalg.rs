//! Small symbolic vectors and matrices (3-vectors, 3×3 rotations) over the graph.

use super::graph::{Graph, Id};

/// A symbolic 3-vector.
pub type Vec3 = [Id; 3];
/// A symbolic 3×3 matrix, row-major.
pub type Mat3 = [[Id; 3]; 3];

/// A constant vector.
pub fn vec3_const(g: &mut Graph, v: [f64; 3]) -> Vec3 {
    v.map(|x| g.constant(x))
}

/// The identity matrix.
pub fn mat3_identity(g: &mut Graph) -> Mat3 {
    let (z, o) = (g.zero(), g.one());
    [[o, z, z], [z, o, z], [z, z, o]]
}

/// a + b
pub fn vec3_add(g: &mut Graph, a: Vec3, b: Vec3) -> Vec3 {
    [g.add(a[0], b[0]), g.add(a[1], b[1]), g.add(a[2], b[2])]
}

/// a − b
pub fn vec3_sub(g: &mut Graph, a: Vec3, b: Vec3) -> Vec3 {
    [g.sub(a[0], b[0]), g.sub(a[1], b[1]), g.sub(a[2], b[2])]
}

/// s·a for a symbolic scalar s
pub fn vec3_scale(g: &mut Graph, s: Id, a: Vec3) -> Vec3 {
    [g.mul(s, a[0]), g.mul(s, a[1]), g.mul(s, a[2])]
}

/// a × b
pub fn vec3_cross(g: &mut Graph, a: Vec3, b: Vec3) -> Vec3 {
    let mut out = [g.zero(); 3];
    for i in 0..3 {
        let (j, k) = ((i + 1) % 3, (i + 2) % 3);
        let l = g.mul(a[j], b[k]);
        let r = g.mul(a[k], b[j]);
        out[i] = g.sub(l, r);
    }
    out
}

/// a · b
pub fn vec3_dot(g: &mut Graph, a: Vec3, b: Vec3) -> Id {
    g.dot(&a, &b)
}

/// R · v
pub fn mat3_vec(g: &mut Graph, r: &Mat3, v: Vec3) -> Vec3 {
    [0, 1, 2].map(|i| g.dot(&r[i], &v))
}

/// Rᵀ · v
pub fn mat3_transpose_vec(g: &mut Graph, r: &Mat3, v: Vec3) -> Vec3 {
    [0, 1, 2].map(|i| {
        let col = [r[0][i], r[1][i], r[2][i]];
        g.dot(&col, &v)
    })
}

/// A · B
pub fn mat3_mul(g: &mut Graph, a: &Mat3, b: &Mat3) -> Mat3 {
    let mut out = [[g.zero(); 3]; 3];
    for (i, row) in out.iter_mut().enumerate() {
        for (j, cell) in row.iter_mut().enumerate() {
            let col = [b[0][j], b[1][j], b[2][j]];
            *cell = g.dot(&a[i], &col);
        }
    }
    out
}

/// The rotation by angle `q` about the constant unit axis `a` (Rodrigues):
/// R = cos q·(I − a·aᵀ) + sin q·\[a\]× + a·aᵀ, built entry by entry so that a coordinate
/// axis gives the familiar sparse matrix with no residue (`1 − (1 − cos q)`).
pub fn rotation_about_axis(g: &mut Graph, axis: [f64; 3], q: Id) -> Mat3 {
    let c = g.cos(q);
    let s = g.sin(q);
    let cross = [
        [0.0, -axis[2], axis[1]],
        [axis[2], 0.0, -axis[0]],
        [-axis[1], axis[0], 0.0],
    ];
    let mut r = [[g.zero(); 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            let outer = axis[i] * axis[j];
            let delta = if i == j { 1.0 } else { 0.0 };
            let cos_term = g.scale(delta - outer, c);
            let sin_term = g.scale(cross[i][j], s);
            let constant = g.constant(outer);
            let partial = g.add(cos_term, sin_term);
            r[i][j] = g.add(partial, constant);
        }
    }
    r
}
