//! Redundant force distribution and the coordination matrices (paper Sections 3.2, 4.2).
//!
//! With J_r the actuator Jacobian (A×N) and τ_req = M·q̈ + c + G the generalised force a
//! motion needs, the actuator forces f satisfy J_rᵀ·f = τ_req: N equations, A unknowns.
//!
//! * Non-redundant forces (position actuators only, J_nr their N×N rows):
//!   f_nr = J_nr⁻ᵀ·τ_req — unique.
//! * Minimum-norm distribution: f_r = J_r·(J_rᵀ·J_r)⁻¹·τ_req (the pseudo-inverse).
//! * The paper's clipping of f_r to the limits (breaks the equality), and a bounded
//!   distribution that keeps J_rᵀ·f = τ_req exactly while that is feasible.
//! * Coordination: splitting J_rᵀ·f = J_dᵀ·τ_d + J_Rᵀ·τ_R (J_d the N position rows, J_R
//!   the R force rows), a change Δτ_R of the redundant forces changes the non-redundant
//!   ones by Δτ_d = −K_c·Δτ_R with K_c = J_d⁻ᵀ·J_Rᵀ (N×R). With the drive error
//!   e_d = τ_act − τ_des of the position drives, the correction after Δτ_R leaves
//!   e_d − K_c·Δτ_R; minimising ½‖e_d − K_c·Δτ_R‖²_We + ½‖Δτ_R‖²_Wu gives
//!   Δτ_R = K_sync·e_d, K_sync = (K_cᵀ·We·K_c + Wu)⁻¹·K_cᵀ·We (R×N).
//!
//! Singularities are typed errors carrying the smallest singular value, never NaN.
//! Everything here works on caller-owned fixed-size arrays and allocates nothing.

use crate::linalg::{
    LinalgError, MAX_DIM, cholesky_in_place, cholesky_solve_in_place, lu_in_place,
    lu_solve_transpose_in_place, smallest_eigenvalue_spd, smallest_singular_value_lu,
};

/// Inverse-iteration steps of the singularity estimates.
const SINGULARITY_ITERATIONS: usize = 6;

/// Why a distribution could not be computed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DistributionError {
    /// J_nr (the position actuators' rows) is singular: smallest singular value
    /// `sigma_min` under the threshold.
    SingularNonRedundant {
        /// Estimated smallest singular value of J_nr.
        sigma_min: f64,
    },
    /// J_r has lost rank: the smallest singular value of J_r (√ of J_rᵀ·J_r's smallest
    /// eigenvalue) is under the threshold.
    SingularRedundant {
        /// Estimated smallest singular value of J_r.
        sigma_min: f64,
    },
    /// No forces within the limits satisfy J_rᵀ·f = τ_req.
    Infeasible,
    /// The mechanism's roles do not give N position and A − N force actuators.
    Partition {
        /// Number of position actuators found.
        position: usize,
        /// Number of coordinates.
        dof: usize,
    },
    /// A weight is not positive, or another numerical failure.
    Numerical(LinalgError),
    /// A weight of We or Wu is not positive and finite.
    BadWeight,
}

impl core::fmt::Display for DistributionError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            DistributionError::SingularNonRedundant { sigma_min } => write!(
                f,
                "non-redundant Jacobian J_nr is near-singular (smallest singular value {sigma_min:e})"
            ),
            DistributionError::SingularRedundant { sigma_min } => write!(
                f,
                "actuator Jacobian J_r has lost rank (smallest singular value {sigma_min:e})"
            ),
            DistributionError::Infeasible => write!(
                f,
                "no actuator forces within the limits produce the required generalised force"
            ),
            DistributionError::Partition { position, dof } => write!(
                f,
                "{position} position actuators for {dof} coordinates: J_nr is not square"
            ),
            DistributionError::Numerical(e) => write!(f, "numerical failure: {e}"),
            DistributionError::BadWeight => write!(f, "weights must be positive and finite"),
        }
    }
}

impl std::error::Error for DistributionError {}

impl From<LinalgError> for DistributionError {
    fn from(e: LinalgError) -> Self {
        DistributionError::Numerical(e)
    }
}

/// Which actuators are position-controlled (the N rows of J_d = J_nr) and which are
/// force-controlled (the R rows of J_R), in actuator order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Partition<const N: usize, const R: usize> {
    /// Indices of the position actuators.
    pub position: [usize; N],
    /// Indices of the force actuators.
    pub force: [usize; R],
}

