//! Every job of a `parakin bench` run measured together, round-robin: the jobs of the
//! kernel table's columns and of the control table, what each one times ([`Tag`]) and its
//! figure ([`Times`]).

use super::casadi::Baseline;
use super::inputs::Inputs;
use super::rows::{Column, KernelRow};
use super::timer::{Job, Timer, cycling};
use super::{control, generated, interpreted, naive};
use crate::cli::CliError;
use parakin_codegen::derive::KernelSet;
use std::hint::black_box;

/// What a job times.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Tag {
    /// A row of the kernel table in one of its columns.
    Kernel(Column, KernelRow),
    /// A row of the control table.
    Control(control::ControlJob),
    /// The CasADi baseline of that index.
    Casadi(usize),
}

/// The figure (ns per call) of each job measured.
#[derive(Debug, Clone)]
pub(super) struct Times {
    figures: Vec<(Tag, f64)>,
}

impl Times {
    /// The figure of the job `tag` names, if one was timed.
    pub(super) fn get(&self, tag: Tag) -> Option<f64> {
        self.figures
            .iter()
            .find(|(t, _)| *t == tag)
            .map(|(_, v)| *v)
    }
}

/// Measures the jobs of `mechanism`'s kernels `set` on `inputs`: the compiled reference
/// kernels and the control jobs if `compiled`, the interpreted tapes and the naive model
/// always.
pub(super) fn measure(
    timer: &Timer,
    mechanism: &parakin_model::Mechanism,
    set: &KernelSet,
    inputs: &Inputs,
    compiled: bool,
    casadi: &mut [Baseline],
) -> Result<Times, CliError> {
    let mut tagged: Vec<(Tag, Job<'_>)> = Vec::new();
    if compiled {
        let jobs = generated::jobs(&inputs.states, &inputs.cycles, &inputs.planner);
        tagged.extend(in_column(Column::Generated, jobs));
    }
    let jobs = interpreted::jobs(mechanism, set, &inputs.dynamic)?;
    tagged.extend(in_column(Column::Interpreted, jobs));
    let jobs = naive::jobs(&inputs.model, &inputs.dynamic)?;
    tagged.extend(in_column(Column::Naive, jobs));
    if let Some(data) = &inputs.control {
        let jobs = control::jobs(data).map_err(|e| format!("controller: {e}"))?;
        tagged.extend(jobs.into_iter().map(|(k, j)| (Tag::Control(k), j)));
    }
    for (i, baseline) in casadi.iter_mut().enumerate() {
        let function = &mut baseline.function;
        let job = cycling(&inputs.states, move |s| {
            black_box(function.run(s));
        });
        tagged.push((Tag::Casadi(i), job));
    }
    let (tags, mut jobs): (Vec<Tag>, Vec<Job<'_>>) = tagged.into_iter().unzip();
    let times = timer.measure(&mut jobs);
    Ok(Times {
        figures: tags.into_iter().zip(times).collect(),
    })
}

/// The jobs of a column's rows, tagged.
fn in_column<'a>(
    column: Column,
    jobs: Vec<(KernelRow, Job<'a>)>,
) -> impl Iterator<Item = (Tag, Job<'a>)> {
    jobs.into_iter()
        .map(move |(row, job)| (Tag::Kernel(column, row), job))
}
