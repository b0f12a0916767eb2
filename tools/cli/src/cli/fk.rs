//! `parakin fk`: forward kinematics — q from the coordinates of all actuators — as JSON.
//!
//! One solver for both paths: `parakin_runtime::forward_kinematics::solve_in_place` on the
//! [`Kinematics`] trait, fed by the compiled reference kernels
//! ([`MechanismKinematics`]) without `--spec` and by the interpreted kernels of any spec
//! ([`EvaluatorKinematics`]) with it.

use super::shared::{CliError, SpecArg, parse_vector};
use parakin_generated::Mechanism as _;
use parakin_generated::three_platform::{ACTUATORS, DOF, PARAMETERS, ThreePlatform};
use parakin_runtime::forward_kinematics::{
    FkOptions, FkReport, Kinematics, MechanismKinematics, Workspace, solve_in_place,
};
use parakin_sim::evaluator::{Evaluator, Interpreted};
use serde_json::{Value, json};

/// Arguments of `parakin fk`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    spec: SpecArg,
    /// The coordinates of every actuator L1,…,LA (m or rad), redundant ones included.
    #[arg(long, allow_hyphen_values = true)]
    actuators: String,
    /// The start of the iteration, q (default: the spec's home configuration).
    #[arg(long, allow_hyphen_values = true)]
    guess: Option<String>,
    /// Trial steps before giving up (the solver's `FkOptions::max_iterations`).
    #[arg(long, default_value_t = FkOptions::default().max_iterations)]
    max_iterations: usize,
}

/// The interpreted kernels of any spec behind the solver's [`Kinematics`] trait (they
/// allocate; the command line does not mind).
pub struct EvaluatorKinematics<'a>(pub &'a dyn Evaluator);

impl Kinematics for EvaluatorKinematics<'_> {
    fn dof(&self) -> usize {
        self.0.dof()
    }
    fn actuator_count(&self) -> usize {
        self.0.actuator_count()
    }
    fn actuator_coordinates(&self, q: &[f64], coordinates: &mut [f64]) {
        let l = self.0.actuator_coordinates(q);
        for (out, value) in coordinates.iter_mut().zip(l.iter()) {
            *out = *value;
        }
    }
    fn wrapped(&self, i: usize) -> bool {
        self.0.wrapped().get(i).copied().unwrap_or(false)
    }
    fn actuator_jacobian(&self, q: &[f64], jacobian: &mut [f64]) {
        let j = self.0.actuator_jacobian(q);
        let n = j.ncols();
        for (k, out) in jacobian.iter_mut().enumerate() {
            *out = j.get((k / n, k % n)).copied().unwrap_or(f64::NAN);
        }
    }
}

/// Runs the command.
pub fn run(args: &Args) -> Result<(), CliError> {
    let interpreted = match &args.spec.spec {
        None => None,
        Some(_) => Some(Interpreted::new(args.spec.mechanism()?)),
    };
    let compiled = MechanismKinematics::<ThreePlatform, DOF, ACTUATORS, PARAMETERS>::default();
    let adapter = interpreted.as_ref().map(|e| EvaluatorKinematics(e));
    let (kinematics, home): (&dyn Kinematics, Vec<f64>) = match (&adapter, &interpreted) {
        (Some(a), Some(e)) => (a, e.home()),
        _ => (&compiled, ThreePlatform::HOME.to_vec()),
    };
    let measured = parse_vector("actuators", &args.actuators, kinematics.actuator_count())?;
    let guess = match &args.guess {
        Some(text) => parse_vector("guess", text, kinematics.dof())?,
        None => home,
    };
    let options = FkOptions {
        max_iterations: args.max_iterations,
        ..FkOptions::default()
    };
    println!("{}", solve(kinematics, &measured, guess, &options)?);
    Ok(())
}

/// q from `measured` starting at `guess`, as the JSON `{"q", "residual", "iterations",
/// "converged"}`.
pub fn solve(
    kinematics: &dyn Kinematics,
    measured: &[f64],
    mut guess: Vec<f64>,
    options: &FkOptions,
) -> Result<Value, CliError> {
    let (n, a) = (kinematics.dof(), kinematics.actuator_count());
    let mut buffer = vec![0.0; Workspace::len(n, a)];
    let failed = |e: &dyn std::fmt::Display| CliError::Message(format!("forward kinematics: {e}"));
    let mut workspace = Workspace::split(&mut buffer, n, a).map_err(|e| failed(&e))?;
    let FkReport {
        residual,
        iterations,
        converged,
    } = solve_in_place(kinematics, measured, &mut guess, options, &mut workspace)
        .map_err(|e| failed(&e))?;
    Ok(json!({
        "q": guess,
        "residual": residual,
        "iterations": iterations,
        "converged": converged,
    }))
}
