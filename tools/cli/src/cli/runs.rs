//! Closed-loop runs of the experiment on the machine's cores, shared by `paper` and
//! `simulate`.

use super::shared::CliError;
use parakin_runtime::Strategy;
use parakin_sim::experiment::{RunResult, Scenario};
use std::io::{IsTerminal, Write as _};
use std::time::{Duration, Instant};

/// When to show progress on stderr.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Progress {
    /// After every run.
    Always,
    /// Only on a terminal, and only once the runs have taken a second.
    OnTerminal,
    /// Never (a library caller).
    Never,
}

/// Runs every `(scenario, strategy)` of `jobs` with `run`, one worker per core taking the
/// next job; the results come back in job order, so the output depends neither on the
/// number of cores nor on which run finishes first (every run is seeded).
pub fn run_jobs<F, E>(
    jobs: &[(Scenario, Strategy)],
    run: F,
    progress: Progress,
) -> Result<Vec<RunResult>, CliError>
where
    F: Fn(Scenario, Strategy) -> Result<RunResult, E> + Sync,
    E: std::fmt::Display + Send,
{
    let total = jobs.len();
    let start = Instant::now();
    let show = |done: usize, scenario: &Scenario, strategy: Strategy| {
        let visible = match progress {
            Progress::Always => true,
            Progress::OnTerminal => {
                std::io::stderr().is_terminal() && start.elapsed() > Duration::from_secs(1)
            }
            Progress::Never => false,
        };
        if visible {
            eprint!(
                "\r[{done}/{total}] {} / {:<28}",
                scenario.name,
                strategy.key()
            );
            let _ = std::io::stderr().flush();
        }
        visible
    };
    let workers = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(total.max(1));
    let next = std::sync::atomic::AtomicUsize::new(0);
    let mut slots: Vec<Option<RunResult>> = (0..total).map(|_| None).collect();
    let mut shown = false;
    std::thread::scope(|scope| -> Result<(), CliError> {
        let (sender, receiver) = std::sync::mpsc::channel();
        for _ in 0..workers {
            let sender = sender.clone();
            let (next, run) = (&next, &run);
            scope.spawn(move || {
                loop {
                    let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    let Some(&(scenario, strategy)) = jobs.get(i) else {
                        break;
                    };
                    if sender.send((i, run(scenario, strategy))).is_err() {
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
            let (Some(&(scenario, strategy)), Some(slot)) = (jobs.get(i), slots.get_mut(i)) else {
                next.store(total, std::sync::atomic::Ordering::Relaxed);
                return Err(CliError::Message(format!(
                    "a worker returned job {i} of {total}"
                )));
            };
            let result = result.map_err(|e| {
                // Stop the other workers: no job index is left for them.
                next.store(total, std::sync::atomic::Ordering::Relaxed);
                CliError::Message(format!("{} in {}: {e}", strategy.key(), scenario.name))
            })?;
            shown |= show(done, &scenario, strategy);
            *slot = Some(result);
        }
        Ok(())
    })?;
    let results: Vec<RunResult> = slots.into_iter().flatten().collect();
    if results.len() != total {
        return Err(CliError::Message(
            "a worker stopped without a result".into(),
        ));
    }
    if shown {
        eprintln!(
            "\rsimulated {total} runs in {:.2} s{:40}",
            start.elapsed().as_secs_f64(),
            ""
        );
    }
    Ok(results)
}
