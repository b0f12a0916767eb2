//! From the measured samples to the motion: a zero-phase low-pass with exact derivatives,
//! and the configuration from the drive positions.
//!
//! **Low-pass.** The samples of a window of length T_w (n samples, spacing T_w/n) are
//! projected on the Fourier basis 1, cos(ω_m·τ), sin(ω_m·τ), ω_m = 2π·m/T_w,
//! m = 1..M, M = ⌊f_c·T_w⌋: the discrete orthogonality of that basis on equally spaced
//! samples (m < n/2) makes the projection the discrete Fourier transform truncated at
//! f_c — an ideal low-pass with zero phase, whose first and second derivatives are the
//! series' own, without any numerical differentiation. It is exact for a periodic signal
//! band-limited below f_c; a signal that is not periodic over the window rings near its
//! ends, so the rows of the regression leave out an `edge` at either end. Held commands
//! (constant over a control period) are sampled at the middle of their period, where the
//! mean of a zero-order hold sits.
//!
//! **Configuration.** The encoder reports the drive position x = r·θm + x₀, which differs
//! from the actuator coordinate L(q) by the drivetrain deflection F/k (the series damping's
//! share d·(ẋ − L̇)/k is neglected: the drivetrain moves with the limb up to the deflection
//! rate). With the measured force f: ℓ = x − f/k, and q solves L(q) = ℓ in the least-squares
//! sense (A ≥ N equations) by Gauss–Newton, q ← q + (J_rᵀ·J_r)⁻¹·J_rᵀ·(ℓ − L(q)), each
//! sample started from the previous one's solution.

use crate::error::IdentificationError;
use parakin_distribution::linalg::Cholesky;
use parakin_kernel::Mechanism;

/// The truncated Fourier series of one or more channels over a window.
#[derive(Debug, Clone, PartialEq)]
pub struct LowPass {
    /// Time of the first sample, s.
    pub start: f64,
    /// Window length T_w, s.
    pub window: f64,
    /// Harmonics kept, M.
    pub harmonics: usize,
    /// Samples n in the window: the length of every channel [`LowPass::project`] takes.
    pub samples: usize,
}

/// One channel's truncated Fourier series: the mean, then (cos, sin) coefficients per
/// harmonic.
#[derive(Debug, Clone, PartialEq)]
pub struct FourierSeries {
    mean: f64,
    cosine: Vec<f64>,
    sine: Vec<f64>,
}

impl FourierSeries {
    /// The variance of each harmonic, (a_m² + b_m²)/2, m = 1..M.
    pub fn harmonic_power(&self) -> impl Iterator<Item = f64> + '_ {
        self.cosine
            .iter()
            .zip(&self.sine)
            .map(|(a, b)| 0.5 * (a * a + b * b))
    }
}

impl LowPass {
    /// A low-pass with cut-off `cutoff` (Hz) over the window of `samples` equally spaced
    /// samples starting at `start` with spacing `dt`.
    pub fn new(
        start: f64,
        dt: f64,
        samples: usize,
        cutoff: f64,
    ) -> Result<Self, IdentificationError> {
        let window = dt * samples as f64;
        let harmonics = (cutoff * window).floor() as usize;
        if !(window > 0.0) || 2 * harmonics >= samples {
            return Err(IdentificationError::Signal {
                reason: "the cut-off must lie below the Nyquist frequency of the samples",
            });
        }
        Ok(Self {
            start,
            window,
            harmonics,
            samples,
        })
    }

