//! The timed workspace slice of `parakin bench`: one map of the first two coordinates over
//! the machine's cores, compiled or interpreted.

use super::timer::median;
use crate::cli::CliError;
use crate::workspace::{Pair, Probe, SliceMap};
use std::hint::black_box;
use std::time::Instant;

/// Grid points per coordinate of the timed workspace slice.
pub(super) const WORKSPACE_GRID: usize = 100;

/// Seconds to map one [`WORKSPACE_GRID`]² slice of the first two coordinates, no payload,
/// on rayon's global pool (the machine's cores): the median of 5 runs (3 with `quick`).
pub(super) fn seconds(
    mechanism: &parakin_model::Mechanism,
    compiled: bool,
    quick: bool,
) -> Result<f64, CliError> {
    let evaluator: Box<dyn parakin_sim::evaluator::Evaluator + Sync> = if compiled {
        Box::new(parakin_sim::evaluator::Reference::default())
    } else {
        Box::new(parakin_sim::evaluator::Interpreted::new(mechanism.clone()))
    };
    if mechanism.dof() < 2 {
        return Ok(f64::NAN);
    }
    let probe = Probe::new(evaluator.as_ref(), None);
    let ranges: Vec<[f64; 2]> = mechanism.coordinates.iter().map(|c| c.range).collect();
    let home = mechanism.home();
    let pair = Pair {
        first: 0,
        second: 1,
    };
    let mut times: Vec<f64> = (0..if quick { 3 } else { 5 })
        .map(|_| {
            let done = std::sync::atomic::AtomicUsize::new(0);
            let start = Instant::now();
            let map = SliceMap::compute(&probe, pair, &ranges, &home, WORKSPACE_GRID, &done)?;
            let seconds = start.elapsed().as_secs_f64();
            black_box(map);
            Ok(seconds)
        })
        .collect::<Result<_, String>>()?;
    Ok(median(&mut times))
}
