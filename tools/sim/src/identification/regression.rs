//! The stacked least-squares problem: its columns, the base parameters, and the solve.
//!
//! **Joint space.** With the measured force f_i of every actuator (the force sensor of a
//! force drive, the motor-current estimate τm/K_f of a position drive) the rigid equation
//! J_rᵀ·F = M·q̈ + c + G = Y·π and, for a position drive, F_i = f_i − φ_i·θ_i/K_f,i (its
//! current estimate is blind to the motor's own torque φ_i·θ_i, see
//! [`DriveModel::friction_regressor`]) give N rows per instant
//!
//! ```text
//!     J_rᵀ·f = Y(q, q̇, q̈)·π + Σ_{position drives i} J_r,iᵀ/K_f,i · φ_i·θ_i,
//! ```
//!
//! θ_i = (J_m, B_m, F_c) of drive i: the columns are π, then three per position drive.
//!
//! **Force drives.** Their force is measured, so their own motor equation
//! τm,i − K_f,i·f_i = φ_i·θ_i is a separate three-column problem per drive.
//!
//! **Base parameters.** Some columns are combinations of others at every motion (a mass
//! that only ever appears with a first moment, a link whose inertia only matters through
//! its limb's sum). The layout finds them numerically: a QR factorisation with column
//! pivoting (faer) of the column-normalised regressor at seeded random states in the
//! ranges; the first r pivots, r the numerical rank (|R_kk| > `RANK_TOLERANCE`·|R_00|),
//! are the base columns, the others are W_2 = W_1·K with K = R_11⁻¹·R_12 (unscaled), and
//! the identifiable combinations are β = θ_1 + K·θ_2.

use crate::dense::{self, Matrix};
use crate::error::IdentificationError;
use crate::trajectory::State;
use parakin_kernel::{Mechanism, Role};
use parakin_runtime::{DriveModel, DriveSet, SplitMix64};

/// |R_kk| ≤ RANK_TOLERANCE·|R_00| (column-normalised) marks a dependent column.
pub const RANK_TOLERANCE: f64 = 1e-9;

/// The columns of the joint-space problem and its base parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct ColumnLayout {
    /// Name of every column: π's names, then `#i.rotor_inertia`, `#i.viscous_damping`,
    /// `#i.coulomb_friction` per position drive (1-based actuator numbers).
    pub names: Vec<String>,
    /// Number of inertial parameters P (the first P columns).
    pub inertial: usize,
    /// The actuators with friction columns in the joint space (position drives).
    pub friction_drives: Vec<usize>,
    /// The force drives, identified from their own motor equation.
    pub force_drives: Vec<usize>,
    /// The base columns, in pivot order.
    pub base: Vec<usize>,
    /// The dependent columns.
    pub dependent: Vec<usize>,
    /// K (base × dependent, row-major): W[:, dependent] = W[:, base]·K.
    pub combination: Vec<Vec<f64>>,
}

impl ColumnLayout {
    /// Row `b` of K (one coefficient per dependent column), or an error naming `b`.
    fn combination_row(&self, b: usize) -> Result<&[f64], IdentificationError> {
        match self.combination.get(b) {
            Some(row) if row.len() == self.dependent.len() => Ok(row),
            Some(row) => Err(IdentificationError::Length {
                what: "a row of the layout's combination K (one per dependent column)",
                expected: self.dependent.len(),
                found: row.len(),
            }),
            None => Err(IdentificationError::Index {
                what: "the layout's base parameter",
                index: b,
                len: self.combination.len(),
            }),
        }
    }

    /// K·`theta`[dependent] of base parameter `b`: what its dependent columns add to it.
    pub(crate) fn absorbed(&self, b: usize, theta: &[f64]) -> Result<f64, IdentificationError> {
        self.dependent
            .iter()
            .zip(self.combination_row(b)?)
            .map(|(&dep, k)| Ok(k * value(theta, dep, "a dependent column's value")?))
            .sum()
    }

    /// The base parameters β = θ_base + K·θ_dependent of full column values `theta`.
    pub fn base_values(&self, theta: &[f64]) -> Result<Vec<f64>, IdentificationError> {
        self.base
            .iter()
            .enumerate()
            .map(|(b, &column)| {
                Ok(value(theta, column, "a base column's value")? + self.absorbed(b, theta)?)
            })
            .collect()
    }

