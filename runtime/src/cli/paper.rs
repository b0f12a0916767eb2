//! `parakin paper`: the paper's Section 6 experiment on the reference robot.

use super::CliError;
use crate::control::{ControlConfig, Strategy};
use crate::experiment::{RunOptions, RunResult, Scenario, report, run_reference};
use parakin_generated::Mechanism;
use parakin_generated::three_platform::ThreePlatform;
use std::io::Write as _;
use std::path::PathBuf;

/// Arguments of `parakin paper`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Directory for paper.json, the CSV time series and the PNG plots.
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// RK4 substeps per 1 ms control period (10 → 0.1 ms).
    #[arg(long, default_value_t = 10)]
    substeps: usize,
    /// Turn sensor noise and encoder quantisation off.
    #[arg(long)]
    no_noise: bool,
}

/// Runs the command.
pub fn run(args: &Args) -> Result<(), CliError> {
    if args.substeps == 0 {
        return Err(CliError::Message("--substeps must be at least 1".into()));
    }
    std::fs::create_dir_all(&args.out)
        .map_err(|e| CliError::Message(format!("cannot create {}: {e}", args.out.display())))?;
    let options = RunOptions {
        substeps: args.substeps,
        noise: !args.no_noise,
        ..RunOptions::default()
    };
    let start = std::time::Instant::now();
    let mut results: Vec<RunResult> = Vec::new();
    let scenarios = [Scenario::NOMINAL, Scenario::MISMATCH];
    let total = scenarios.len() * Strategy::ALL.len();
    for scenario in scenarios {
        for strategy in Strategy::ALL {
            eprint!(
                "\r[{}/{total}] {} / {:<28}",
                results.len() + 1,
                scenario.name,
                strategy.key()
            );
            let _ = std::io::stderr().flush();
            let result = run_reference(strategy, scenario, ControlConfig::default(), &options)
                .map_err(|e| {
                    CliError::Message(format!("{} in {}: {e}", strategy.key(), scenario.name))
                })?;
            let path = args
                .out
                .join(format!("{}_{}.csv", scenario.name, strategy.key()));
            std::fs::write(&path, report::csv(&result))
                .map_err(|e| CliError::Message(format!("cannot write {}: {e}", path.display())))?;
            results.push(result);
        }
    }
    eprintln!(
        "\rsimulated {total} runs of 17 s in {:.2} s{:30}",
        start.elapsed().as_secs_f64(),
        ""
    );
    let force: Vec<usize> = (0..ThreePlatform::ROLES.len())
        .filter(|&i| ThreePlatform::ROLES[i] == parakin_generated::Role::Force)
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
    std::fs::write(&path, json + "\n")
        .map_err(|e| CliError::Message(format!("cannot write {}: {e}", path.display())))?;
    println!(
        "errors: true plant force − desired force of the distribution, over t ∈ [0, 16] s; \
         wrote {}",
        args.out.display()
    );
    Ok(())
}
