//! The `parakin` command line: the subcommands, their dispatch and the reporting of their
//! errors. What the subcommands share — the error a command fails with, the spec argument
//! and the loading of a spec, vector options — is in `shared`, below every subcommand and
//! re-exported here.

mod bench;
mod check;
mod codegen;
mod compiled;
mod desired;
mod draw;
pub mod eval;
pub mod export;
pub mod fk;
pub mod identify;
mod paper;
mod registry;
mod runs;
mod shared;
pub mod simulate;
mod swing;
pub mod tune;
pub mod workspace;

pub use crate::floats::format_float;
pub use registry::{Builtin, Registry};
pub use shared::{CliError, SpecArg, load, parse_vector};

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// parakin: specialised kernels and force–position control for redundantly actuated
/// parallel mechanisms.
#[derive(Debug, Parser)]
#[command(name = "parakin", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Time the kernels, the kernel cycle, the controllers and the plant, with baselines.
    Bench(bench::Args),
    /// Check a spec for everything that makes it doubtful, not only invalid: forces at home
    /// against the limits, strokes at the range corners, the conditioning of J_nr over the
    /// ranges, drivetrain modes against the 1 kHz loop, masses and inertias out of scale.
    /// Exits 0 clean, 1 with warnings, 2 with errors. The first thing to run on a new spec.
    Check(check::Args),
    /// Print the Rust source generated for a spec (the embedded reference robot by default).
    Codegen(codegen::Args),
    /// Draw the mechanism: bodies, frames, points, limbs, base and end effector, labelled
    /// from the spec, at home, `--q` or along a `--trajectory` (PNG or SVG).
    Draw(draw::Args),
    /// Evaluate kinematics (and dynamics) at a configuration and print JSON.
    Eval(eval::Args),
    /// Export a spec for an independent simulator (MuJoCo MJCF).
    Export(export::Args),
    /// Forward kinematics: q from the coordinates of all actuators, as JSON.
    Fk(fk::Args),
    /// Print CSV of the inverse dynamics along a trajectory (t, q, actuator coordinates L,
    /// f_nr, f_r): the reference swing, the spec's default trajectory or `--trajectory
    /// FILE`, optionally plotted to a PNG.
    Swing(swing::Args),
    /// Run the paper's experiment: every strategy in both scenarios over one swing cycle.
    Paper(paper::Args),
    /// Simulate the closed loop of any compiled mechanism: the plant under the strategies
    /// along a trajectory, with the paper's table, simulate.json, CSV and plots.
    Simulate(simulate::Args),
    /// Identify the plant's inertial parameters and drive friction from its sensors.
    Identify(identify::Args),
    /// The gains synthesised from the spec for every actuator, with the bandwidths and the
    /// stability margins of each drive's sampled loops (JSON).
    Tune(tune::Args),
    /// Map the workspace over slices of the coordinate ranges (two at a time, the others
    /// at home): reachability (strokes, force limits holding `--payload`), σ_min and
    /// condition of J_nr and J_r, the largest drive force; heat-map PNGs and a CSV.
    Workspace(workspace::Args),
}

/// Runs the command line on the reference mechanisms and returns the process exit code.
pub fn run() -> ExitCode {
    run_with::<Builtin>()
}

/// Runs the command line with the compiled mechanisms of `R` (the reference ones too).
pub fn run_with<R: Registry>() -> ExitCode {
    quiet_on_closed_pipes();
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Bench(args) => bench::run(&args),
        Command::Check(args) => match check::run(&args) {
            Ok(code) => return code,
            Err(e) => Err(e),
        },
        Command::Codegen(args) => codegen::run(&args),
        Command::Draw(args) => draw::run(&args),
        Command::Eval(args) => eval::run(&args),
        Command::Export(args) => export::run(&args),
        Command::Fk(args) => fk::run(&args),
        Command::Paper(args) => paper::run(&args),
        Command::Simulate(args) => simulate::run_command::<R>(&args),
        Command::Identify(args) => identify::run::<R>(&args),
        Command::Swing(args) => swing::run(&args),
        Command::Tune(args) => tune::run::<R>(&args),
        Command::Workspace(args) => workspace::run(&args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(CliError::Spec(e)) => {
            // Unwrapped, so that each `file:line:column: error: message` stays on one line
            // for editors and scripts (the terminal wraps it for a reader).
            let _ = miette::set_hook(Box::new(|_| {
                Box::new(miette::MietteHandlerOpts::new().wrap_lines(false).build())
            }));
            let report = miette::Report::new(e);
            eprintln!("{report:?}");
            ExitCode::from(2)
        }
        Err(CliError::Message(m)) => {
            eprintln!("error: {m}");
            ExitCode::from(2)
        }
        Err(CliError::Diverged(m)) => {
            eprintln!("error: {m}");
            ExitCode::from(3)
        }
    }
}

/// A closed stdout (or stderr) pipe — `parakin eval | head -c 600` — ends the process
/// quietly, as it ends a Unix tool: the default action of SIGPIPE, which the Rust runtime
/// ignores at startup (so that a write returns `BrokenPipe`, and `println!` then panics).
/// The shell reports status 141 (128 + SIGPIPE), and nothing is printed.
fn quiet_on_closed_pipes() {
    #[cfg(unix)]
    // SAFETY: `signal` with `SIG_DFL` only changes the disposition of SIGPIPE; it runs
    // before any thread is spawned and installs no handler.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}
