//! Steps 4 and 6 of the identification: the stacked least-squares problem over a motion,
//! weighted and solved with the spec's values as a prior ([`identify`] → [`Identified`]);
//! the column values of a model ([`column_values`], [`full_parameters`]), the drive forces
//! it predicts and its prediction error on a motion ([`prediction_error`]).

use super::motion::{EstimatedMotion, Instant};
use super::options::Options;
use super::regression::{self, ColumnLayout, Fit};
use crate::dense::{self, Matrix};
use crate::error::IdentificationError;
use parakin_kernel::{Mechanism, Role};
use parakin_runtime::DriveSet;

/// The joint-space rows of one instant (N, all columns of the layout) and J_r there.
type InstantRows<const N: usize, const A: usize> = (Vec<Vec<f64>>, [[f64; N]; A]);

/// The joint-space rows of one instant and J_r there.
fn instant<M: Mechanism<N, A, P>, const N: usize, const A: usize, const P: usize>(
    at: &Instant<'_, N, A>,
    layout: &ColumnLayout,
    drives: &DriveSet<A>,
) -> Result<InstantRows<N, A>, IdentificationError> {
    let s = at.state;
    let rows = regression::joint_rows::<M, N, A, P>(
        s,
        at.motor_velocity,
        at.motor_acceleration,
        at.coulomb,
        drives,
        layout,
    )?;
    let mut jacobian = [[0.0; N]; A];
    M::actuator_jacobian(&s.q, &mut jacobian);
    Ok((rows, jacobian))
}

/// J_rᵀ·f over the actuators i that `include` accepts: Σ_i J_r,i·f_i, each coordinate
/// summed in actuator order from −0.0 as [`Iterator::sum`] does.
fn transposed_times<const N: usize, const A: usize>(
    jacobian: &[[f64; N]; A],
    force: &[f64; A],
    include: impl Fn(usize) -> bool,
) -> [f64; N] {
    let mut out = [-0.0; N];
    for (i, (row, f)) in jacobian.iter().zip(force).enumerate() {
        if include(i) {
            for (out, j) in out.iter_mut().zip(row) {
                *out += j * f;
            }
        }
    }
    out
}

/// The joint-space problem over `motion`: all columns of the layout (rows N per instant)
/// and the right-hand side J_rᵀ·f.
fn joint_problem<M: Mechanism<N, A, P>, const N: usize, const A: usize, const P: usize>(
    motion: &EstimatedMotion<N, A>,
    layout: &ColumnLayout,
    drives: &DriveSet<A>,
) -> Result<(Vec<Vec<f64>>, Vec<f64>), IdentificationError> {
    let mut w = Vec::with_capacity(motion.times.len() * N);
    let mut b = Vec::with_capacity(motion.times.len() * N);
    for k in motion.instants()? {
        let (rows, jacobian) = instant::<M, N, A, P>(&k, layout, drives)?;
        w.extend(rows);
        b.extend(transposed_times(&jacobian, k.force, |_| true));
    }
    Ok((w, b))
}

/// The motor-equation problem of force drive `i`: rows φ_i, right-hand side τm − K_f·f.
fn motor_problem<const N: usize, const A: usize>(
    motion: &EstimatedMotion<N, A>,
    i: usize,
    drives: &DriveSet<A>,
) -> Result<(Vec<Vec<f64>>, Vec<f64>), IdentificationError> {
    let outside = IdentificationError::Index {
        what: "the layout's force drive",
        index: i,
        len: A,
    };
    let kf = *drives
        .torque_per_force()
        .get(i)
        .ok_or_else(|| outside.clone())?;
    let mut rows = Vec::with_capacity(motion.times.len());
    let mut b = Vec::with_capacity(motion.times.len());
    for k in motion.instants()? {
        let at = |v: &[f64; A]| v.get(i).copied().ok_or_else(|| outside.clone());
        rows.push(vec![
            at(k.motor_acceleration)?,
            at(k.motor_velocity)?,
            at(k.coulomb)?,
        ]);
        b.push(at(k.torque)? - kf * at(k.force)?);
    }
    Ok((rows, b))
}

