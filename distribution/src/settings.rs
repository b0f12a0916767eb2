//! [`DistributionSettings`] (the singularity threshold) and the inverse-iteration steps of
//! the singularity estimates.

/// Inverse-iteration steps of the singularity estimates.
pub(crate) const SINGULARITY_ITERATIONS: usize = 6;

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
