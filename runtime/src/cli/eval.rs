//! `parakin eval`: the kernels at one state, as JSON.

use super::{CliError, SpecArg, parse_vector};
use crate::evaluator::{Evaluator, Interpreted, Reference};
use nalgebra::DMatrix;
use serde_json::{Value, json};

/// Arguments of `parakin eval`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    spec: SpecArg,
    /// Generalised coordinates, comma-separated (default: the spec's home configuration).
    #[arg(long, allow_hyphen_values = true)]
    q: Option<String>,
}

/// A matrix as a JSON array of rows.
pub fn rows(m: &DMatrix<f64>) -> Value {
    Value::Array(
        m.row_iter()
            .map(|r| Value::Array(r.iter().map(|x| json!(x)).collect()))
            .collect(),
    )
}

/// Runs the command.
pub fn run(args: &Args) -> Result<(), CliError> {
    let evaluator: Box<dyn Evaluator> = match &args.spec.spec {
        None => Box::new(Reference::default()),
        Some(_) => Box::new(Interpreted::new(args.spec.mechanism()?)),
    };
    let n = evaluator.dof();
    let q = match &args.q {
        Some(text) => parse_vector("q", text, n)?,
        None => evaluator.home(),
    };
    let actuators = evaluator.actuator_coordinates(&q);
    let jr = evaluator.actuator_jacobian(&q);
    let out = json!({
        "q": q,
        "actuators": actuators.as_slice(),
        "J_r": rows(&jr),
    });
    println!("{out}");
    Ok(())
}
