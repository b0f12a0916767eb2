//! `parakin paper`: the paper's Section 6 experiment on the reference robot.

use super::CliError;
use crate::report;
use parakin_generated::Mechanism;
use parakin_generated::three_platform::ThreePlatform;
use parakin_runtime::{ControlConfig, Strategy};
use parakin_sim::experiment::{RunOptions, RunResult, Scenario, run_reference};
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
    let scenarios = [Scenario::NOMINAL, Scenario::MISMATCH];
    let jobs: Vec<(Scenario, Strategy)> = scenarios
        .iter()
        .flat_map(|&scenario| Strategy::ALL.map(|strategy| (scenario, strategy)))
        .collect();
    let total = jobs.len();
    // The runs are independent and deterministic (seeded): one worker per core takes the
    // next job, and the results are put back in job order, so the output does not depend on
    // how many cores there are or which run finishes first.
    let workers = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(total);
    let next = std::sync::atomic::AtomicUsize::new(0);
    let mut slots: Vec<Option<RunResult>> = (0..total).map(|_| None).collect();
    std::thread::scope(|scope| -> Result<(), CliError> {
        let (sender, receiver) = std::sync::mpsc::channel();
        for _ in 0..workers {
            let sender = sender.clone();
            let (jobs, next, options) = (&jobs, &next, &options);
            scope.spawn(move || {
                loop {
                    let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    let Some(&(scenario, strategy)) = jobs.get(i) else {
                        break;
                    };
                    let result =
                        run_reference(strategy, scenario, ControlConfig::default(), options);
                    if sender.send((i, result)).is_err() {
                        break;
                    }
                }
            });
        }
        drop(sender);
        for done in 1..=total {
            let Ok((i, result)) = receiver.recv() else {
                break;
            };
            let (scenario, strategy) = jobs[i];
            let result = result.map_err(|e| {
                // Stop the other workers: no job index is left for them.
                next.store(total, std::sync::atomic::Ordering::Relaxed);
                CliError::Message(format!("{} in {}: {e}", strategy.key(), scenario.name))
            })?;
            eprint!(
                "\r[{done}/{total}] {} / {:<28}",
                scenario.name,
                strategy.key()
            );
            let _ = std::io::stderr().flush();
            let path = args
                .out
                .join(format!("{}_{}.csv", scenario.name, strategy.key()));
            std::fs::write(&path, report::csv(&result))
                .map_err(|e| CliError::Message(format!("cannot write {}: {e}", path.display())))?;
            slots[i] = Some(result);
        }
        Ok(())
    })?;
    let results: Vec<RunResult> = slots.into_iter().flatten().collect();
    if results.len() != total {
        return Err(CliError::Message(
            "a worker stopped without a result".into(),
        ));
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
