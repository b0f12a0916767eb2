//! The coordination of the redundant drives with the position drives (paper 4.2, 5.2).
//!
//! The position drives' force errors e_d = F̂ − F_des (their current estimates, less the
//! torque their own inertia and friction take as the controller's model knows it) tell
//! how far the split of the plan is from what the plant needs. The coordination moves the
//! split by Δτ_R: the redundant drives carry Δτ_R more and the position drives −K_c·Δτ_R,
//! with K_c = J_nr⁻ᵀ·J_Rᵀ. The plan's
//!
//! ```text
//!     K_sync = (K_cᵀ·W_e·K_c + W_u)⁻¹·K_cᵀ·W_e
//! ```
//!
//! minimises ‖e₀ − K_c·Δτ_R‖²_{W_e} + ‖Δτ_R‖²_{W_u} for the position drives' error e₀
//! without correction: the position drives' remaining error against the redundant
//! drives' extra load. With W_u = W_e it is the least-squares split of the model error
//! over every drive, the smallest error vector that still delivers the generalised force
//! the plant needs; with W_u ≪ W_e (the paper's 1e-3) nearly all of e₀ goes onto the
//! redundant drives — with one redundant drive, all of it, the parasitic internal force
//! that Müller (ASME IDETC 2008) describes for model-based control of redundantly
//! actuated machines under model error.
//!
//! **The update** ([`super::CoordinationUpdate`]). e_d reacts to Δτ_R one sample later, and
//! through the position loops, so Δτ_R moves at a rate κ per period:
//! * the paper's `Integrating`: Δτ_R ← (1 − μ)·Δτ_R + κ·λ·K_sync·e_d, which rests where
//!   K_cᵀ·W_e·e_d = 0 (the leak μ aside): the unregularised least squares, whatever W_u;
//! * `Tracking` (the synthesised default): Δτ_R ← Δτ_R + κ·λ·(K_sync·e₀ − Δτ_R) with
//!   e₀ = e_d + K_c·Δτ_R, which rests at the minimiser above, so W_u means what it says.
//!
//! λ = 1 (strategy 3) or the network's weights (strategy 5, trained online on ½·‖e_d‖²
//! with ∂e_d/∂Δτ_R = −K_c).
//!
//! **Unknown friction.** Where the drive model does not know a position drive's Coulomb
//! friction F_c, the current estimate carries it and the limb force does not:
//! e_d = e + (F_c/K_f)·s with s = tanh(ω/v_c), a bias that no redistribution removes and
//! that flips at every reversal. The coordination estimates ĉ = F_c/K_f per drive from
//! those flips — the least-mean-squares fit of the high-passed e_d on the high-passed s,
//! ĉ ← ĉ + γ·Δs·(Δe − ĉ·Δs), with Δx = x − x̄ and x̄ the low-pass of rate
//! `FRICTION_HIGH_PASS` — which the smooth model error barely enters, and uses
//! e_d − ĉ·s (γ = [`super::ControlConfig::friction_adaptation`], 0 in the paper's rule).

use super::config::{ControlConfig, CoordinationUpdate};
use super::force::{ERROR_MEAN_RATE, diverged};
use super::friction::CoulombEstimate;
use super::servo::{Axis, DriveInput, limit};
use crate::guard::{GuardConfig, GuardCounts, Screened, bump};
use crate::measurement::Measurement;
use crate::network::Network;
use crate::plan::Plan;
use crate::rng::SplitMix64;

/// The coordination's state: the correction Δτ_R and the network of its weights.
#[derive(Debug, Clone)]
pub(super) struct Coordinator<const N: usize, const R: usize> {
    /// Δτ_R, the correction of the redundant forces.
    pub correction: [f64; R],
    network: Network<N, 10, R>,
    lambda: [f64; R],
    pending: Option<[f64; R]>,
    /// Whether the network fell back to fixed weights.
    pub fallback: bool,
    /// Exponential mean square of the network's error (divergence guard).
    error_ms: f64,
    /// The position drives' Coulomb friction as seen in e_d, estimated online where the
    /// drive model does not know it.
    friction: [CoulombEstimate; N],
}

impl<const N: usize, const R: usize> Coordinator<N, R> {
    /// No correction yet; the network drawn from `rng`.
    pub fn new(rng: &mut SplitMix64, learning_rate: f64, momentum: f64) -> Self {
        Self {
            correction: [0.0; R],
            network: Network::new(rng, learning_rate, momentum),
            lambda: [1.0; R],
            pending: None,
            fallback: false,
            error_ms: 0.0,
            friction: [CoulombEstimate::default(); N],
        }
    }

    /// The largest absolute weight of the network.
    pub fn max_abs_weight(&self) -> f64 {
        self.network.max_abs_weight()
    }

