//! From the identified base parameters to one physically consistent set of column values:
//! the split of every regrouped base parameter among its parts, and the check (and, where
//! needed, the projection) that every body's inertia is one a body can have.
//!
//! **The split.** The rows see only β = G·θ, G = [I | K] in base/dependent order
//! ([`ColumnLayout`]): a crank's μ₂ and η·N²·J_m of its motor multiply the same θ̈, and only
//! their sum is identified. The controllers see θ itself: the planner's π and the drives'
//! J_m, B_m, F_c. Their feed-forward on the motor of position drive i is
//! τ_ff,i = K_f,i·F_i + J_m,i·θ̈m,i + B_m,i·θ̇m,i + F_c,i·tanh(θ̇m,i/v_c), with J_rᵀ·F = Y·π,
//! so its joint-space image is
//!
//! ```text
//!     J_rᵀ·K_f⁻¹·τ_ff = Y·π + Σ_i J_r,iᵀ/K_f,i·φ_i·θ_i = W·θ = W_base·G·θ,
//! ```
//!
//! which is the identified model's W_base·β̂ for every motion exactly when G·θ = β̂. Any θ
//! on that affine set is the identified model; none of its parts is clamped. Of them, the
//! one nearest the spec's values θ₀ in the metric of D = diag(|θ₀|) (each part corrected in
//! proportion to its own size),
//!
//! ```text
//!     θ = θ₀ + D²·Gᵀ·(G·D²·Gᵀ)⁻¹·(β̂ − G·θ₀),
//! ```
//!
//! so for the crank's sum β̂ = μ₂ + η·N²·J_m each part takes a share of the correction that
//! grows with its share of the sum.
//!
//! **Consistency** (Wensing, Kim and Slotine, RA-L 2017): a rigid body's pseudo-inertia
//! J = [[Σ, h], [hᵀ, m]], Σ = ½·tr(I)·1 − I the second moment of its mass, is positive
//! semidefinite; a limb link's (μ₀, μ₁, μ₂) = (m, m·c, I⊥ + m·c²) has [[μ₂, μ₁], [μ₁, μ₀]]
//! positive semidefinite; a crank's μ₂ (its inertia about the pivot) is ≥ 0; a drive's
//! rotor inertia is > 0 and its viscous and Coulomb friction ≥ 0. When the split is not
//! consistent, alternating projections between the affine set and the consistent set
//! (each body's matrix with its negative eigenvalues raised to 0, the structural zeros of
//! the spec kept) find a point of their intersection if there is one. The result is an
//! iterate just projected onto the consistent set (of those, the one whose base
//! parameters lie nearest β̂), so it is always consistent, and
//! [`Consistency::base_shift`] says how far its base parameters moved from β̂ (0 when the
//! identified parameters were realisable).

use super::regression::{ColumnLayout, relative_floor, value};
use crate::error::IdentificationError;
use nalgebra::{DMatrix, DVector, Matrix2, Matrix4, SymmetricEigen};

/// Alternating projections at most.
const PROJECTIONS: usize = 5000;

/// Alternations between a rigid body's PSD cone and its free entries at most.
const RIGID_PROJECTIONS: usize = 200;

/// The least eigenvalue a projected pseudo-inertia is given, relative to its largest.
const RIGID_MARGIN: f64 = 1e-9;

/// A rotor inertia is kept at or above this fraction of the spec's (the servo divides by
/// it).
const ROTOR_INERTIA_FLOOR: f64 = 1e-3;

/// One group of columns whose values must be consistent together.
#[derive(Debug, Clone, PartialEq)]
enum Group {
    /// A rigid body: the columns of m, h_x, h_y, h_z, I_xx, I_yy, I_zz, I_xy, I_xz, I_yz
    /// (`None`: a structural zero).
    Rigid {
        name: String,
        columns: [Option<usize>; 10],
    },
    /// A limb link's μ₀, μ₁, μ₂.
    Link {
        name: String,
        columns: [Option<usize>; 3],
    },
    /// A dyad's crank: μ₁, μ₂ (its mass does not enter the dynamics).
    Crank {
        name: String,
        columns: [Option<usize>; 2],
    },
    /// A drive's rotor inertia, viscous and Coulomb friction.
    Drive {
        name: String,
        columns: [usize; 3],
        rotor_floor: f64,
    },
}

