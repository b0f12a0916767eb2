//! The checks of a spec that need its dynamics, run after validation on the derived
//! kernels: a mechanism whose bodies may be massless (a carriage composing a planar joint)
//! must still have inertia in every coordinate, M(q_home, π_nominal) positive definite.
//!
//! Where it is not, the error names the coordinates that carry no inertia — those with a
//! weight of more than 10 % in an eigenvector of M whose eigenvalue is below
//! 1e-10·λ_max — located at their `[[coordinate]]` entries.

use crate::derive::KernelSet;
use crate::symbolic::{Inputs, Tape};
use parakin_model::{Mechanism, SpecError};

/// Relative size of an eigenvalue of M below which the mechanism has no inertia in that
/// direction.
const NULL_EIGENVALUE: f64 = 1e-10;
/// Weight of a coordinate in a null eigenvector above which it is named.
const NAMED_WEIGHT: f64 = 0.1;

/// Checks that M at home, with the spec's nominal inertial parameters, is positive
/// definite.
pub fn mass_matrix_at_home(m: &Mechanism, set: &KernelSet) -> Result<(), SpecError> {
    let n = m.dof();
    let Some(kernel) = set.kernel("mass_matrix") else {
        return Err(m.locations.error_at_coordinates(
            &[],
            "the derivation produced no mass matrix",
            "this is a parakin bug; please report it with the spec",
        ));
    };
    let home = m.home();
    let params: Vec<f64> = set.parameters.iter().map(|p| p.nominal).collect();
    let values = Tape::new(&set.graph, &kernel.exprs()).eval(&Inputs {
        q: &home,
        params: &params,
        ..Inputs::default()
    });
    // n ≥ 1 after validation; `chunks(0)` below would panic.
    if n == 0 || values.len() != n * n || values.iter().any(|v| !v.is_finite()) {
        return Err(m.locations.error_at_coordinates(
            &[],
            "the mass matrix at home is not finite",
            "check the spec's dimensions and inertias for huge or degenerate values",
        ));
    }
    let rows: Vec<Vec<f64>> = values.chunks(n).map(<[f64]>::to_vec).collect();
    let (eigenvalues, eigenvectors) = symmetric_eigen(rows);
    let largest = eigenvalues.iter().fold(0.0f64, |a, &l| a.max(l.abs()));
    let mut carry_none = vec![false; n];
    for (k, &lambda) in eigenvalues.iter().enumerate() {
        if lambda <= NULL_EIGENVALUE * largest || largest == 0.0 {
            for (i, flag) in carry_none.iter_mut().enumerate() {
                if weight(&eigenvectors, i, k) > NAMED_WEIGHT {
                    *flag = true;
                }
            }
        }
    }
    let named: Vec<usize> = (0..n)
        .filter(|&i| carry_none.get(i) == Some(&true))
        .collect();
    if named.is_empty() {
        return Ok(());
    }
    let names: Vec<String> = named
        .iter()
        .filter_map(|&i| m.coordinates.get(i))
        .map(|c| format!("`{}`", c.name))
        .collect();
    Err(m.locations.error_at_coordinates(
        &named,
        &format!(
            "the mass matrix at home is not positive definite: {} carr{} no inertia",
            names.join(", "),
            if named.len() == 1 { "ies" } else { "y" }
        ),
        "give a mass or inertia to a body or limb link that this coordinate moves \
         (massless bodies are allowed, but every coordinate must move some inertia)",
    ))
}

/// Smallest singular value of J_nr at home below which the spec is refused: the default
/// singularity threshold of the force distribution (`DistributionSettings`), so that a spec
/// that passes can be commanded at home.
const SINGULAR_AT_HOME: f64 = 1e-6;
/// Length of a limb at home below which it counts as zero, m.
const ZERO_LENGTH: f64 = 1e-9;