    /// A readable name of base parameter `b`: its own column plus the dependent columns it
    /// absorbs (coefficients ≥ 1e-12 in magnitude).
    pub fn base_name(&self, b: usize) -> Result<String, IdentificationError> {
        let name = |column: usize| {
            self.names.get(column).ok_or(IdentificationError::Index {
                what: "the layout's column",
                index: column,
                len: self.names.len(),
            })
        };
        let column = *self.base.get(b).ok_or(IdentificationError::Index {
            what: "the layout's base parameter",
            index: b,
            len: self.base.len(),
        })?;
        let mut out = name(column)?.clone();
        for (&dep, &k) in self.dependent.iter().zip(self.combination_row(b)?) {
            if k.abs() >= 1e-12 {
                out.push_str(&format!(
                    " {} {:.6}·{}",
                    if k < 0.0 { "−" } else { "+" },
                    k.abs(),
                    name(dep)?
                ));
            }
        }
        Ok(out)
    }

    /// Number of columns.
    pub fn len(&self) -> usize {
        self.names.len()
    }

    /// Whether there are no columns.
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }
}

/// 10⁻³ of the mean of the non-zero |values| (10⁻³ where all are 0): the scale that
/// metrics relative to each value's own size give a value that is 0 or nearly so.
pub(super) fn relative_floor(values: &[f64]) -> f64 {
    let nonzero: Vec<f64> = values
        .iter()
        .map(|v| v.abs())
        .filter(|v| *v > 0.0)
        .collect();
    1e-3 * nonzero.iter().sum::<f64>() / nonzero.len().max(1) as f64
}

/// `values[index]`, or an error naming `what`.
pub(super) fn value(
    values: &[f64],
    index: usize,
    what: &'static str,
) -> Result<f64, IdentificationError> {
    values
        .get(index)
        .copied()
        .ok_or(IdentificationError::Index {
            what,
            index,
            len: values.len(),
        })
}

/// The joint-space rows at one instant (N rows of [`ColumnLayout::len`] columns): Y(q, q̇,
/// q̈), then J_r,iᵀ/K_f,i·φ_i per friction drive, φ_i = (θ̈m, θ̇m, c) from the motor
/// acceleration and velocity of drive i and its Coulomb column c (tanh(θ̇m/v_c) along a
/// planned motion, its low-passed measured value along a recorded one, see
/// [`super::EstimatedMotion::coulomb`]).
pub fn joint_rows<M: Mechanism<N, A, P>, const N: usize, const A: usize, const P: usize>(
    s: &State<N>,
    motor_velocity: &[f64; A],
    motor_acceleration: &[f64; A],
    coulomb: &[f64; A],
    drives: &DriveSet<A>,
    layout: &ColumnLayout,
) -> Result<Vec<Vec<f64>>, IdentificationError> {
    let mut y = [[0.0; P]; N];
    M::inverse_dynamics_regressor(&s.q, &s.qd, &s.qdd, &mut y);
    let mut jacobian = [[0.0; N]; A];
    M::actuator_jacobian(&s.q, &mut jacobian);
    let kf = drives.torque_per_force();
    let mut rows = y.map(|y| {
        let mut row = Vec::with_capacity(layout.len());
        row.extend_from_slice(&y);
        row
    });
    for &i in &layout.friction_drives {
        let (Some(&a), Some(&v), Some(&c), Some(jacobian), Some(&kf)) = (
            motor_acceleration.get(i),
            motor_velocity.get(i),
            coulomb.get(i),
            jacobian.get(i),
            kf.get(i),
        ) else {
            return Err(IdentificationError::Index {
                what: "the layout's friction drive",
                index: i,
                len: A,
            });
        };
        let phi = [a, v, c];
        for (row, j) in rows.iter_mut().zip(jacobian) {
            row.extend(phi.iter().map(|p| j / kf * p));
        }
    }
    Ok(Vec::from(rows))
}

/// The Coulomb column tanh(θ̇m/v_c) of every drive at motor velocities `motor_velocity`
/// ([`DriveModel::friction_regressor`]'s third column).
pub fn coulomb_column<const A: usize>(
    motor_velocity: &[f64; A],
    coulomb_velocity: f64,
) -> [f64; A] {
    motor_velocity.map(|w| DriveModel::friction_regressor(w, 0.0, coulomb_velocity)[2])
}