/// The identified model.
#[derive(Debug, Clone, PartialEq)]
pub struct Identified {
    /// The joint-space fit: the base parameters, in the layout's base order.
    pub base: Fit,
    /// Per force drive (actuator index), the fit of (J_m, B_m, F_c).
    pub force_drive_friction: Vec<(usize, Fit)>,
    /// The weight of the rows of each coordinate (1/σ of the first solve's residual).
    pub weights: Vec<f64>,
    /// The information of the base parameters, W_bᵀ·W_b of the weighted base regressor
    /// (base × base, row-major): how much a change δβ costs the fit, δβᵀ·(W_bᵀ·W_b)·δβ.
    pub information: Vec<Vec<f64>>,
}

/// The matrix of `rows` (all columns of a problem) restricted to `columns`, row r weighted
/// by the r-th of `weights`.
fn matrix(
    rows: &[Vec<f64>],
    columns: &[usize],
    weights: impl IntoIterator<Item = f64>,
) -> Result<Matrix, IdentificationError> {
    // w is rows × columns: r < rows.len(), c < columns.len().
    let mut w = Matrix::zeros(rows.len(), columns.len());
    let mut weights = weights.into_iter();
    for (r, row) in rows.iter().enumerate() {
        let weight = weights.next().ok_or(IdentificationError::Length {
            what: "the row weights",
            expected: rows.len(),
            found: r,
        })?;
        for (c, &column) in columns.iter().enumerate() {
            w[(r, c)] = regression::value(row, column, "a column of a regressor row")? * weight;
        }
    }
    Ok(w)
}

/// The weighted rows `weighted`·β ≈ `b` with one row per base parameter appended,
/// √ν/s_b·β_b = √ν/s_b·β₀,b: the spec's values β₀ = `prior` as a Gaussian prior of standard
/// deviation s_b = ρ·max(|β₀,b|, f) (ρ = `relative`, f = `regression::relative_floor` of
/// β₀), the data's information divided by the rows' variance inflation ν.
///
/// The estimate is then the maximum a posteriori one, argmin ‖W·β − y‖²/ν + Σ_b
/// ((β_b − β₀,b)/s_b)²: a parameter the data determine to much better than s_b keeps the
/// data's value, one they barely see (the first moments of a slender leg along its axis,
/// σ ≈ 10× the value on the hexapod) stays near the spec's, which a body can have, where
/// the plain least squares left it at noise that no body can have and the projection onto
/// the consistent set then had to move the well-determined ones too. ρ = 0: no prior.
fn with_prior_rows(
    weighted: &Matrix,
    b: &[f64],
    prior: &[f64],
    relative: f64,
    inflation: f64,
) -> Result<(Matrix, Vec<f64>), IdentificationError> {
    let (m, n) = (weighted.nrows(), weighted.ncols());
    if !(relative > 0.0) {
        return Ok((weighted.clone(), b.to_vec()));
    }
    if prior.len() != n {
        return Err(IdentificationError::Length {
            what: "the prior base parameters",
            expected: n,
            found: prior.len(),
        });
    }
    let floor = regression::relative_floor(prior);
    let mut rows = weighted.as_row_major().to_vec();
    let mut rhs = b.to_vec();
    for (c, &value) in prior.iter().enumerate() {
        let sigma = relative * value.abs().max(floor);
        let weight = inflation.max(1.0).sqrt() / sigma;
        rows.extend((0..n).map(|k| if k == c { weight } else { 0.0 }));
        rhs.push(weight * value);
    }
    let augmented = Matrix::from_row_major(m + n, n, rows).ok_or(IdentificationError::Length {
        what: "the rows with the prior's",
        expected: (m + n) * n,
        found: weighted.as_row_major().len() + n * n,
    })?;
    Ok((augmented, rhs))
}