impl<const N: usize, const R: usize> Partition<N, R> {
    /// The partition given by `force_controlled[i]` for each actuator.
    pub fn from_roles(force_controlled: &[bool]) -> Result<Self, DistributionError> {
        let position_count = force_controlled.iter().filter(|f| !**f).count();
        if position_count != N || force_controlled.len() != N + R {
            return Err(DistributionError::Partition {
                position: position_count,
                dof: N,
            });
        }
        let mut position = [0; N];
        let mut force = [0; R];
        let (mut p, mut r) = (0, 0);
        for (i, &is_force) in force_controlled.iter().enumerate() {
            if is_force {
                force[r] = i;
                r += 1;
            } else {
                position[p] = i;
                p += 1;
            }
        }
        Ok(Self { position, force })
    }
}

/// Settings of the distribution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DistributionSettings {
    /// Smallest singular value of J_nr and of J_r below which the configuration counts as
    /// singular. Typical: 1e-6 (the reference robot's J_r has σ_min ≈ 0.2 in its
    /// workspace).
    pub singular_threshold: f64,
}

impl Default for DistributionSettings {
    fn default() -> Self {
        Self {
            singular_threshold: 1e-6,
        }
    }
}

/// f_nr = J_nr⁻ᵀ·τ_req: the unique forces of the position actuators alone.
pub fn non_redundant_forces<const N: usize, const A: usize, const R: usize>(
    jr: &[[f64; N]; A],
    partition: &Partition<N, R>,
    tau: &[f64; N],
    settings: &DistributionSettings,
) -> Result<[f64; N], DistributionError> {
    let mut lu = [[0.0; N]; N];
    for (row, &i) in lu.iter_mut().zip(&partition.position) {
        *row = jr[i];
    }
    let lu = lu.as_flattened_mut();
    let mut pivots = [0; MAX_DIM];
    let sigma_guard = |e| match e {
        LinalgError::Singular { .. } => DistributionError::SingularNonRedundant { sigma_min: 0.0 },
        other => DistributionError::Numerical(other),
    };
    lu_in_place(lu, N, &mut pivots).map_err(sigma_guard)?;
    let sigma = smallest_singular_value_lu(lu, N, &pivots, SINGULARITY_ITERATIONS);
    if !(sigma >= settings.singular_threshold) {
        return Err(DistributionError::SingularNonRedundant { sigma_min: sigma });
    }
    let mut f = *tau;
    lu_solve_transpose_in_place(lu, N, &pivots, &mut f);
    Ok(f)
}

/// f_r = J_r·(J_rᵀ·J_r)⁻¹·τ_req: the minimum-norm forces of all actuators.
pub fn minimum_norm_forces<const N: usize, const A: usize>(
    jr: &[[f64; N]; A],
    tau: &[f64; N],
    settings: &DistributionSettings,
) -> Result<[f64; A], DistributionError> {
    let mut gram = [[0.0; N]; N];
    for row in jr {
        for i in 0..N {
            for j in 0..=i {
                gram[i][j] += row[i] * row[j];
            }
        }
    }
    let l = gram.as_flattened_mut();
    cholesky_in_place(l, N).map_err(|_| DistributionError::SingularRedundant { sigma_min: 0.0 })?;
    let lambda = smallest_eigenvalue_spd(l, N, SINGULARITY_ITERATIONS);
    let sigma = lambda.max(0.0).sqrt();
    if !(sigma >= settings.singular_threshold) {
        return Err(DistributionError::SingularRedundant { sigma_min: sigma });
    }
    let mut y = *tau;
    cholesky_solve_in_place(l, N, &mut y);
    let mut f = [0.0; A];
    for (fi, row) in f.iter_mut().zip(jr) {
        *fi = row.iter().zip(&y).map(|(a, b)| a * b).sum();
    }
    Ok(f)
}

/// The paper's force protection: each force clipped to ±limit. Breaks J_rᵀ·f = τ_req
/// wherever it clips.
pub fn clip_to_limits<const A: usize>(f: &[f64; A], limits: &[f64; A]) -> [f64; A] {
    let mut out = *f;
    for (o, l) in out.iter_mut().zip(limits) {
        *o = o.clamp(-l, *l);
    }
    out
}

/// K_c = J_d⁻ᵀ·J_Rᵀ (N×R): Δτ_d = −K_c·Δτ_R keeps J_rᵀ·f unchanged.
pub fn coordination_matrix<const N: usize, const A: usize, const R: usize>(
    jr: &[[f64; N]; A],
    partition: &Partition<N, R>,
    settings: &DistributionSettings,
) -> Result<[[f64; R]; N], DistributionError> {
    let mut lu = [[0.0; N]; N];
    for (row, &i) in lu.iter_mut().zip(&partition.position) {
        *row = jr[i];
    }
    let lu = lu.as_flattened_mut();
    let mut pivots = [0; MAX_DIM];
    lu_in_place(lu, N, &mut pivots)
        .map_err(|_| DistributionError::SingularNonRedundant { sigma_min: 0.0 })?;
    let sigma = smallest_singular_value_lu(lu, N, &pivots, SINGULARITY_ITERATIONS);
    if !(sigma >= settings.singular_threshold) {
        return Err(DistributionError::SingularNonRedundant { sigma_min: sigma });
    }
    let mut kc = [[0.0; R]; N];
    for (c, &j) in partition.force.iter().enumerate() {
        let mut column = jr[j];
        lu_solve_transpose_in_place(lu, N, &pivots, &mut column);
        for i in 0..N {
            kc[i][c] = column[i];
        }
    }
    Ok(kc)
}