/// Checks the kinematics at home: every actuator coordinate finite, every limb of non-zero
/// length (its direction, and so its row of J_r, is undefined otherwise), and J_nr — the
/// rows of the position actuators — far from singular (smallest singular value at least
/// 1e-6, `SINGULAR_AT_HOME`), so that the position actuators can hold the home configuration.
///
/// The command line runs it on every spec it loads. The build API does not: the kernels of
/// a mechanism that is singular at home are still right (the code generator's oracle
/// mechanism is one), and the runtime refuses to command it there.
pub fn kinematics_at_home(m: &Mechanism, set: &KernelSet) -> Result<(), SpecError> {
    let n = m.dof();
    let na = m.actuators.len();
    let missing = || {
        m.locations.error_at_coordinates(
            &[],
            "the derivation produced no actuator kinematics",
            "this is a parakin bug; please report it with the spec",
        )
    };
    let home = m.home();
    let params: Vec<f64> = set.parameters.iter().map(|p| p.nominal).collect();
    let inputs = Inputs {
        q: &home,
        params: &params,
        ..Inputs::default()
    };
    let lengths = Tape::new(
        &set.graph,
        &set.kernel("actuator_coordinates")
            .ok_or_else(missing)?
            .exprs(),
    )
    .eval(&inputs);
    let jr = Tape::new(
        &set.graph,
        &set.kernel("actuator_jacobian").ok_or_else(missing)?.exprs(),
    )
    .eval(&inputs);
    if lengths.len() != na || jr.len() != na * n {
        return Err(missing());
    }
    let unknown: Vec<usize> = (0..na)
        .filter(|&i| !lengths.get(i).is_some_and(|l| l.is_finite()))
        .collect();
    if !unknown.is_empty() {
        return Err(m.locations.error_at_actuators(
            &unknown,
            "the actuator coordinates at home are not finite",
            "check the spec's dimensions for huge or degenerate values",
        ));
    }
    let short: Vec<usize> = m
        .actuators
        .iter()
        .enumerate()
        .filter(|(i, a)| {
            matches!(a.driven, parakin_model::Driven::Limb(_))
                && lengths.get(*i).is_some_and(|l| l.abs() < ZERO_LENGTH)
        })
        .map(|(i, _)| i)
        .collect();
    if let Some(&first) = short.first() {
        let limb = match m.actuators.get(first).map(|a| a.driven) {
            Some(parakin_model::Driven::Limb(l)) => m.limbs.get(l).map_or("?", |l| &l.name),
            _ => "?",
        };
        // The first one: each limb's diagnostic names it.
        return Err(m.locations.error_at_actuators(
            &[first],
            &format!(
                "limb `{limb}` of actuator #{} has zero length at home (its ends coincide), \
                 so its direction is undefined",
                first + 1
            ),
            "move the limb's `from` or `to` point, or the home configuration, so that its \
             two ends are apart",
        ));
    }
    let bad: Vec<usize> = (0..na)
        .filter(|&i| {
            jr.get(i * n..(i + 1) * n)
                .is_none_or(|row| row.iter().any(|x| !x.is_finite()))
        })
        .collect();
    if !bad.is_empty() {
        return Err(m.locations.error_at_actuators(
            &bad,
            "the actuator Jacobian at home is not finite",
            "check the spec's dimensions for huge or degenerate values",
        ));
    }
    let position: Vec<&[f64]> = m
        .actuators
        .iter()
        .enumerate()
        .filter(|(_, a)| a.role == parakin_model::Role::Position)
        .filter_map(|(i, _)| jr.get(i * n..(i + 1) * n))
        .collect();
    if position.len() != n {
        // Validation requires one position actuator per coordinate.
        return Ok(());
    }
    // J_nrᵀ·J_nr: its eigenvalues are the squared singular values of J_nr.
    let gram: Vec<Vec<f64>> = (0..n)
        .map(|i| {
            (0..n)
                .map(|j| {
                    position
                        .iter()
                        .map(|row| row.get(i).zip(row.get(j)).map_or(0.0, |(a, b)| a * b))
                        .sum()
                })
                .collect()
        })
        .collect();
    let (eigenvalues, eigenvectors) = symmetric_eigen(gram);
    let (smallest, k) =
        eigenvalues
            .iter()
            .enumerate()
            .fold(
                (f64::INFINITY, 0),
                |(s, k), (i, &l)| if l < s { (l, i) } else { (s, k) },
            );
    let sigma_min = smallest.max(0.0).sqrt();
    if sigma_min >= SINGULAR_AT_HOME {
        return Ok(());
    }
    let named: Vec<usize> = (0..n)
        .filter(|&i| {
            eigenvectors
                .get(i)
                .and_then(|v| v.get(k))
                .is_some_and(|w| w.abs() > NAMED_WEIGHT)
        })
        .collect();
    Err(m.locations.error_at_coordinates(
        &named,
        &format!(
            "the home configuration is singular: J_nr (the position actuators' rows of the \
             actuator Jacobian) has smallest singular value {sigma_min:e}, below \
             {SINGULAR_AT_HOME:e}"
        ),
        "the position actuators cannot hold or move the mechanism there; move `home` away \
         from the singularity or change the geometry",
    ))
}