/// Solves the identification over `motion` (see the module doc), with the spec's base
/// parameters `prior` as the prior of [`Options::prior_relative`].
pub fn identify<M: Mechanism<N, A, P>, const N: usize, const A: usize, const P: usize>(
    motion: &EstimatedMotion<N, A>,
    layout: &ColumnLayout,
    drives: &DriveSet<A>,
    prior: &[f64],
    options: &Options,
) -> Result<Identified, IdentificationError> {
    let inflation = (1.0 / (2.0 * motion.cutoff * options.row_step)).max(1.0);
    let (w, b) = joint_problem::<M, N, A, P>(motion, layout, drives)?;
    let unweighted = || std::iter::repeat(1.0);
    let first = regression::solve(&matrix(&w, &layout.base, unweighted())?, &b, inflation)?;
    let weights: Vec<f64> = (0..N)
        .map(|j| {
            let (sum, count) = first
                .residual
                .iter()
                .skip(j)
                .step_by(N)
                .fold((0.0, 0usize), |(s, c), r| (s + r * r, c + 1));
            let sigma = (sum / count.max(1) as f64).sqrt();
            if sigma > 0.0 { 1.0 / sigma } else { 1.0 }
        })
        .collect();
    // Row r is of coordinate r mod N.
    let row_weights = || weights.iter().copied().cycle();
    let weighted_b: Vec<f64> = b.iter().zip(row_weights()).map(|(v, w)| v * w).collect();
    let weighted = matrix(&w, &layout.base, row_weights())?;
    let (with_prior, with_prior_b) = with_prior_rows(
        &weighted,
        &weighted_b,
        prior,
        options.prior_relative,
        inflation,
    )?;
    let mut base = regression::solve(&with_prior, &with_prior_b, inflation)?;
    // The data's own conditioning, which the prior's rows would hide.
    base.condition_number = regression::condition_number(&weighted)?;
    let gram = dense::gram(&weighted).map_err(IdentificationError::Solver)?;
    let information = (0..gram.nrows())
        .map(|r| (0..gram.ncols()).map(|c| gram[(r, c)]).collect())
        .collect();
    let mut force_drive_friction = Vec::new();
    for &i in &layout.force_drives {
        let (rows, rhs) = motor_problem(motion, i, drives)?;
        let fit = regression::solve(&matrix(&rows, &[0, 1, 2], unweighted())?, &rhs, inflation)?;
        force_drive_friction.push((i, fit));
    }
    Ok(Identified {
        base,
        force_drive_friction,
        weights,
        information,
    })
}

/// A full π (and joint-space drive columns) consistent with the identified base
/// parameters: the dependent columns at `prior` (the spec's values), the base columns
/// β̂ − K·θ_prior,dependent. Y·π̂ + friction = W_base·β̂ at every motion.
pub fn full_parameters(
    layout: &ColumnLayout,
    identified: &Identified,
    prior: &[f64],
) -> Result<Vec<f64>, IdentificationError> {
    let values = &identified.base.values;
    if values.len() != layout.base.len() {
        return Err(IdentificationError::Length {
            what: "the identified base parameters (one per base column)",
            expected: layout.base.len(),
            found: values.len(),
        });
    }
    let mut theta = prior.to_vec();
    for (b, (&column, value)) in layout.base.iter().zip(values).enumerate() {
        let absorbed = layout.absorbed(b, prior)?;
        let len = theta.len();
        *theta.get_mut(column).ok_or(IdentificationError::Index {
            what: "the layout's base column in the prior values",
            index: column,
            len,
        })? = value - absorbed;
    }
    Ok(theta)
}

/// The columns' values of a model: π, then (J_m, B_m, F_c) of each friction drive.
pub fn column_values<const A: usize, const P: usize>(
    layout: &ColumnLayout,
    parameters: &[f64; P],
    drives: &DriveSet<A>,
) -> Vec<f64> {
    let mut theta = parameters.to_vec();
    for &i in &layout.friction_drives {
        theta.extend(
            drives
                .model(i)
                .map_or([0.0; 3], |m| m.friction_parameters()),
        );
    }
    theta
}

/// The forces of every drive a model predicts along `motion`: the force drives' as
/// measured, and the position drives' as their current estimates should read them,
///
/// ```text
///     f̂_nr = J_nrᵀ⁻¹·(W·θ − J_Rᵀ·f_R),
/// ```
///
/// W the joint-space rows (Y, then the position drives' own motor columns, which the
/// current estimate includes), θ the model's column values, J_nr and J_R the rows of J_r of
/// the position and force drives. `None` at an instant where J_nr is singular.
pub fn predicted_drive_forces<
    M: Mechanism<N, A, P>,
    const N: usize,
    const A: usize,
    const P: usize,
