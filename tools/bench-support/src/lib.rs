//! What the criterion benchmarks of the workspace share, a dev-dependency of each crate with
//! benchmarks (`runtime/benches`, `tools/sim/benches`): their seeded inputs' seed and count,
//! criterion's configuration, whether a run measures, and the table of ratios printed after a
//! run from criterion's own estimates.

use criterion::Criterion;
use std::path::{Path, PathBuf};
use std::time::{Duration, SystemTime};

/// Seed of the benchmark states (the same as `parakin bench`'s).
pub const SEED: u64 = 0x5eed;
/// Number of states the inputs cycle through.
pub const STATES: usize = 8;

/// One run of a crate's benchmark: where criterion writes its estimates and when the run
/// started (the estimates written since are this run's).
#[derive(Debug, Clone)]
pub struct Run {
    output_directory: PathBuf,
    since: SystemTime,
}

impl Run {
    /// A run starting now. `target_tmpdir` is the benchmark's `env!("CARGO_TARGET_TMPDIR")`;
    /// criterion writes its estimates beside it, in `<target>/criterion`, as by default.
    pub fn start(target_tmpdir: &str) -> Self {
        let output_directory = Path::new(target_tmpdir)
            .parent()
            .map_or_else(|| PathBuf::from("target"), Path::to_path_buf)
            .join("criterion");
        Self {
            output_directory,
            since: SystemTime::now(),
        }
    }

    /// The benchmarks' criterion: short warm-up and measurement (the kernels take ns to
    /// µs), overridable from the command line (`cargo bench -- --measurement-time 5`).
    pub fn criterion(&self) -> Criterion {
        Criterion::default()
            .output_directory(&self.output_directory)
            .warm_up_time(Duration::from_millis(500))
            .measurement_time(Duration::from_millis(1500))
            .sample_size(40)
            .configure_from_args()
    }

    /// criterion's median estimate (ns) of `group/function` if this run measured it.
    pub fn median_ns(&self, group: &str, function: &str) -> Option<f64> {
        let path = self
            .output_directory
            .join(group)
            .join(function)
            .join("new")
            .join("estimates.json");
        let fresh = std::fs::metadata(&path)
            .and_then(|m| m.modified())
            .is_ok_and(|t| t >= self.since);
        if !fresh {
            return None;
        }
        let text = std::fs::read_to_string(&path).ok()?;
        let value: serde_json::Value = serde_json::from_str(&text).ok()?;
        value["median"]["point_estimate"].as_f64()
    }

    /// Prints, for each group, the median of every function and its ratio to the first
    /// function (the generated kernels), from the estimates this run wrote.
    pub fn print_ratios(&self, title: &str, groups: &[&str], functions: &[&str]) {
        if !measuring() {
            return;
        }
        println!();
        println!(
            "{title} (criterion medians of this run; ratio = function / {})",
            functions[0]
        );
        let mut header = format!("{:<28}", "group");
        for f in functions {
            header += &format!(" {f:>14}");
        }
        let ratio_names: Vec<String> = functions[1..]
            .iter()
            .map(|f| format!("{f}/{}", functions[0]))
            .collect();
        for r in &ratio_names {
            header += &format!(" {r:>14}");
        }
        println!("{header}");
        for g in groups {
            let times: Vec<Option<f64>> = functions.iter().map(|f| self.median_ns(g, f)).collect();
            if times.iter().all(Option::is_none) {
                continue;
            }
            let mut line = format!("{g:<28}");
            for t in &times {
                line += &format!(" {:>14}", time_text(*t));
            }
            for (t, name) in times[1..].iter().zip(&ratio_names) {
                let r = match (t, times[0]) {
                    (Some(a), Some(b)) => format!("{:.1}×", a / b),
                    _ => "—".into(),
                };
                line += &format!(" {r:>width$}", width = name.chars().count().max(14));
            }
            println!("{line}");
        }
    }
}

/// Whether this run measures (`cargo bench`), rather than checks each benchmark once
/// (`cargo test --benches`) or lists them.
pub fn measuring() -> bool {
    let args: Vec<String> = std::env::args().collect();
    args.iter().any(|a| a == "--bench")
        && !args
            .iter()
            .any(|a| a == "--test" || a == "--list" || a == "--profile-time")
}

fn time_text(ns: Option<f64>) -> String {
    match ns {
        None => "—".into(),
        Some(v) if v >= 1e6 => format!("{:.2} ms", v / 1e6),
        Some(v) if v >= 1e4 => format!("{:.1} µs", v / 1e3),
        Some(v) => format!("{v:.0} ns"),
    }
}