    /// Holds Δτ_R and does not learn across a rejected sample.
    pub fn skip(&mut self) {
        self.pending = None;
    }

    /// Lets the correction decay by the factor `keep` per period (the watchdog's safe
    /// law).
    pub fn relax(&mut self, keep: f64) {
        for c in self.correction.iter_mut() {
            *c *= keep;
        }
        self.pending = None;
    }

    /// Updates Δτ_R from the position drives' errors; `bounds[j]` bounds branch j's
    /// correction, `networked` weights the steps by the network's λ.
    #[allow(clippy::too_many_arguments)]
    pub fn update<const A: usize>(
        &mut self,
        networked: bool,
        config: &ControlConfig,
        position_axes: (&[usize; N], &[Axis; A]),
        bounds: &[f64; R],
        (plan, measurement, screened): (&Plan<N, A, R>, &Measurement<A>, &Screened<A>),
        guards: &GuardConfig<A>,
        counts: &mut GuardCounts,
    ) {
        let (position_index, axes) = position_axes;
        let mut e = [0.0; N];
        let drives = e.iter_mut().zip(position_index).zip(&mut self.friction);
        for ((ek, &i), friction) in drives {
            let input = DriveInput::of(plan, measurement, screened, guards, i);
            let (Some(input), Some(axis)) = (input, axes.get(i)) else {
                continue;
            };
            let d = &axis.drive;
            let s = d.coulomb_shape(&input, config.coulomb_velocity);
            let raw = input.measured_force - d.own_torque(&input, s) / d.kf - input.force;
            *ek = if config.known_friction || config.friction_adaptation == 0.0 {
                raw
            } else {
                friction.correct(raw, s, config.friction_adaptation)
            };
        }
        let target = match config.coordination_update {
            CoordinationUpdate::Integrating => e,
            CoordinationUpdate::Tracking => {
                // e₀ = e_d + K_c·Δτ_R: the position drives' error without the correction.
                let mut e0 = e;
                for (e0k, kc_row) in e0.iter_mut().zip(&plan.kc) {
                    *e0k += dot(kc_row, &self.correction);
                }
                e0
            }
        };
        let ksync_e: [f64; R] = plan.ksync.map(|row| dot(&row, &target));
        if networked && !self.fallback {
            let scale = config.network_error_scale;
            let e2: f64 = e.iter().map(|v| v * v).sum();
            self.error_ms += ERROR_MEAN_RATE * (e2 - self.error_ms);
            // Learn from the previous step's effect: E = ½‖e_d‖², ∂e_d/∂Δτ_R = −K_c, and the
            // previous step changed Δτ_R,j by κ·λ_j·(K_sync·e)_j. The sums over k run
            // row by row of K_c, from −0.0 as `Iterator::sum` does.
            if let Some(previous) = self.pending.take() {
                let mut de_dlambda = [-0.0; R];
                for (&ek, kc_row) in e.iter().zip(&plan.kc) {
                    for ((sum, &kc), &p) in de_dlambda.iter_mut().zip(kc_row).zip(&previous) {
                        *sum += ek / scale * -kc * p / scale;
                    }
                }
                let grad =
                    de_dlambda.map(|d| d * config.coordination_rate * config.network_lambda_max);
                self.network.learn(&grad);
            }
            if diverged(&mut self.network, self.error_ms, guards, counts) {
                // The fixed gains from now on: strategy 3's λ = 1.
                self.fallback = true;
                self.lambda = [1.0; R];
                self.pending = None;
            } else {
                let x = e.map(|ek| ek / scale);
                let y = self.network.forward(&x);
                self.lambda = y.map(|v| v * config.network_lambda_max);
                self.pending = Some(ksync_e);
            }
        }
        let steps = self.lambda.iter().zip(&ksync_e).zip(bounds);
        for (correction, ((&lambda, &ke), &bound)) in self.correction.iter_mut().zip(steps) {
            let updated = match config.coordination_update {
                CoordinationUpdate::Integrating => {
                    (1.0 - config.coordination_leak) * *correction
                        + config.coordination_rate * lambda * ke
                }
                CoordinationUpdate::Tracking => {
                    *correction + config.coordination_rate * lambda * (ke - *correction)
                }
            };
            let (limited, clamped) = limit(updated, bound);
            if clamped {
                bump(&mut counts.integrator_clamped);
            }
            // A non-finite update (a bad plan) leaves the correction where it was.
            if limited.is_finite() {
                *correction = limited;
            } else {
                bump(&mut counts.integrator_clamped);
            }
        }
    }
}

/// a·b.
pub(super) fn dot<const N: usize>(a: &[f64; N], b: &[f64; N]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}
