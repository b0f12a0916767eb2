//! The excitation: a finite Fourier series per coordinate (Swevers et al., 1997),
//!
//! ```text
//!     q_j(t) = q0_j + Σ_{k=1..K} a_jk·sin(k·ω·t) + b_jk·cos(k·ω·t),   ω = 2π/T,
//! ```
//!
//! periodic with period T, its derivatives exact. Its coefficients are chosen by a seeded
//! random search followed by a coordinate search for the lowest condition number of the
//! stacked regressor of the base parameters (columns normalised to unit length, so the
//! figure does not depend on the units of the parameters) at evenly spaced instants of one
//! period. Every candidate is scaled per coordinate so that its largest excursion from q0
//! is `fill` times the distance from q0 to the nearer end of the coordinate's range: the
//! motion stays inside `M::RANGES`.

use super::regression::{ColumnLayout, condition_number, coulomb_column, joint_rows};
use crate::dense::Matrix;
use crate::error::IdentificationError;
use crate::trajectory::{State, Trajectory};
use parakin_kernel::Mechanism;
use parakin_runtime::{DriveSet, SplitMix64};

// `motor_motion` is the regression's (the rows' motor columns along a rigid motion), and
// keeps its public path here.
pub use super::regression::motor_motion;

/// A finite Fourier series in each of N coordinates.
#[derive(Debug, Clone, PartialEq)]
pub struct FourierTrajectory<const N: usize> {
    /// The centre q0.
    pub centre: [f64; N],
    /// The period T, s.
    pub period: f64,
    /// `sine[j][k]`: a_j,(k+1), rad or m.
    pub sine: [Vec<f64>; N],
    /// `cosine[j][k]`: b_j,(k+1), rad or m.
    pub cosine: [Vec<f64>; N],
}

impl<const N: usize> Trajectory<N> for FourierTrajectory<N> {
    fn sample(&self, t: f64) -> State<N> {
        let omega = 2.0 * core::f64::consts::PI / self.period;
        let mut state = State {
            q: self.centre,
            qd: [0.0; N],
            qdd: [0.0; N],
        };
        let coordinates = state.q.iter_mut().zip(&mut state.qd).zip(&mut state.qdd);
        for (((q, qd), qdd), (sine, cosine)) in coordinates.zip(self.sine.iter().zip(&self.cosine))
        {
            for (k, (a, b)) in sine.iter().zip(cosine).enumerate() {
                let w = (k + 1) as f64 * omega;
                let (s, c) = (w * t).sin_cos();
                *q += a * s + b * c;
                *qd += w * (a * c - b * s);
                *qdd -= w * w * (a * s + b * c);
            }
        }
        state
    }
}

/// How the excitation is searched for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExcitationOptions {
    /// Period T, s.
    pub period: f64,
    /// Harmonics K per coordinate.
    pub harmonics: usize,
    /// Largest excursion as a fraction of the distance from q0 to the range's nearer end.
    pub fill: f64,
    /// Random candidates drawn first.
    pub candidates: usize,
    /// Coordinate-search sweeps over all coefficients after the random search.
    pub sweeps: usize,
    /// Instants per period at which the regressor is stacked for the criterion.
    pub instants: usize,
    /// Seed of the search.
    pub seed: u64,
}

impl Default for ExcitationOptions {
    fn default() -> Self {
        Self {
            period: 8.0,
            harmonics: 4,
            fill: 0.7,
            candidates: 48,
            sweeps: 2,
            instants: 96,
            seed: 0x1de4,
        }
    }
}

/// The excitation found, with its criterion.
#[derive(Debug, Clone, PartialEq)]
pub struct Excitation<const N: usize> {
    /// The trajectory.
    pub trajectory: FourierTrajectory<N>,
    /// Condition number of the column-normalised stacked base regressor along it.
    pub condition_number: f64,
}

/// A uniform draw in [−1, 1).
fn symmetric(rng: &mut SplitMix64) -> f64 {
    2.0 * rng.uniform() - 1.0
}

/// The raw coefficients, scaled per coordinate to `fill` of the room in the range (the
/// excursion is measured on 8·K·`instants` points of one period).
fn scaled<M: Mechanism<N, A, P>, const N: usize, const A: usize, const P: usize>(
    raw: &[[Vec<f64>; 2]; N],
    options: &ExcitationOptions,
) -> FourierTrajectory<N> {
    let mut trajectory = FourierTrajectory {
        centre: M::HOME,
        period: options.period,
        sine: raw.each_ref().map(|[sine, _]| sine.clone()),
        cosine: raw.each_ref().map(|[_, cosine]| cosine.clone()),
    };
    let points = 8 * options.harmonics.max(1) * options.instants.max(1);
    let mut excursion = [0.0f64; N];
    for i in 0..points {
        let t = options.period * i as f64 / points as f64;
        let s = trajectory.sample(t);
        for ((excursion, q), home) in excursion.iter_mut().zip(&s.q).zip(&M::HOME) {
            *excursion = excursion.max((q - home).abs());
        }
    }
    let coefficients = trajectory.sine.iter_mut().zip(&mut trajectory.cosine);
    let coordinates = excursion.iter().zip(&M::RANGES).zip(&M::HOME);
    for ((sine, cosine), ((&excursion, &[lo, hi]), &home)) in coefficients.zip(coordinates) {
        let room = (home - lo).min(hi - home).max(0.0);
        let factor = if excursion > 0.0 {
            options.fill * room / excursion
        } else {
            0.0
        };
        for v in sine.iter_mut().chain(cosine.iter_mut()) {
            *v *= factor;
        }
    }
    trajectory
}

