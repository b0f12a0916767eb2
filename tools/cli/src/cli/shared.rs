//! What the subcommands share: the error a command fails with ([`CliError`]), the spec
//! argument ([`SpecArg`]) and the loading of a spec ([`load`]), and vector options
//! ([`parse_vector`]) and the plant's integrator ([`plant_integrator`]). Below every subcommand and the dispatch of `super`, which
//! re-exports it; it knows none of them.

use parakin_sim::experiment::RunOptions;
use parakin_sim::plant::Integrator;
use std::path::PathBuf;

/// A failure of a command, reported on stderr with a non-zero exit.
#[derive(Debug)]
pub enum CliError {
    /// A bad spec; its diagnostics are rendered with the source.
    Spec(parakin_model::SpecError),
    /// Bad arguments or another failure, with its message.
    Message(String),
    /// A run that diverged after the command wrote what it could (exit code 3).
    Diverged(String),
}

impl From<parakin_model::SpecError> for CliError {
    fn from(e: parakin_model::SpecError) -> Self {
        CliError::Spec(e)
    }
}

impl From<String> for CliError {
    fn from(e: String) -> Self {
        CliError::Message(e)
    }
}

/// Which spec a command works on.
#[derive(Debug, Clone, clap::Args)]
pub struct SpecArg {
    /// Spec file (TOML); the embedded reference robot when omitted.
    #[arg(long, value_name = "PATH")]
    pub spec: Option<PathBuf>,
}

impl SpecArg {
    /// The spec's text and the name it is reported under.
    pub fn source(&self) -> Result<(String, String), CliError> {
        match &self.spec {
            None => Ok((
                parakin_model::REFERENCE_SPEC.to_string(),
                parakin_model::REFERENCE_SPEC_NAME.to_string(),
            )),
            Some(path) => {
                let bytes = std::fs::read(path).map_err(|e| {
                    CliError::Message(format!("cannot read spec {}: {e}", path.display()))
                })?;
                let name = path.display().to_string();
                let text = parakin_model::spec_text(&bytes, &name)?;
                Ok((text.to_string(), name))
            }
        }
    }

    /// The parsed and validated mechanism, its mass matrix checked at home (the same
    /// checks as the build API's).
    pub fn mechanism(&self) -> Result<parakin_model::Mechanism, CliError> {
        let (text, name) = self.source()?;
        Ok(load(&text, &name)?)
    }
}

/// The mechanism of spec `text` read under `name`, parsed, validated and its mass matrix
/// checked at home (the same checks as the build API's).
pub fn load(text: &str, name: &str) -> Result<parakin_model::Mechanism, parakin_model::SpecError> {
    let mechanism = parakin_model::parse(text, name)?;
    let set = parakin_codegen::derive::kernel_set(&mechanism);
    parakin_codegen::check::kinematics_at_home(&mechanism, &set)?;
    parakin_codegen::check::mass_matrix_at_home(&mechanism, &set)?;
    Ok(mechanism)
}

/// Parses a comma-separated vector of `len` finite numbers for option `--name`.
pub fn parse_vector(name: &str, text: &str, len: usize) -> Result<Vec<f64>, CliError> {
    let values: Vec<&str> = text.split(',').map(str::trim).collect();
    if values.len() != len {
        return Err(CliError::Message(format!(
            "--{name} needs {len} comma-separated values, got {}",
            values.len()
        )));
    }
    values
        .iter()
        .enumerate()
        .map(|(i, v)| match v.parse::<f64>() {
            Ok(x) if x.is_finite() => Ok(x),
            Ok(_) => Err(CliError::Message(format!(
                "--{name}: value {} (`{v}`) is not finite",
                i + 1
            ))),
            Err(_) => Err(CliError::Message(format!(
                "--{name}: value {} (`{v}`) is not a number",
                i + 1
            ))),
        })
        .collect()
}

/// The integrator named `name` and its substeps: `substeps`, or the integrator's default
/// (RunOptions' for `multirate`, 10 for `rk4`).
pub fn plant_integrator(
    name: &str,
    substeps: Option<usize>,
) -> Result<(Integrator, usize), CliError> {
    let integrator = Integrator::from_key(name).ok_or_else(|| {
        CliError::Message(format!(
            "unknown integrator `{name}` (known: {})",
            Integrator::ALL.map(Integrator::key).join(", ")
        ))
    })?;
    let substeps = substeps.unwrap_or(match integrator {
        Integrator::Rk4 => 10,
        Integrator::Multirate => RunOptions::default().substeps,
    });
    if substeps == 0 {
        return Err(CliError::Message("--substeps must be at least 1".into()));
    }
    Ok((integrator, substeps))
}
