//! What the steps of `parakin bench` share about their inputs: the seed and number of the
//! benchmark states, and the reference robot's count of redundant drives.

use parakin_generated::three_platform::{ACTUATORS, DOF};

/// The reference robot's redundant drives, A − N.
pub(super) const R: usize = ACTUATORS - DOF;
/// Seed of the benchmark states.
pub(super) const SEED: u64 = 0x5eed;
/// States the inputs cycle through (a power of two).
pub(super) const STATES: usize = 8;