    /// The series of each channel, `channels[c][k]` the sample k of channel c taken at
    /// `start + (k + offset)·dt` (offset 0.5 for a held command); every channel holds
    /// [`LowPass::samples`] samples (`what` names them in the error otherwise).
    pub fn project(
        &self,
        channels: &[Vec<f64>],
        offset: f64,
        what: &'static str,
    ) -> Result<Vec<FourierSeries>, IdentificationError> {
        let n = self.samples;
        if let Some(c) = channels.iter().find(|c| c.len() != n) {
            return Err(IdentificationError::Length {
                what,
                expected: n,
                found: c.len(),
            });
        }
        if channels.is_empty() {
            return Ok(Vec::new());
        }
        let dt = self.window / n.max(1) as f64;
        let omega = 2.0 * core::f64::consts::PI / self.window;
        // The sums of every harmonic m and channel c, [cos, sin] at m·channels + c.
        let mut sums = vec![[0.0; 2]; self.harmonics * channels.len()];
        let mut samples: Vec<core::slice::Iter<'_, f64>> =
            channels.iter().map(|c| c.iter()).collect();
        let mut x = vec![0.0; channels.len()];
        for k in 0..n {
            for (x, sample) in x.iter_mut().zip(&mut samples) {
                *x = sample.next().copied().unwrap_or(0.0);
            }
            // cos(mθ), sin(mθ) by the angle-addition recurrence from one sin_cos.
            let (s1, c1) = (omega * (k as f64 + offset) * dt).sin_cos();
            let (mut s, mut c) = (s1, c1);
            for harmonic in sums.chunks_exact_mut(channels.len()) {
                for (sum, &x) in harmonic.iter_mut().zip(&x) {
                    sum[0] += x * c;
                    sum[1] += x * s;
                }
                let next_c = c * c1 - s * s1;
                s = s * c1 + c * s1;
                c = next_c;
            }
        }
        let scale = 2.0 / n.max(1) as f64;
        Ok(channels
            .iter()
            .enumerate()
            .map(|(channel, samples)| {
                let harmonic = sums
                    .chunks_exact(channels.len())
                    .filter_map(|harmonic| harmonic.get(channel));
                FourierSeries {
                    mean: samples.iter().sum::<f64>() / n.max(1) as f64,
                    cosine: harmonic.clone().map(|sum| sum[0] * scale).collect(),
                    sine: harmonic.map(|sum| sum[1] * scale).collect(),
                }
            })
            .collect())
    }

    /// The value, first and second derivative of `series` at time `t`.
    pub fn evaluate(&self, series: &FourierSeries, t: f64) -> [f64; 3] {
        let omega = 2.0 * core::f64::consts::PI / self.window;
        let tau = t - self.start;
        let mut out = [series.mean, 0.0, 0.0];
        for (m, (&a, &b)) in series.cosine.iter().zip(&series.sine).enumerate() {
            let w = (m + 1) as f64 * omega;
            let (s, c) = (w * tau).sin_cos();
            out[0] += a * c + b * s;
            out[1] += w * (b * c - a * s);
            out[2] -= w * w * (a * c + b * s);
        }
        out
    }
}

/// Gauss–Newton iterations for L(q) = `lengths` from `guess` (at most 20, until the step
/// is below 1e-14 in every coordinate).
pub fn configuration<M: Mechanism<N, A, P>, const N: usize, const A: usize, const P: usize>(
    lengths: &[f64; A],
    guess: &[f64; N],
) -> Result<[f64; N], IdentificationError> {
    let mut q = *guess;
    for _ in 0..20 {
        let mut l = [0.0; A];
        let mut j = [[0.0; N]; A];
        M::actuator_coordinates(&q, &mut l);
        M::actuator_jacobian(&q, &mut j);
        let mut normal = [[0.0; N]; N];
        let mut rhs = [0.0; N];
        for ((length, l), j) in lengths.iter().zip(&l).zip(&j) {
            let e = length - l;
            for ((rhs, normal), &j_a) in rhs.iter_mut().zip(&mut normal).zip(j) {
                *rhs += j_a * e;
                for (normal, &j_b) in normal.iter_mut().zip(j) {
                    *normal += j_a * j_b;
                }
            }
        }
        let normal = Cholesky::factor(normal).map_err(|_| IdentificationError::Signal {
            reason: "the actuator Jacobian lost rank in the Gauss–Newton solve",
        })?;
        let mut step = rhs;
        normal.solve_in_place(&mut step);
        for (q, step) in q.iter_mut().zip(&step) {
            *q += step;
        }
        if step.iter().all(|s| s.abs() < 1e-14) {
            break;
        }
    }
    if q.iter().all(|v| v.is_finite()) {
        Ok(q)
    } else {
        Err(IdentificationError::Signal {
            reason: "the Gauss–Newton solve diverged",
        })
    }
}
