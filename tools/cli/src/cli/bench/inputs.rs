//! What the timed jobs of `parakin bench` work on: the seeded states (vectors of the spec's
//! dimensions for the tapes and the naive model, arrays for the compiled reference kernels),
//! the planner, the kernel cycles at those states, the naive model and the controllers' data.

use super::control::ControlData;
use super::states::{SEED, STATES};
use crate::cli::CliError;
use parakin_generated::Mechanism as _;
use parakin_generated::three_platform::{DOF, ThreePlatform};
use parakin_sim::cycle::naive::NaiveModel;
use parakin_sim::cycle::{ReferenceCycle, ReferencePlanner, kernel_cycle, seeded_states};
use parakin_sim::trajectory::State;

/// One seeded state as vectors (q, q̇, q̈): the interpreted and naive columns' input.
pub(super) type DynamicState = (Vec<f64>, Vec<f64>, Vec<f64>);

/// The inputs of every job.
pub(super) struct Inputs {
    /// The spec's seeded states, as vectors.
    pub(super) dynamic: Vec<DynamicState>,
    /// The reference robot's seeded states (the generated column's).
    pub(super) states: Vec<State<DOF>>,
    /// The reference robot's planner.
    pub(super) planner: ReferencePlanner,
    /// The kernel cycles at `states` (the distribution row's inputs; compiled only).
    pub(super) cycles: Vec<ReferenceCycle>,
    /// The spec's naive model.
    pub(super) model: NaiveModel,
    /// The controllers' data (compiled only).
    pub(super) control: Option<ControlData>,
}

impl Inputs {
    /// The inputs for `mechanism`, with those of the compiled reference robot if `compiled`.
    pub(super) fn new(
        mechanism: &parakin_model::Mechanism,
        compiled: bool,
    ) -> Result<Self, CliError> {
        let dynamic = dynamic_states(mechanism);
        let states = seeded_states(&ThreePlatform::RANGES, SEED, STATES);
        let planner = ReferencePlanner::new().map_err(|e| CliError::Message(e.to_string()))?;
        let cycles: Vec<ReferenceCycle> = if compiled {
            states
                .iter()
                .map(|s| {
                    let mut c = ReferenceCycle::zeros();
                    kernel_cycle(&planner, s, &mut c).map(|()| c)
                })
                .collect::<Result<_, _>>()
                .map_err(|e| CliError::Message(format!("kernel cycle: {e}")))?
        } else {
            Vec::new()
        };
        let model = NaiveModel::new(mechanism);
        let control = if compiled {
            Some(ControlData::new()?)
        } else {
            None
        };
        Ok(Self {
            dynamic,
            states,
            planner,
            cycles,
            model,
            control,
        })
    }
}

/// [`STATES`] seeded states of any spec, as vectors: the draws of
/// [`SeededStates`](parakin_runtime::SeededStates) for the spec's number of coordinates.
fn dynamic_states(mechanism: &parakin_model::Mechanism) -> Vec<DynamicState> {
    let ranges: Vec<[f64; 2]> = mechanism.coordinates.iter().map(|c| c.range).collect();
    let mut rng = parakin_sim::plant::SplitMix64::new(SEED);
    (0..STATES)
        .map(|_| {
            let q = ranges
                .iter()
                .map(|[lo, hi]| lo + (hi - lo) * rng.uniform())
                .collect();
            let qd = ranges.iter().map(|_| rng.uniform() - 0.5).collect();
            let qdd = ranges.iter().map(|_| 2.0 * rng.uniform() - 1.0).collect();
            (q, qd, qdd)
        })
        .collect()
}
