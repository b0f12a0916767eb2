//! The interpreted column of the kernel table: the codegen tapes of a spec's kernels
//! (registers preallocated) and its interpreted kernel cycle, one job per row the spec's
//! kernel set has.

use super::inputs::DynamicState;
use super::rows::KernelRow;
use super::timer::{Job, cycling};
use crate::cli::CliError;
use parakin_codegen::derive::KernelSet;
use parakin_codegen::symbolic::Inputs;
use parakin_sim::cycle::{InterpretedCycle, TapeKernel};
use std::hint::black_box;

/// The tapes of `mechanism`'s kernels `set` and its interpreted cycle at `states`; no job
/// for the distribution (the same code in both cycles) or a row whose kernels the set lacks.
pub(super) fn jobs<'a>(
    mechanism: &parakin_model::Mechanism,
    set: &KernelSet,
    states: &'a [DynamicState],
) -> Result<Vec<(KernelRow, Job<'a>)>, CliError> {
    let params: Vec<f64> = set.parameters.iter().map(|p| p.nominal).collect();
    let names: Vec<String> = set.kernels.iter().map(|k| k.name.clone()).collect();
    let mut jobs: Vec<(KernelRow, Job<'a>)> = Vec::new();
    for row in KernelRow::all() {
        match row {
            KernelRow::Distribution | KernelRow::DistributionGeneral => {}
            KernelRow::KernelCycle => jobs.push((row, cycle(mechanism, set, states)?)),
            kernels => {
                let mut tapes: Vec<TapeKernel> = kernels
                    .kernels(&names)
                    .iter()
                    .filter_map(|n| TapeKernel::new(set, n))
                    .collect();
                if tapes.is_empty() {
                    continue;
                }
                let params = params.clone();
                let job = cycling(states, move |(q, qd, qdd)| {
                    let inputs = Inputs {
                        q: black_box(q),
                        qd: black_box(qd),
                        qdd: black_box(qdd),
                        params: black_box(&params),
                    };
                    for t in tapes.iter_mut() {
                        black_box(t.eval(&inputs));
                    }
                });
                jobs.push((row, job));
            }
        }
    }
    Ok(jobs)
}

/// The interpreted kernel cycle, checked once at the first state.
fn cycle<'a>(
    mechanism: &parakin_model::Mechanism,
    set: &KernelSet,
    states: &'a [DynamicState],
) -> Result<Job<'a>, CliError> {
    let mut cycle = InterpretedCycle::new(mechanism, set);
    let (q, qd, qdd) = states
        .first()
        .ok_or_else(|| CliError::Message("no benchmark states".into()))?;
    cycle
        .run(q, qd, qdd)
        .map_err(|e| CliError::Message(format!("interpreted kernel cycle: {e}")))?;
    Ok(cycling(states, move |(q, qd, qdd)| {
        let _ = black_box(cycle.run(black_box(q), black_box(qd), black_box(qdd)));
        black_box(cycle.f_r());
    }))
}