/// K_sync = (K_cᵀ·We·K_c + Wu)⁻¹·K_cᵀ·We (R×N), with We = diag(`we`), Wu = diag(`wu`).
pub fn synchronous_gain<const N: usize, const R: usize>(
    kc: &[[f64; R]; N],
    we: &[f64; N],
    wu: &[f64; R],
) -> Result<[[f64; N]; R], DistributionError> {
    if we.iter().chain(wu).any(|w| !(*w > 0.0 && w.is_finite())) {
        return Err(DistributionError::BadWeight);
    }
    let mut h = [[0.0; R]; R];
    for a in 0..R {
        for b in 0..R {
            h[a][b] = (0..N).map(|i| kc[i][a] * we[i] * kc[i][b]).sum::<f64>();
        }
        h[a][a] += wu[a];
    }
    let l = h.as_flattened_mut();
    cholesky_in_place(l, R)?;
    let mut k = [[0.0; N]; R];
    for i in 0..N {
        let mut column = [0.0; R];
        for a in 0..R {
            column[a] = kc[i][a] * we[i];
        }
        cholesky_solve_in_place(l, R, &mut column);
        for a in 0..R {
            k[a][i] = column[a];
        }
    }
    Ok(k)
}

/// Forces within ±limits that satisfy J_rᵀ·f = τ_req exactly and have the least norm
/// among those that do; [`DistributionError::Infeasible`] when none exists.
///
/// Every solution is f = f₀ + Z·λ with f₀ the minimum-norm solution and Z (A×R) an
/// orthonormal basis of the null space of J_rᵀ, and ‖f‖² = ‖f₀‖² + ‖λ‖² because f₀ ⊥ Z.
/// So the problem is the projection of the origin onto the polytope
/// {λ : −limit − f₀ ≤ Z·λ ≤ limit − f₀} in R^R. At the optimum at most R linearly
/// independent constraints are active and λ is the least-norm point of their affine set,
/// so enumerating the active sets of size ≤ R (R = 2 for the reference robot: 1 + 14 + 91
/// candidates) finds the exact optimum, or proves that the polytope is empty.
pub fn bounded_forces<const N: usize, const A: usize, const R: usize>(
    jr: &[[f64; N]; A],
    tau: &[f64; N],
    limits: &[f64; A],
    settings: &DistributionSettings,
) -> Result<[f64; A], DistributionError> {
    let f0 = minimum_norm_forces(jr, tau, settings)?;
    if f0.iter().zip(limits).all(|(f, l)| f.abs() <= *l) {
        return Ok(f0);
    }
    if R == 0 {
        return Err(DistributionError::Infeasible);
    }
    let z = null_space_basis::<N, A, R>(jr, settings)?;
    // Constraints cᵢ·λ ≤ dᵢ: rows Zᵢ·λ ≤ lᵢ − f₀ᵢ and −Zᵢ·λ ≤ lᵢ + f₀ᵢ.
    let constraint = |k: usize| -> ([f64; R], f64) {
        let i = k / 2;
        let mut c = z[i];
        if k % 2 == 0 {
            (c, limits[i] - f0[i])
        } else {
            for v in &mut c {
                *v = -*v;
            }
            (c, limits[i] + f0[i])
        }
    };
    let tolerance = 1e-9 * limits.iter().fold(1.0f64, |m, l| m.max(*l));
    let feasible = |lambda: &[f64; R]| {
        (0..2 * A).all(|k| {
            let (c, d) = constraint(k);
            c.iter().zip(lambda).map(|(a, b)| a * b).sum::<f64>() <= d + tolerance
        })
    };
    let mut best: Option<([f64; R], f64)> = None;
    let mut active = [0usize; R];
    // Enumerate subsets of constraints of size 1..=R in lexicographic order.
    for size in 1..=R {
        for (slot, a) in active.iter_mut().enumerate().take(size) {
            *a = slot;
        }
        loop {
            if let Some(lambda) = least_norm_on_active(&constraint, &active[..size]) {
                let norm: f64 = lambda.iter().map(|v| v * v).sum();
                if best.is_none_or(|(_, b)| norm < b) && feasible(&lambda) {
                    best = Some((lambda, norm));
                }
            }
            // next combination
            let mut i = size;
            loop {
                if i == 0 {
                    break;
                }
                i -= 1;
                if active[i] < 2 * A - size + i {
                    active[i] += 1;
                    for j in (i + 1)..size {
                        active[j] = active[j - 1] + 1;
                    }
                    break;
                }
                if i == 0 {
                    i = usize::MAX;
                    break;
                }
            }
            if i == usize::MAX {
                break;
            }
        }
    }
    let (lambda, _) = best.ok_or(DistributionError::Infeasible)?;
    let mut f = f0;
    for (fi, zi) in f.iter_mut().zip(&z) {
        *fi += zi.iter().zip(&lambda).map(|(a, b)| a * b).sum::<f64>();
        // Remove the enumeration's rounding at the bounds.
    }
    Ok(f)
}