/// The criterion: the condition number of the column-normalised base regressor stacked at
/// `instants` instants of one period, at the desired motion.
fn criterion<M: Mechanism<N, A, P>, const N: usize, const A: usize, const P: usize>(
    trajectory: &FourierTrajectory<N>,
    layout: &ColumnLayout,
    drives: &DriveSet<A>,
    options: &ExcitationOptions,
    coulomb_velocity: f64,
) -> Result<f64, IdentificationError> {
    let instants = options.instants.max(1);
    let mut w = Matrix::zeros(instants * N, layout.base.len());
    for i in 0..instants {
        let t = options.period * i as f64 / instants as f64;
        let s = trajectory.sample(t);
        let (motor_velocity, motor_acceleration) = motor_motion::<M, N, A, P>(&s, drives);
        let full = joint_rows::<M, N, A, P>(
            &s,
            &motor_velocity,
            &motor_acceleration,
            &coulomb_column(&motor_velocity, coulomb_velocity),
            drives,
            layout,
        )?;
        // w is (instants·N) × base columns: i < instants, r < N, c < base columns.
        for (r, row) in (0..N).zip(&full) {
            for (c, &column) in layout.base.iter().enumerate() {
                w[(i * N + r, c)] = *row.get(column).ok_or(IdentificationError::Index {
                    what: "the layout's base column",
                    index: column,
                    len: row.len(),
                })?;
            }
        }
    }
    condition_number(&w)
}

/// Searches the excitation: `candidates` seeded random coefficient sets (a_jk, b_jk
/// uniform in ±1/k, then scaled into the ranges), the best of them refined by `sweeps`
/// sweeps of a coordinate search (each coefficient in turn tried at ±50 % and ±20 % of its
/// coordinate's largest coefficient, kept where the criterion falls).
// j < N, part < 2, h < k: every raw set here is [[Vec<f64>; 2]; N], each Vec the k
// coefficients drawn below.
#[allow(clippy::indexing_slicing)]
pub fn design<M: Mechanism<N, A, P>, const N: usize, const A: usize, const P: usize>(
    layout: &ColumnLayout,
    drives: &DriveSet<A>,
    options: &ExcitationOptions,
    coulomb_velocity: f64,
) -> Result<Excitation<N>, IdentificationError> {
    let k = options.harmonics.max(1);
    let mut rng = SplitMix64::new(options.seed);
    let mut best: Option<([[Vec<f64>; 2]; N], f64)> = None;
    for _ in 0..options.candidates.max(1) {
        let raw: [[Vec<f64>; 2]; N] = core::array::from_fn(|_| {
            [
                (0..k)
                    .map(|h| symmetric(&mut rng) / (h + 1) as f64)
                    .collect(),
                (0..k)
                    .map(|h| symmetric(&mut rng) / (h + 1) as f64)
                    .collect(),
            ]
        });
        let c = criterion::<M, N, A, P>(
            &scaled::<M, N, A, P>(&raw, options),
            layout,
            drives,
            options,
            coulomb_velocity,
        )?;
        if best.as_ref().is_none_or(|(_, b)| c < *b) {
            best = Some((raw, c));
        }
    }
    let (mut raw, mut cost) = best.ok_or(IdentificationError::Excitation {
        reason: "no candidate",
    })?;
    for _ in 0..options.sweeps {
        for j in 0..N {
            for part in 0..2 {
                for h in 0..k {
                    let largest = raw[j].iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
                    for step in [0.5, -0.5, 0.2, -0.2] {
                        let mut trial = raw.clone();
                        trial[j][part][h] += step * largest;
                        let c = criterion::<M, N, A, P>(
                            &scaled::<M, N, A, P>(&trial, options),
                            layout,
                            drives,
                            options,
                            coulomb_velocity,
                        )?;
                        if c < cost {
                            raw = trial;
                            cost = c;
                        }
                    }
                }
            }
        }
    }
    Ok(Excitation {
        trajectory: scaled::<M, N, A, P>(&raw, options),
        condition_number: cost,
    })
}
