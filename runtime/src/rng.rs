//! A small seeded random generator: SplitMix64 for uniform bits and Box–Muller for standard
//! normal draws (the networks' initial weights, the plant's sensor noise). Deterministic
//! across platforms, allocation-free, no dependency.

use parakin_kernel::math;

/// SplitMix64 (Steele, Lea, Flood 2014) with a Box–Muller Gaussian on top.
///
/// The state advances by the golden-ratio increment 0x9E3779B97F4A7C15 per 64-bit draw;
/// the output is the state passed through the SplitMix64 finaliser. Gaussian draws come in
/// pairs from Box–Muller, z₀ = √(−2 ln u₁)·cos(2π u₂), z₁ = √(−2 ln u₁)·sin(2π u₂) with
/// u₁ ∈ (0, 1], u₂ ∈ [0, 1); the second of each pair is kept for the next call.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SplitMix64 {
    state: u64,
    spare: Option<f64>,
}

impl SplitMix64 {
    /// A generator seeded with `seed`; equal seeds give equal sequences.
    pub fn new(seed: u64) -> Self {
        Self {
            state: seed,
            spare: None,
        }
    }

    /// The next 64 uniformly distributed bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// A uniform draw in [0, 1) with 53 random bits.
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// A standard normal draw (mean 0, standard deviation 1), by Box–Muller.
    pub fn gaussian(&mut self) -> f64 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        // u1 ∈ (0, 1] so that ln u1 is finite.
        let u1 = 1.0 - self.uniform();
        let u2 = self.uniform();
        let r = math::sqrt(-2.0 * math::ln(u1));
        // Two calls, as std's `sin_cos` makes them (not the kernels' inlined `sin_cos`), so
        // that the draws are the same with and without the `std` feature's functions.
        let angle = 2.0 * core::f64::consts::PI * u2;
        let (s, c) = (math::sin(angle), math::cos(angle));
        self.spare = Some(r * s);
        r * c
    }
}
