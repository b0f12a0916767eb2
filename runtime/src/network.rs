//! The back-propagation networks of the paper's Section 5: one hidden tanh layer, online
//! gradient descent with momentum (Δw ← −η·∂E/∂w + α·Δw), weights drawn uniformly from
//! [−0.5, 0.5] by a seeded generator.
//!
//! The gradient is normalised by 1 + ‖x‖² of the current input (normalised LMS). The
//! paper gives no input scaling; without the normalisation a step of the learning rate is
//! not bounded in the size of the inputs and the weights can run away in a long run.

use crate::rng::SplitMix64;
use parakin_kernel::math;

/// A network with `I` inputs, `H` tanh hidden units and `O` outputs g(v) = ½(1 + tanh v)
/// ∈ (0, 1), which the caller scales to its gains.
#[derive(Debug, Clone, Copy)]
pub struct Network<const I: usize, const H: usize, const O: usize> {
    hidden: [[f64; I]; H],
    output: [[f64; H]; O],
    hidden_momentum: [[f64; I]; H],
    output_momentum: [[f64; H]; O],
    /// Learning rate η.
    pub learning_rate: f64,
    /// Momentum (inertia) α.
    pub momentum: f64,
    // The last forward pass, kept for the backward pass.
    input: [f64; I],
    hidden_out: [f64; H],
    output_pre: [f64; O],
}

/// The output activation g(v) = ½(1 + tanh v).
fn squash(v: f64) -> f64 {
    0.5 * (1.0 + math::tanh(v))
}

impl<const I: usize, const H: usize, const O: usize> Network<I, H, O> {
    /// A network with weights uniform in [−0.5, 0.5] from `rng`.
    pub fn new(rng: &mut SplitMix64, learning_rate: f64, momentum: f64) -> Self {
        let mut draw = || rng.uniform() - 0.5;
        let hidden = core::array::from_fn(|_| core::array::from_fn(|_| draw()));
        let output = core::array::from_fn(|_| core::array::from_fn(|_| draw()));
        Self {
            hidden,
            output,
            hidden_momentum: [[0.0; I]; H],
            output_momentum: [[0.0; H]; O],
            learning_rate,
            momentum,
            input: [0.0; I],
            hidden_out: [0.0; H],
            output_pre: [0.0; O],
        }
    }

    /// The outputs g(W_o·tanh(W_h·x)) ∈ (0, 1) for input `x`; remembered for [`Self::learn`].
    pub fn forward(&mut self, x: &[f64; I]) -> [f64; O] {
        self.input = *x;
        for (h, row) in self.hidden_out.iter_mut().zip(&self.hidden) {
            *h = math::tanh(row.iter().zip(x).map(|(w, v)| w * v).sum::<f64>());
        }
        let mut y = [0.0; O];
        for ((pre, yo), row) in self.output_pre.iter_mut().zip(&mut y).zip(&self.output) {
            *pre = row.iter().zip(&self.hidden_out).map(|(w, h)| w * h).sum();
            *yo = squash(*pre);
        }
        y
    }