/// What became of the identified parameters' consistency.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Consistency {
    /// The bodies and drives whose values at the split nearest the spec were not
    /// consistent, with what failed (empty: consistent as identified).
    pub violations: Vec<String>,
    /// Largest |β(θ) − β̂| over the base parameters, relative to max(|β̂_b|, 1e-6·max|β̂|),
    /// of the consistent θ: 0 up to rounding when the identified model was realisable.
    pub base_shift: f64,
    /// Alternating projections made (0: none needed).
    pub projections: usize,
}

/// The value of column `c` (0 for a structural zero).
fn at(theta: &[f64], c: Option<usize>) -> f64 {
    c.and_then(|c| theta.get(c).copied()).unwrap_or(0.0)
}

/// Writes `v` into column `c` (nothing for a structural zero).
fn put(theta: &mut [f64], c: Option<usize>, v: f64) {
    if let Some(slot) = c.and_then(|c| theta.get_mut(c)) {
        *slot = v;
    }
}

/// The pseudo-inertia of a rigid body from (m, h, I).
// Constant indices inside the 3×3 and 4×4 matrices.
#[allow(clippy::indexing_slicing)]
fn pseudo_inertia(p: &[f64; 10]) -> Matrix4<f64> {
    let [m, hx, hy, hz, ixx, iyy, izz, ixy, ixz, iyz] = *p;
    let inertia = nalgebra::Matrix3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz);
    let sigma = nalgebra::Matrix3::identity() * (0.5 * inertia.trace()) - inertia;
    let mut j = Matrix4::zeros();
    j.fixed_view_mut::<3, 3>(0, 0).copy_from(&sigma);
    j[(0, 3)] = hx;
    j[(1, 3)] = hy;
    j[(2, 3)] = hz;
    j[(3, 0)] = hx;
    j[(3, 1)] = hy;
    j[(3, 2)] = hz;
    j[(3, 3)] = m;
    j
}

/// (m, h, I) of a pseudo-inertia.
// Constant indices inside the 3×3 and 4×4 matrices.
#[allow(clippy::indexing_slicing)]
fn from_pseudo_inertia(j: &Matrix4<f64>) -> [f64; 10] {
    let sigma = j.fixed_view::<3, 3>(0, 0).into_owned();
    let inertia = nalgebra::Matrix3::identity() * sigma.trace() - sigma;
    [
        j[(3, 3)],
        j[(0, 3)],
        j[(1, 3)],
        j[(2, 3)],
        inertia[(0, 0)],
        inertia[(1, 1)],
        inertia[(2, 2)],
        inertia[(0, 1)],
        inertia[(0, 2)],
        inertia[(1, 2)],
    ]
}

/// The smallest eigenvalue of a symmetric matrix, relative to its largest |eigenvalue|.
fn smallest_relative(eigenvalues: impl Iterator<Item = f64> + Clone) -> f64 {
    let scale = eigenvalues.clone().fold(0.0f64, |m, v| m.max(v.abs()));
    let least = eigenvalues.fold(f64::INFINITY, f64::min);
    if scale > 0.0 { least / scale } else { 0.0 }
}

/// Eigenvalues below 0 → −1e-12 of the largest count as negative (rounding allowed).
const EIGEN_TOLERANCE: f64 = 1e-12;

