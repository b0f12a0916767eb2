//! `parakin paper`: the paper's Section 6 experiment on the reference robot.

use super::runs::{Progress, run_jobs};
use super::shared::CliError;
use crate::report;
use parakin_generated::Mechanism;
use parakin_generated::three_platform::ThreePlatform;
use parakin_runtime::{ControlConfig, Strategy};
use parakin_sim::experiment::{GainRule, RunOptions, RunResult, Scenario, run_reference};
use std::path::PathBuf;

/// Arguments of `parakin paper`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Directory for paper.json, the CSV time series and the PNG plots.
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// The plant's integrator: `multirate` (the rigid terms once per period, extrapolated;
    /// the drivetrains and L(q) at every RK4 stage) or `rk4` (every term at every stage;
    /// with 10 substeps the reference the default is held to).
    #[arg(long, default_value = "multirate")]
    integrator: String,
    /// RK4 substeps per 1 ms control period; default 4 (0.25 ms) for `multirate`, 10
    /// (0.1 ms) for `rk4`.
    #[arg(long)]
    substeps: Option<usize>,
    /// Turn sensor noise and encoder quantisation off.
    #[arg(long)]
    no_noise: bool,
}

/// Runs the command.
pub fn run(args: &Args) -> Result<(), CliError> {
    let (integrator, substeps) = super::shared::plant_integrator(&args.integrator, args.substeps)?;
    std::fs::create_dir_all(&args.out)
        .map_err(|e| CliError::Message(format!("cannot create {}: {e}", args.out.display())))?;
    let options = RunOptions {
        gains: GainRule::Paper,
        substeps,
        integrator,
        noise: !args.no_noise,
        ..RunOptions::default()
    };
    let scenarios = [Scenario::NOMINAL, Scenario::MISMATCH];
    let jobs: Vec<(Scenario, Strategy)> = scenarios
        .iter()
        .flat_map(|&scenario| Strategy::ALL.map(|strategy| (scenario, strategy)))
        .collect();
    let results = run_jobs(
        &jobs,
        |scenario, strategy| run_reference(strategy, scenario, ControlConfig::default(), &options),
        Progress::Always,
    )?;
    let names = parakin_model::names::Names::of(&parakin_model::reference());
    for result in &results {
        let path = args.out.join(format!(
            "{}_{}.csv",
            result.scenario.name,
            result.strategy.key()
        ));
        parakin_atomic::write(&path, report::csv(result, &names)).map_err(CliError::Message)?;
    }
    let force: Vec<usize> = ThreePlatform::ROLES
        .iter()
        .enumerate()
        .filter(|&(_, &role)| role == parakin_generated::Role::Force)
        .map(|(i, _)| i)
        .collect();
    for scenario in scenarios {
        let rows: Vec<&RunResult> = results
            .iter()
            .filter(|r| r.scenario.name == scenario.name)
            .collect();
        println!("{}", report::table(scenario.name, &rows));
        report::plots(&args.out, scenario.name, &rows, &force).map_err(CliError::Message)?;
    }
    let json = serde_json::to_string_pretty(&report::json(&results))
        .map_err(|e| CliError::Message(e.to_string()))?;
    let path = args.out.join("paper.json");
    parakin_atomic::write(&path, json + "\n").map_err(CliError::Message)?;
    println!(
        "errors: true plant force − desired force of the distribution, over t ∈ [0, 16] s; \
         wrote {}",
        args.out.display()
    );
    Ok(())
}