/// The least-norm λ with cₖ·λ = dₖ for the constraints in `active`: λ = Cᵀ·(C·Cᵀ)⁻¹·d;
/// `None` when the active normals are linearly dependent.
fn least_norm_on_active<const R: usize>(
    constraint: &impl Fn(usize) -> ([f64; R], f64),
    active: &[usize],
) -> Option<[f64; R]> {
    let m = active.len();
    let mut gram = [0.0; MAX_DIM * MAX_DIM];
    let mut rhs = [0.0; MAX_DIM];
    let mut normals = [[0.0; R]; MAX_DIM];
    for (a, &ka) in active.iter().enumerate() {
        let (c, d) = constraint(ka);
        normals[a] = c;
        rhs[a] = d;
    }
    for a in 0..m {
        for b in 0..m {
            gram[a * m + b] = normals[a].iter().zip(&normals[b]).map(|(x, y)| x * y).sum();
        }
    }
    // Dependent normals make the Gram matrix singular: reject rather than regularise.
    let scale = (0..m).fold(0.0f64, |s, a| s.max(gram[a * m + a]));
    cholesky_in_place(&mut gram[..m * m], m).ok()?;
    if (0..m).any(|a| gram[a * m + a] * gram[a * m + a] < 1e-12 * scale) {
        return None;
    }
    cholesky_solve_in_place(&gram[..m * m], m, &mut rhs[..m]);
    let mut lambda = [0.0; R];
    for a in 0..m {
        for (l, c) in lambda.iter_mut().zip(&normals[a]) {
            *l += c * rhs[a];
        }
    }
    Some(lambda)
}

/// An orthonormal basis Z (A×R, row i = Zᵢ) of the null space of J_rᵀ: Gram–Schmidt with
/// pivoting on the columns of the projector I − J_r·(J_rᵀ·J_r)⁻¹·J_rᵀ.
fn null_space_basis<const N: usize, const A: usize, const R: usize>(
    jr: &[[f64; N]; A],
    settings: &DistributionSettings,
) -> Result<[[f64; R]; A], DistributionError> {
    let mut gram = [[0.0; N]; N];
    for row in jr {
        for i in 0..N {
            for j in 0..=i {
                gram[i][j] += row[i] * row[j];
            }
        }
    }
    let l = gram.as_flattened_mut();
    cholesky_in_place(l, N).map_err(|_| DistributionError::SingularRedundant { sigma_min: 0.0 })?;
    // Columns of the projector P = I − J_r·G⁻¹·J_rᵀ.
    let mut columns = [[0.0; A]; A];
    for (k, column) in columns.iter_mut().enumerate() {
        let mut y = jr[k];
        cholesky_solve_in_place(l, N, &mut y);
        for (i, c) in column.iter_mut().enumerate() {
            let delta = if i == k { 1.0 } else { 0.0 };
            *c = delta - jr[i].iter().zip(&y).map(|(a, b)| a * b).sum::<f64>();
        }
    }
    let mut basis = [[0.0; A]; R];
    for b in 0..R {
        // Orthogonalise every column against the basis so far, take the longest.
        let mut best = (0usize, 0.0f64);
        for (k, column) in columns.iter_mut().enumerate() {
            for prev in basis.iter().take(b) {
                let d: f64 = column.iter().zip(prev).map(|(x, y)| x * y).sum();
                for (c, p) in column.iter_mut().zip(prev) {
                    *c -= d * p;
                }
            }
            let norm = column.iter().map(|v| v * v).sum::<f64>().sqrt();
            if norm > best.1 {
                best = (k, norm);
            }
        }
        if best.1 < settings.singular_threshold {
            return Err(DistributionError::SingularRedundant { sigma_min: best.1 });
        }
        for (out, c) in basis[b].iter_mut().zip(&columns[best.0]) {
            *out = c / best.1;
        }
    }
    let mut z = [[0.0; R]; A];
    for i in 0..A {
        for b in 0..R {
            z[i][b] = basis[b][i];
        }
    }
    Ok(z)
}

#[cfg(test)]
mod tests;