>(
    motion: &EstimatedMotion<N, A>,
    layout: &ColumnLayout,
    drives: &DriveSet<A>,
    theta: &[f64],
) -> Result<Vec<Option<[f64; A]>>, IdentificationError> {
    let is_position = |i: usize| M::ROLES.get(i) == Some(&Role::Position);
    let positions = (0..A).filter(|&i| is_position(i)).count();
    if positions != N {
        return Err(IdentificationError::Length {
            what: "the position drives (J_nr is square)",
            expected: N,
            found: positions,
        });
    }
    motion
        .instants()?
        .map(|k| {
            let (rows, jacobian) = instant::<M, N, A, P>(&k, layout, drives)?;
            let redundant = transposed_times(&jacobian, k.force, |i| !is_position(i));
            let rhs: Vec<f64> = rows
                .iter()
                .zip(&redundant)
                .map(|(row, redundant)| {
                    row.iter().zip(theta).map(|(w, t)| w * t).sum::<f64>() - redundant
                })
                .collect();
            // J_nrᵀ, N × N: column c the row of J_r of the c-th position drive.
            let mut jnr_t = Matrix::zeros(N, N);
            let position_rows = jacobian.iter().enumerate().filter(|&(i, _)| is_position(i));
            for (c, (_, row)) in position_rows.enumerate() {
                for (r, &x) in row.iter().enumerate() {
                    jnr_t[(r, c)] = x;
                }
            }
            let Some(forces) =
                dense::lu_solve(&jnr_t, &rhs).map_err(IdentificationError::Solver)?
            else {
                return Ok(None);
            };
            let mut out = *k.force;
            let position_drives = out.iter_mut().enumerate().filter(|&(i, _)| is_position(i));
            for ((_, out), force) in position_drives.zip(forces.iter()) {
                *out = *force;
            }
            Ok(Some(out))
        })
        .collect()
}

/// Prediction errors of a model on a motion.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PredictionError {
    /// RMS of J_rᵀ·f − (Y·π + drive terms) over instants and coordinates (N and N·m).
    pub joint_rms: f64,
    /// That RMS over the RMS of J_rᵀ·f.
    pub joint_relative: f64,
    /// RMS of the motor torque of the force drives, τm − (K_f·f + φ·θ), N·m.
    pub force_drive_torque_rms: f64,
    /// That RMS over the RMS of τm.
    pub force_drive_torque_relative: f64,
}

/// The prediction error of the model with column values `theta` (all columns of the
/// layout) and force-drive values `force_drive` ((J_m, B_m, F_c) per force drive) on
/// `motion`.
pub fn prediction_error<M: Mechanism<N, A, P>, const N: usize, const A: usize, const P: usize>(
    motion: &EstimatedMotion<N, A>,
    layout: &ColumnLayout,
    drives: &DriveSet<A>,
    theta: &[f64],
    force_drive: &[[f64; 3]],
) -> Result<PredictionError, IdentificationError> {
    let rms = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len().max(1) as f64).sqrt();
    let (w, b) = joint_problem::<M, N, A, P>(motion, layout, drives)?;
    let error: Vec<f64> = w
        .iter()
        .zip(&b)
        .map(|(row, v)| v - row.iter().zip(theta).map(|(a, t)| a * t).sum::<f64>())
        .collect();
    let mut torque_error = Vec::new();
    let mut torque = Vec::new();
    for (&i, values) in layout.force_drives.iter().zip(force_drive) {
        let (rows, rhs) = motor_problem(motion, i, drives)?;
        for (row, v) in rows.iter().zip(&rhs) {
            torque_error.push(v - row.iter().zip(values).map(|(a, t)| a * t).sum::<f64>());
        }
        // motor_problem checked i < A.
        torque.extend(motion.torque.iter().filter_map(|t| t.get(i)));
    }
    Ok(PredictionError {
        joint_rms: rms(&error),
        joint_relative: rms(&error) / rms(&b),
        force_drive_torque_rms: rms(&torque_error),
        force_drive_torque_relative: rms(&torque_error) / rms(&torque),
    })
}
