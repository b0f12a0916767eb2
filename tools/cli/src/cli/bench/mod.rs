//! `parakin bench`: a quick timing of the kernels, the kernel cycle, the controllers and the
//! plant, with the baselines beside them, as a Markdown table (the tables of
//! docs/performance.md) or JSON.
//!
//! Each figure is the median over batches of the mean time per call within a batch, with
//! the inputs cycling through seeded states and `std::hint::black_box` around inputs and
//! outputs. Without `--spec` the compiled reference kernels are timed, with the same
//! expression graph interpreted at run time (tapes with preallocated registers) and a
//! straightforward nalgebra + finite-difference implementation ([`parakin_sim::cycle::naive`])
//! as baselines. With `--spec` no compiled kernels exist for the spec in this binary, so the
//! interpreted tapes are timed (and the naive baseline beside them).
//!
//! The steps, one module each: the jobs' [`inputs`] (at the benchmark [`states`]); the jobs of the kernel table's rows
//! ([`rows`]) in its [`generated`], [`interpreted`] and [`naive`] columns and those of the
//! [`control`] table, all measured together by the [`timer`] ([`measure`]); the
//! [`workspace_slice`] and the [`machine`]; the plants over the experiment ([`plant`]);
//! the [`casadi`] baselines (`--casadi-graph`, `--casadi`); the [`report`] of it all,
//! rendered as [`markdown`] or [`json`].

mod casadi;
mod control;
mod generated;
mod inputs;
mod interpreted;
mod json;
mod machine;
mod markdown;
mod measure;
mod naive;
mod plant;
mod report;
mod rows;
mod states;
mod timer;
mod workspace_slice;

use super::shared::{CliError, SpecArg};
use parakin_codegen::derive::kernel_set;
use std::time::Instant;

/// Arguments of `parakin bench`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    spec: SpecArg,
    /// Print one JSON object instead of the Markdown tables.
    #[arg(long)]
    json: bool,
    /// A much shorter budget (noisier figures), and no experiment run: for tests.
    #[arg(long)]
    quick: bool,
    /// Write the reference robot's kernel cycle graph (with J̇_r·q̇, the energies, the
    /// partition, the weights, the benchmark states and the values there) to this JSON
    /// file for `tools/bench-casadi/cycle.py`, and exit.
    #[arg(long, value_name = "FILE")]
    casadi_graph: Option<std::path::PathBuf>,
    /// Time the CasADi-generated kernel cycle in this shared library (built by
    /// `tools/bench-casadi/cycle.py`) beside the generated kernels, in the same run, after
    /// checking its outputs against the kernel cycle's; may be repeated.
    #[arg(long, value_name = "LIBRARY")]
    casadi: Vec<std::path::PathBuf>,
}

/// Runs the command: the spec's code generation and a workspace slice timed on their own,
/// then every job measured together, then the experiment run and the identification (unless
/// quick), and the report printed.
pub fn run(args: &Args) -> Result<(), CliError> {
    let timer = timer::Timer::new(args.quick);
    let compiled = args.spec.spec.is_none();
    let (text, name) = args.spec.source()?;
    let codegen_start = Instant::now();
    let mechanism = parakin_model::parse(&text, &name)?;
    let set = kernel_set(&mechanism);
    let module = parakin_codegen::emit::generate_from(&mechanism, &set, &text, &name)
        .map_err(|e| CliError::Message(e.to_string()))?;
    let codegen_s = codegen_start.elapsed().as_secs_f64();
    let workspace_slice_s = workspace_slice::seconds(&mechanism, compiled, args.quick)?;

    if !compiled && (args.casadi_graph.is_some() || !args.casadi.is_empty()) {
        return Err(CliError::Message(
            "--casadi-graph and --casadi are of the reference robot's compiled kernels (no --spec)"
                .into(),
        ));
    }
    let inputs = inputs::Inputs::new(&mechanism, compiled)?;
    if let Some(path) = &args.casadi_graph {
        return casadi::export_graph(&set, &inputs.planner, &inputs.states, path);
    }
    let mut baselines = args
        .casadi
        .iter()
        .map(|path| casadi::baseline(path, &inputs.planner, &inputs.states, &inputs.cycles))
        .collect::<Result<Vec<_>, _>>()?;
    let times = measure::measure(&timer, &mechanism, &set, &inputs, compiled, &mut baselines)?;
    let casadi = baselines
        .iter()
        .enumerate()
        .map(|(i, b)| report::CasadiFigure {
            name: b.name.clone(),
            path: b.path.clone(),
            ns: times.get(measure::Tag::Casadi(i)).unwrap_or(f64::NAN),
            deviation: b.deviation,
        })
        .collect();
    let kernels = rows::KernelTable::new(
        |column, row| times.get(measure::Tag::Kernel(column, row)),
        &module.operation_counts,
    );
    let control = match &inputs.control {
        None => None,
        Some(_) => Some(control::Control::new(
            |job| times.get(measure::Tag::Control(job)),
            args.quick,
        )?),
    };
    let report = report::BenchReport {
        mechanism: mechanism.name,
        spec: name,
        compiled,
        quick: args.quick,
        timer,
        kernels,
        control,
        casadi,
        codegen_s,
        workspace_slice_s,
        machine: machine::Machine::this(),
    };
    if args.json {
        println!("{:#}", json::report(&report));
    } else {
        print!("{}", markdown::Markdown(&report));
    }
    Ok(())
}