impl Group {
    /// What is wrong with `theta` in this group, if anything.
    fn violation(&self, theta: &[f64]) -> Option<String> {
        match self {
            Group::Rigid { name, columns } => {
                let p = columns.map(|c| at(theta, c));
                let e = SymmetricEigen::new(pseudo_inertia(&p)).eigenvalues;
                let least = smallest_relative(e.iter().copied());
                (least < -EIGEN_TOLERANCE).then(|| {
                    format!("{name}: pseudo-inertia not positive semidefinite (least eigenvalue {least:.3e} of the largest)")
                })
            }
            Group::Link { name, columns } => {
                let [m0, m1, m2] = columns.map(|c| at(theta, c));
                let e = SymmetricEigen::new(Matrix2::new(m2, m1, m1, m0)).eigenvalues;
                let least = smallest_relative(e.iter().copied());
                (least < -EIGEN_TOLERANCE).then(|| {
                    format!("{name}: [[μ₂, μ₁], [μ₁, μ₀]] not positive semidefinite (least eigenvalue {least:.3e} of the largest)")
                })
            }
            Group::Crank { name, columns } => {
                let mu2 = at(theta, columns[1]);
                (mu2 < 0.0).then(|| format!("{name}: inertia about the pivot μ₂ = {mu2:.4e} < 0"))
            }
            Group::Drive {
                name,
                columns,
                rotor_floor,
            } => {
                let [j, b, f] = columns.map(|c| at(theta, Some(c)));
                if !(j >= *rotor_floor) {
                    Some(format!("{name}: rotor inertia {j:.4e} not > 0"))
                } else if b < 0.0 {
                    Some(format!("{name}: viscous damping {b:.4e} < 0"))
                } else if f < 0.0 {
                    Some(format!("{name}: Coulomb friction {f:.4e} < 0"))
                } else {
                    None
                }
            }
        }
    }

    /// Moves `theta` onto this group's consistent set (the nearest point in the group's
    /// own matrix, the structural zeros kept).
    // Constant indices inside the 2×2 matrix of a link.
    #[allow(clippy::indexing_slicing)]
    fn project(&self, theta: &mut [f64]) {
        match self {
            Group::Rigid { columns, .. } => {
                // The PSD cone and the entries the spec leaves free (its structural zeros
                // stay 0) are both convex and meet (the spec's own body): alternate
                // between them, the eigenvalues raised to a small margin, until the body
                // passes the check.
                for _ in 0..RIGID_PROJECTIONS {
                    if self.violation(theta).is_none() {
                        break;
                    }
                    let p = columns.map(|c| at(theta, c));
                    let mut e = SymmetricEigen::new(pseudo_inertia(&p));
                    let scale = e.eigenvalues.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                    let margin = RIGID_MARGIN * scale;
                    e.eigenvalues.iter_mut().for_each(|v| *v = v.max(margin));
                    let q = from_pseudo_inertia(&e.recompose());
                    for (c, v) in columns.iter().zip(q) {
                        put(theta, *c, v);
                    }
                }
            }
            Group::Link { columns, .. } => {
                let [m0, m1, m2] = columns.map(|c| at(theta, c));
                let mut e = SymmetricEigen::new(Matrix2::new(m2, m1, m1, m0));
                e.eigenvalues.iter_mut().for_each(|v| *v = v.max(0.0));
                let r = e.recompose();
                put(theta, columns[0], r[(1, 1)]);
                put(theta, columns[1], r[(0, 1)]);
                put(theta, columns[2], r[(0, 0)]);
            }
            Group::Crank { columns, .. } => {
                let mu2 = at(theta, columns[1]);
                put(theta, columns[1], mu2.max(0.0));
            }
            Group::Drive {
                columns,
                rotor_floor,
                ..
            } => {
                let [j, b, f] = columns.map(|c| at(theta, Some(c)));
                put(theta, Some(columns[0]), j.max(*rotor_floor));
                put(theta, Some(columns[1]), b.max(0.0));
                put(theta, Some(columns[2]), f.max(0.0));
            }
        }
    }
}