    /// One gradient step for ∂E/∂y (the cost's derivative with respect to the outputs of
    /// the last forward pass).
    pub fn learn(&mut self, d_cost_d_output: &[f64; O]) {
        let norm = 1.0 + self.input.iter().map(|v| v * v).sum::<f64>();
        let scale = self.learning_rate / norm;
        // δ_o = ∂E/∂y · g'(v), g'(v) = ½(1 − tanh² v)
        let mut delta_o = [0.0; O];
        for ((d, &pre), &dy) in delta_o
            .iter_mut()
            .zip(&self.output_pre)
            .zip(d_cost_d_output)
        {
            let t = math::tanh(pre);
            *d = dy * 0.5 * (1.0 - t * t);
        }
        // δ_h = (W_oᵀ·δ_o) ⊙ (1 − h²); the sums start at −0.0 as `Iterator::sum` does.
        let mut delta_h = [-0.0; H];
        for (row, &d) in self.output.iter().zip(&delta_o) {
            for (back, &w) in delta_h.iter_mut().zip(row) {
                *back += d * w;
            }
        }
        for (back, &h) in delta_h.iter_mut().zip(&self.hidden_out) {
            *back *= 1.0 - h * h;
        }
        let momentum = self.momentum;
        let output_rows = self.output.iter_mut().zip(&mut self.output_momentum);
        for ((weights, steps), &d) in output_rows.zip(&delta_o) {
            for ((w, previous), &h) in weights.iter_mut().zip(steps).zip(&self.hidden_out) {
                let step = -scale * d * h + momentum * *previous;
                *previous = step;
                *w += step;
            }
        }
        let hidden_rows = self.hidden.iter_mut().zip(&mut self.hidden_momentum);
        for ((weights, steps), &d) in hidden_rows.zip(&delta_h) {
            for ((w, previous), &x) in weights.iter_mut().zip(steps).zip(&self.input) {
                let step = -scale * d * x + momentum * *previous;
                *previous = step;
                *w += step;
            }
        }
    }

    /// Whether every weight is finite and within ±`bound`.
    pub fn is_bounded(&self, bound: f64) -> bool {
        self.hidden
            .iter()
            .flatten()
            .chain(self.output.iter().flatten())
            .all(|w| w.is_finite() && w.abs() <= bound)
    }

    /// Clamps every weight to ±`bound` (a non-finite weight becomes 0, a NaN bound is
    /// taken as 0) and clears the momentum.
    pub fn clamp_weights(&mut self, bound: f64) {
        let bound = if bound >= 0.0 { bound } else { 0.0 };
        for w in self
            .hidden
            .iter_mut()
            .flatten()
            .chain(self.output.iter_mut().flatten())
        {
            *w = if w.is_finite() {
                w.max(-bound).min(bound)
            } else {
                0.0
            };
        }
        self.hidden_momentum = [[0.0; I]; H];
        self.output_momentum = [[0.0; H]; O];
    }

    /// The largest absolute weight (for boundedness checks).
    pub fn max_abs_weight(&self) -> f64 {
        self.hidden
            .iter()
            .flatten()
            .chain(self.output.iter().flatten())
            .fold(0.0, |m, w| m.max(w.abs()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn learning_moves_the_output_down_the_cost() {
        let mut rng = SplitMix64::new(7);
        let mut net = Network::<3, 4, 3>::new(&mut rng, 0.01, 0.9);
        let x = [0.5, -0.2, 0.1];
        let target = [0.2, 0.8, 0.5];
        let cost = |y: &[f64; 3]| (0..3).map(|i| (y[i] - target[i]).powi(2)).sum::<f64>();
        let before = cost(&net.forward(&x));
        for _ in 0..3000 {
            let y = net.forward(&x);
            let grad: [f64; 3] = core::array::from_fn(|i| y[i] - target[i]);
            net.learn(&grad);
        }
        let after = cost(&net.forward(&x));
        assert!(after < 0.1 * before, "{after} vs {before}");
    }

    #[test]
    fn clamping_bounds_every_weight_and_clears_non_finite_ones() {
        let mut net = Network::<3, 4, 3>::new(&mut SplitMix64::new(1), 0.01, 0.9);
        assert!(net.is_bounded(0.5));
        net.hidden[0][0] = f64::NAN;
        net.output[1][2] = 50.0;
        assert!(!net.is_bounded(20.0));
        net.clamp_weights(20.0);
        assert!(net.is_bounded(20.0));
        assert_eq!((net.hidden[0][0], net.output[1][2]), (0.0, 20.0));
    }

    #[test]
    fn the_same_seed_gives_the_same_network() {
        let a = Network::<5, 10, 2>::new(&mut SplitMix64::new(3), 0.01, 0.9);
        let b = Network::<5, 10, 2>::new(&mut SplitMix64::new(3), 0.01, 0.9);
        assert_eq!(a.hidden, b.hidden);
        assert_eq!(a.output, b.output);
        assert!(a.max_abs_weight() <= 0.5);
    }
}