/// The motor velocity θ̇m = L̇/r and acceleration θ̈m = L̈/r of every drive along the rigid
/// motion `s` (L̇ = J_r·q̇, L̈ = J_r·q̈ + J̇_r·q̇): the drive-side motion when the drivetrain
/// does not deflect, what the excitation search and the layout's random states assume.
pub fn motor_motion<M: Mechanism<N, A, P>, const N: usize, const A: usize, const P: usize>(
    s: &State<N>,
    drives: &DriveSet<A>,
) -> ([f64; A], [f64; A]) {
    let mut jacobian = [[0.0; N]; A];
    let mut rate = [0.0; A];
    M::actuator_jacobian(&s.q, &mut jacobian);
    M::actuator_jacobian_rate_times_qd(&s.q, &s.qd, &mut rate);
    let r = drives.output_per_motor_radian();
    let mut velocity = [0.0; A];
    let mut acceleration = [0.0; A];
    let motor = velocity.iter_mut().zip(&mut acceleration);
    for ((v, a), ((j, rate), r)) in motor.zip(jacobian.iter().zip(&rate).zip(r)) {
        *v = j.iter().zip(&s.qd).map(|(a, b)| a * b).sum::<f64>() / r;
        *a = (j.iter().zip(&s.qdd).map(|(a, b)| a * b).sum::<f64>() + rate) / r;
    }
    (velocity, acceleration)
}

/// The column layout of mechanism `M` with drives `drives`: the base parameters from the
/// regressor at `states` seeded random states (q uniform in the ranges, q̇ in ±0.5, q̈ in
/// ±1, motor motion from the rigid motion).
pub fn layout<M: Mechanism<N, A, P>, const N: usize, const A: usize, const P: usize>(
    drives: &DriveSet<A>,
    coulomb_velocity: f64,
    states: usize,
    seed: u64,
) -> Result<ColumnLayout, IdentificationError> {
    let with_role = |role: Role| -> Vec<usize> {
        M::ROLES
            .iter()
            .enumerate()
            .filter(|&(i, r)| *r == role && drives.model(i).is_some())
            .map(|(i, _)| i)
            .collect()
    };
    let friction_drives = with_role(Role::Position);
    let force_drives = with_role(Role::Force);
    let mut names: Vec<String> = M::PARAMETER_NAMES.iter().map(|s| s.to_string()).collect();
    for &i in &friction_drives {
        for what in ["rotor_inertia", "viscous_damping", "coulomb_friction"] {
            names.push(format!("#{}.{what}", i + 1));
        }
    }
    let mut layout = ColumnLayout {
        names,
        inertial: P,
        friction_drives,
        force_drives,
        base: Vec::new(),
        dependent: Vec::new(),
        combination: Vec::new(),
    };
    let columns = layout.len();
    if states * N == 0 || columns == 0 {
        return Err(IdentificationError::Rank { rank: 0 });
    }
    let mut rng = SplitMix64::new(seed);
    // w is (states·N) × columns: k < states, r < N and c < columns, every row of
    // joint_rows holding the layout's columns.
    let mut w = Matrix::zeros(states * N, columns);
    for k in 0..states {
        let s = State {
            q: M::RANGES.map(|[lo, hi]| lo + (hi - lo) * rng.uniform()),
            qd: core::array::from_fn(|_| rng.uniform() - 0.5),
            qdd: core::array::from_fn(|_| 2.0 * rng.uniform() - 1.0),
        };
        let (v, a) = motor_motion::<M, N, A, P>(&s, drives);
        let c = coulomb_column(&v, coulomb_velocity);
        let rows = joint_rows::<M, N, A, P>(&s, &v, &a, &c, drives, &layout)?;
        for (r, row) in (0..N).zip(&rows) {
            for (c, x) in (0..columns).zip(row) {
                w[(k * N + r, c)] = *x;
            }
        }
    }
    let norms: Vec<f64> = (0..columns)
        .map(|c| {
            let n = (0..w.nrows())
                .map(|r| w[(r, c)].powi(2))
                .sum::<f64>()
                .sqrt();
            if n > 0.0 { n } else { 1.0 }
        })
        .collect();
    for (c, norm) in norms.iter().enumerate() {
        for r in 0..w.nrows() {
            w[(r, c)] /= norm;
        }
    }
    let qr = dense::col_piv_qr(&w).map_err(IdentificationError::Solver)?;
    let r_factor = &qr.r;
    let forward = qr.forward.as_slice();
    // R is min(rows, columns) × columns (upper trapezoidal), w at least 1 × 1 (above):
    // its diagonal up to min(rows, columns), and rank + d < columns below.
    let diagonal = columns.min(w.nrows());
    let r00 = r_factor[(0, 0)].abs();
    let rank = (0..diagonal)
        .take_while(|&k| r_factor[(k, k)].abs() > RANK_TOLERANCE * r00)
        .count();
    if rank == 0 {
        return Err(IdentificationError::Rank { rank });
    }
    let Some((base, dependent)) = forward.split_at_checked(rank) else {
        return Err(IdentificationError::Rank { rank });
    };
    layout.base = base.to_vec();
    layout.dependent = dependent.to_vec();
    let norm = |column: usize| value(&norms, column, "a pivoted column's norm");
    // K̃ = R_11⁻¹·R_12 by back substitution, column d of it from its last row up, then
    // unscaled: K = D_1⁻¹·K̃·D_2.
    layout.combination = vec![Vec::with_capacity(dependent.len()); rank];
    for (d, &dep) in dependent.iter().enumerate() {
        // K̃[b][d] for b = rank − 1, rank − 2, …
        let mut upward: Vec<f64> = Vec::with_capacity(rank);
        for b in (0..rank).rev() {
            let v = upward
                .iter()
                .rev()
                .zip(b + 1..)
                .fold(r_factor[(b, rank + d)], |v, (k, c)| {
                    v - r_factor[(b, c)] * k
                });
            upward.push(v / r_factor[(b, b)]);
        }
        let column = layout
            .combination
            .iter_mut()
            .zip(base)
            .zip(upward.iter().rev());
        for ((row, &base), k) in column {
            row.push(k * norm(dep)? / norm(base)?);
        }
    }
    Ok(layout)
}

