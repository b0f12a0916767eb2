//! `parakin export`: a spec in another tool's format, for verification against an
//! independent simulator.

use super::shared::{CliError, SpecArg};
use parakin_export::mjcf::{MjcfOptions, mjcf};

/// Arguments of `parakin export`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The format.
    #[command(subcommand)]
    format: Format,
}

/// The export formats.
#[derive(Debug, clap::Subcommand)]
enum Format {
    /// A MuJoCo MJCF model on stdout: tree joints with qpos = q, each limb a ball + slide
    /// chain closed by a connect equality, a motor per actuator (ctrl = force).
    Mjcf {
        #[command(flatten)]
        spec: SpecArg,
        /// Integration time step written into the model, s.
        #[arg(long, default_value_t = MjcfOptions::default().timestep)]
        timestep: f64,
    },
}

/// Runs the command.
pub fn run(args: &Args) -> Result<(), CliError> {
    match &args.format {
        Format::Mjcf { spec, timestep } => {
            let mechanism = spec.mechanism()?;
            print!("{}", mjcf_model(&mechanism, *timestep)?);
            Ok(())
        }
    }
}

/// The MJCF model `parakin export mjcf` writes for `mechanism` with integration step
/// `timestep` (s).
pub fn mjcf_model(mechanism: &parakin_model::Mechanism, timestep: f64) -> Result<String, CliError> {
    let defaults = MjcfOptions::default();
    let options = MjcfOptions {
        timestep,
        // MuJoCo's floor for a stable constraint time constant.
        solref: [defaults.solref[0].max(2.0 * timestep), defaults.solref[1]],
        ..defaults
    };
    mjcf(mechanism, &options).map_err(|e| CliError::Message(e.to_string()))
}
