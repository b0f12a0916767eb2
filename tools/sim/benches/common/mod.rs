//! The reference robot's seeded states, shared by the benchmarks that cycle through them.

use parakin_bench_support::{SEED, STATES};
use parakin_generated::Mechanism as _;
use parakin_generated::three_platform::{DOF, ThreePlatform};
use parakin_sim::cycle::seeded_states;
use parakin_sim::trajectory::State;

/// The reference robot's seeded states.
pub fn states() -> Vec<State<DOF>> {
    seeded_states(&ThreePlatform::RANGES, SEED, STATES)
}