/// The 2-norm condition number σ_max/σ_min of `w` with its columns normalised to unit
/// length (faer's singular values); infinite when a column or σ_min is zero.
pub fn condition_number(w: &Matrix) -> Result<f64, IdentificationError> {
    let mut scaled = w.clone();
    for c in 0..w.ncols() {
        let n = (0..w.nrows())
            .map(|r| w[(r, c)].powi(2))
            .sum::<f64>()
            .sqrt();
        if !(n > 0.0) {
            return Ok(f64::INFINITY);
        }
        for r in 0..w.nrows() {
            scaled[(r, c)] /= n;
        }
    }
    let sigma = dense::singular_values(&scaled).map_err(IdentificationError::Solver)?;
    let max = sigma.first().copied().unwrap_or(0.0);
    let min = sigma.last().copied().unwrap_or(0.0);
    Ok(if min > 0.0 { max / min } else { f64::INFINITY })
}

/// A solved least-squares problem W·x ≈ b.
#[derive(Debug, Clone, PartialEq)]
pub struct Fit {
    /// The estimate x̂.
    pub values: Vec<f64>,
    /// Its standard deviations √diag(s²·(WᵀW)⁻¹), s² = ‖b − W·x̂‖²/(m − n), times
    /// √`variance_inflation`.
    pub standard_deviations: Vec<f64>,
    /// The residual b − W·x̂.
    pub residual: Vec<f64>,
    /// Condition number of W with normalised columns.
    pub condition_number: f64,
}

/// Solves W·x ≈ b by faer's QR with column pivoting (W of full column rank: the base
/// columns), with the standard deviations from faer's thin SVD of W. `variance_inflation`
/// (≥ 1) accounts for rows that are not independent (see the module doc of
/// `identification`).
pub fn solve(w: &Matrix, b: &[f64], variance_inflation: f64) -> Result<Fit, IdentificationError> {
    let (m, n) = (w.nrows(), w.ncols());
    if m <= n || b.len() != m {
        return Err(IdentificationError::Rank { rank: m.min(n) });
    }
    let values = dense::least_squares(w, b).map_err(IdentificationError::Solver)?;
    if values.len() != n {
        return Err(IdentificationError::Length {
            what: "the least-squares solution",
            expected: n,
            found: values.len(),
        });
    }
    let residual: Vec<f64> = b
        .iter()
        .enumerate()
        .map(|(i, b)| {
            b - values
                .iter()
                .enumerate()
                .map(|(j, v)| w[(i, j)] * v)
                .sum::<f64>()
        })
        .collect();
    let s2 = residual.iter().map(|r| r * r).sum::<f64>() / (m - n) as f64;
    let svd = dense::thin_svd(w).map_err(IdentificationError::Solver)?;
    let (sigma, v) = (&svd.singular_values, &svd.v);
    let standard_deviations = (0..n)
        .map(|i| {
            let var: f64 = (0..n)
                .map(|k| match sigma.get(k) {
                    Some(&s) if s > 0.0 => (v[(i, k)] / s).powi(2),
                    _ => f64::INFINITY,
                })
                .sum();
            (s2 * var * variance_inflation.max(1.0)).sqrt()
        })
        .collect();
    Ok(Fit {
        values,
        standard_deviations,
        residual,
        condition_number: condition_number(w)?,
    })
}