/// |weight| of coordinate `i` in eigenvector `k` (the columns of `vectors`); 0 outside.
fn weight(vectors: &[Vec<f64>], i: usize, k: usize) -> f64 {
    vectors
        .get(i)
        .and_then(|v| v.get(k))
        .map_or(0.0, |w| w.abs())
}

/// Eigenvalues and eigenvectors (as the columns of the second result) of a symmetric
/// matrix, by cyclic Jacobi rotations: A ← Jᵀ·A·J with each rotation zeroing one
/// off-diagonal entry, until the off-diagonal mass is below 1e-30 of the total (at most
/// 100 sweeps; N is a mechanism's number of coordinates).
// `a` and `v` are n×n, built here or by the callers from n-vectors, and every index is
// below n: an invariant of the loops, whatever the spec says.
#[allow(clippy::indexing_slicing)]
fn symmetric_eigen(mut a: Vec<Vec<f64>>) -> (Vec<f64>, Vec<Vec<f64>>) {
    let n = a.len();
    let mut v: Vec<Vec<f64>> = (0..n)
        .map(|i| (0..n).map(|j| f64::from(u8::from(i == j))).collect())
        .collect();
    let total: f64 = a.iter().flatten().map(|x| x * x).sum();
    for _ in 0..100 {
        let off: f64 = (0..n)
            .flat_map(|i| (0..n).filter(move |&j| j != i).map(move |j| (i, j)))
            .map(|(i, j)| a[i][j] * a[i][j])
            .sum();
        if off <= 1e-30 * total {
            break;
        }
        for p in 0..n {
            for q in p + 1..n {
                if a[p][q] == 0.0 {
                    continue;
                }
                // The rotation angle that zeroes a[p][q]: tan 2φ = 2·a_pq/(a_qq − a_pp).
                let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..n {
                    let (akp, akq) = (a[k][p], a[k][q]);
                    a[k][p] = c * akp - s * akq;
                    a[k][q] = s * akp + c * akq;
                }
                for k in 0..n {
                    let (apk, aqk) = (a[p][k], a[q][k]);
                    a[p][k] = c * apk - s * aqk;
                    a[q][k] = s * apk + c * aqk;
                }
                for row in v.iter_mut() {
                    let (vp, vq) = (row[p], row[q]);
                    row[p] = c * vp - s * vq;
                    row[q] = s * vp + c * vq;
                }
            }
        }
    }
    ((0..n).map(|i| a[i][i]).collect(), v)
}

#[cfg(test)]
mod tests {
    use super::symmetric_eigen;

    #[test]
    fn jacobi_diagonalises_a_symmetric_matrix() {
        let a = vec![
            vec![4.0, 1.0, 0.5],
            vec![1.0, 3.0, 0.2],
            vec![0.5, 0.2, 1e-14],
        ];
        let (values, vectors) = symmetric_eigen(a.clone());
        for k in 0..3 {
            for i in 0..3 {
                let av: f64 = (0..3).map(|j| a[i][j] * vectors[j][k]).sum();
                assert!((av - values[k] * vectors[i][k]).abs() < 1e-12, "A·v = λ·v");
            }
        }
        let trace: f64 = values.iter().sum();
        assert!((trace - (4.0 + 3.0 + 1e-14)).abs() < 1e-12);
    }
}