/// The groups of the layout's columns, from their names: `body.mass` … `body.i_yz` a
/// rigid body, `limb.link.mu0..2` a link (a crank without `mu0`), `#i.rotor_inertia` etc.
/// a drive.
// k % 10 < 10 and k % 3 < 3: the indices into the groups' column arrays.
#[allow(clippy::indexing_slicing)]
fn groups(layout: &ColumnLayout, prior: &[f64]) -> Vec<Group> {
    const RIGID: [&str; 10] = [
        "mass", "h_x", "h_y", "h_z", "i_xx", "i_yy", "i_zz", "i_xy", "i_xz", "i_yz",
    ];
    const LINK: [&str; 3] = ["mu0", "mu1", "mu2"];
    let mut out: Vec<Group> = Vec::new();
    for (c, name) in layout.names.iter().enumerate().take(layout.inertial) {
        let Some((owner, what)) = name.rsplit_once('.') else {
            continue;
        };
        if let Some(k) = RIGID.iter().position(|r| *r == what) {
            let slot = out.iter_mut().find_map(|g| match g {
                Group::Rigid { name, columns } if name == owner => Some(columns),
                _ => None,
            });
            match slot {
                Some(columns) => columns[k % 10] = Some(c),
                None => {
                    let mut columns = [None; 10];
                    columns[k % 10] = Some(c);
                    out.push(Group::Rigid {
                        name: owner.to_string(),
                        columns,
                    });
                }
            }
        } else if let Some(k) = LINK.iter().position(|r| *r == what) {
            let slot = out.iter_mut().find_map(|g| match g {
                Group::Link { name, columns } if name == owner => Some(columns),
                _ => None,
            });
            match slot {
                Some(columns) => columns[k % 3] = Some(c),
                None => {
                    let mut columns = [None; 3];
                    columns[k % 3] = Some(c);
                    out.push(Group::Link {
                        name: owner.to_string(),
                        columns,
                    });
                }
            }
        }
    }
    // A μ-group without μ₀ is a crank.
    for g in &mut out {
        if let Group::Link { name, columns } = g
            && columns[0].is_none()
        {
            *g = Group::Crank {
                name: name.clone(),
                columns: [columns[1], columns[2]],
            };
        }
    }
    for (slot, &i) in layout.friction_drives.iter().enumerate() {
        let first = layout.inertial + 3 * slot;
        let nominal = prior.get(first).copied().unwrap_or(0.0);
        out.push(Group::Drive {
            name: format!("drive #{}", i + 1),
            columns: [first, first + 1, first + 2],
            rotor_floor: ROTOR_INERTIA_FLOOR * nominal.abs(),
        });
    }
    out
}

/// The problems of `theta` against the consistency of every group of `layout`'s columns.
pub fn violations(layout: &ColumnLayout, theta: &[f64], prior: &[f64]) -> Vec<String> {
    groups(layout, prior)
        .iter()
        .filter_map(|g| g.violation(theta))
        .collect()
}

/// G (base × columns): row b is 1 at base column b and K[b][d] at dependent column d.
// b < base.len() = rows; every column index is checked < columns = len() first.
#[allow(clippy::indexing_slicing)]
fn base_map(layout: &ColumnLayout) -> Result<DMatrix<f64>, IdentificationError> {
    let mut g = DMatrix::zeros(layout.base.len(), layout.len());
    for (b, &column) in layout.base.iter().enumerate() {
        if column >= layout.len() {
            return Err(IdentificationError::Index {
                what: "the layout's base column",
                index: column,
                len: layout.len(),
            });
        }
        g[(b, column)] = 1.0;
        let row = layout
            .combination
            .get(b)
            .ok_or(IdentificationError::Index {
                what: "the layout's base parameter",
                index: b,
                len: layout.combination.len(),
            })?;
        for (&dep, &k) in layout.dependent.iter().zip(row) {
            if dep < layout.len() {
                g[(b, dep)] += k;
            }
        }
    }
    Ok(g)
}

/// The consistent column values for the identified base parameters `beta` nearest the
/// spec's `prior` (the module doc), and what their consistency needed.
// r, c inside G's rows and columns (from_fn), c < d2.len() = columns (checked: prior holds
// one value per column).
#[allow(clippy::indexing_slicing)]
pub fn consistent_parameters(
    layout: &ColumnLayout,
    beta: &[f64],
    prior: &[f64],
    information: &[Vec<f64>],
) -> Result<(Vec<f64>, Consistency), IdentificationError> {
    let nb = layout.base.len();
    if information.len() != nb || information.iter().any(|r| r.len() != nb) {
        return Err(IdentificationError::Length {
            what: "the information matrix (base × base)",
            expected: nb,
            found: information.len(),
        });
    }
    let fisher = DMatrix::from_fn(nb, nb, |r, c| information[r][c]);
    if beta.len() != layout.base.len() {
        return Err(IdentificationError::Length {
            what: "the identified base parameters (one per base column)",
            expected: layout.base.len(),
            found: beta.len(),
        });
    }
    if prior.len() != layout.len() {
        return Err(IdentificationError::Length {
            what: "the prior column values (one per column)",
            expected: layout.len(),
            found: prior.len(),
        });
    }
    let g = base_map(layout)?;
    let floor = relative_floor(prior);
    let d2 = DVector::from_iterator(
        prior.len(),
        prior.iter().map(|v| {
            let s = if v.abs() > 0.0 { v.abs() } else { floor };
            s * s
        }),
    );
    // G·D²·Gᵀ is base × base and positive definite (G has full row rank: each row has its
    // own base column).
    let gd2 = DMatrix::from_fn(g.nrows(), g.ncols(), |r, c| g[(r, c)] * d2[c]);
    let normal = &gd2 * g.transpose();
    let cholesky = normal
        .cholesky()
        .ok_or_else(|| IdentificationError::Solver("G·D²·Gᵀ is not positive definite".into()))?;
    let target = DVector::from_row_slice(beta);
    let onto_affine = |theta: &mut DVector<f64>| {
        let correction = gd2.transpose() * cholesky.solve(&(&target - &g * &*theta));
        *theta += correction;
    };
    let mut theta = DVector::from_row_slice(prior);
    onto_affine(&mut theta);
    let groups = groups(layout, prior);
    let violations: Vec<String> = groups
        .iter()
        .filter_map(|gr| gr.violation(theta.as_slice()))
        .collect();
    let mut projections = 0;
    if !violations.is_empty() {
        // Alternating Euclidean projections onto the affine set G·θ = β̂ and the consistent
        // set: both convex, so the iterates converge to a point of their intersection when
        // there is one (von Neumann, Bregman). Every iterate projected onto the consistent
        // set is a candidate; the one that costs the fit least, δβᵀ·(W_bᵀ·W_b)·δβ, is kept
        // (when the sets do not meet the iterates need not converge).
        let euclidean = (&g * g.transpose())
            .cholesky()
            .ok_or_else(|| IdentificationError::Solver("G·Gᵀ is not positive definite".into()))?;
        let shift = |theta: &DVector<f64>| {
            let d = &g * theta - &target;
            d.dot(&(&fisher * &d))
        };
        let mut best: Option<(f64, DVector<f64>)> = None;
        for _ in 0..PROJECTIONS {
            projections += 1;
            for gr in &groups {
                gr.project(theta.as_mut_slice());
            }
            let s = shift(&theta);
            if best.as_ref().is_none_or(|(b, _)| s < *b) {
                best = Some((s, theta.clone()));
            }
            let correction = g.transpose() * euclidean.solve(&(&target - &g * &theta));
            theta += correction;
            if groups
                .iter()
                .all(|gr| gr.violation(theta.as_slice()).is_none())
            {
                best = Some((0.0, theta.clone()));
                break;
            }
        }
        if let Some((_, b)) = best {
            theta = b;
        }
    }
    let reached = &g * &theta;
    let largest = beta.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let mut base_shift = 0.0f64;
    for (b, &target) in beta.iter().enumerate() {
        let got = value(
            reached.as_slice(),
            b,
            "a base parameter of the consistent values",
        )?;
        base_shift = base_shift.max((got - target).abs() / target.abs().max(1e-6 * largest));
    }
    Ok((
        theta.as_slice().to_vec(),
        Consistency {
            violations,
            base_shift,
            projections,
        },
    ))
}

/// A force drive's (J_m, B_m, F_c) from its own motor equation, made consistent (J_m at
/// least `ROTOR_INERTIA_FLOOR` = 1e-3 of the spec's `nominal`, the friction ≥ 0), and what was
/// wrong if anything. Each is its own base parameter: this projects, it shares nothing.
pub fn consistent_drive(values: [f64; 3], nominal: f64) -> ([f64; 3], Option<String>) {
    let group = Group::Drive {
        name: "force drive".to_string(),
        columns: [0, 1, 2],
        rotor_floor: ROTOR_INERTIA_FLOOR * nominal.abs(),
    };
    let problem = group.violation(&values);
    let mut out = values;
    if problem.is_some() {
        group.project(&mut out);
    }
    (out, problem)
}
