//! `parakin draw`: a picture of the mechanism a spec describes ([`parakin_plot::draw`]), at
//! home, at `--q`, or along a trajectory with a few faint poses of it.

use super::desired::Desired;
use super::shared::{CliError, SpecArg, parse_vector};
use parakin_plot::write_drawing;
use std::path::PathBuf;

/// Arguments of `parakin draw`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    spec: SpecArg,
    /// The configuration drawn, comma-separated in the order of the spec's coordinates
    /// (default: home).
    #[arg(long, allow_hyphen_values = true)]
    q: Option<String>,
    /// Also draw faint poses along this trajectory (TOML, as `parakin swing` reads), and
    /// the mechanism where it starts unless `--q` is given.
    #[arg(long, value_name = "PATH")]
    trajectory: Option<PathBuf>,
    /// Faint poses along the trajectory.
    #[arg(long, default_value_t = 6)]
    ghosts: usize,
    /// Output file: PNG, or SVG where it ends in `.svg` (default: NAME.png, the spec's
    /// mechanism name).
    #[arg(long, value_name = "FILE.png|FILE.svg")]
    out: Option<PathBuf>,
    /// Image width in px (the height follows the views).
    #[arg(long, default_value_t = 1400)]
    width: u32,
}

/// Runs the command.
pub fn run(args: &Args) -> Result<(), CliError> {
    let mechanism = args.spec.mechanism()?;
    let n = mechanism.dof();
    let desired = match &args.trajectory {
        Some(path) => Some(Desired::choose(&mechanism, Some(path))?),
        None => None,
    };
    let (q, what) = match (&args.q, &desired) {
        (Some(text), _) => {
            let q = parse_vector("q", text, n)?;
            let names = parakin_model::names::Names::of(&mechanism);
            let what = format!("at q = {}", names.state(&q));
            (q, what)
        }
        (None, Some(d)) => (d.sample(0.0).q, "at the trajectory's start".to_string()),
        (None, None) => (mechanism.home(), "at home".to_string()),
    };
    if args.ghosts > 100 {
        return Err(CliError::Message(format!(
            "--ghosts {}: at most 100 faint poses",
            args.ghosts
        )));
    }
    let ghosts: Vec<Vec<f64>> = match &desired {
        None => Vec::new(),
        Some(d) => (1..=args.ghosts)
            .map(|k| d.sample(d.duration() * k as f64 / args.ghosts as f64).q)
            .collect(),
    };
    let what = match &desired {
        Some(d) if !ghosts.is_empty() => {
            format!("{what}, {} faint poses along {}", ghosts.len(), d.label())
        }
        _ => what,
    };
    for (i, g) in std::iter::once(&q).chain(&ghosts).enumerate() {
        super::swing::check_dyads(&mechanism, g).map_err(|why| {
            let pose = if i == 0 {
                "the pose drawn".to_string()
            } else {
                format!("faint pose {i}")
            };
            CliError::Message(format!("{pose} {why}"))
        })?;
    }
    let drawing = parakin_plot::draw::drawing(&mechanism, &q, &ghosts, &what)?;
    let height = if drawing.columns == 1 {
        args.width * 5 / 6
    } else {
        args.width * 19 / 20
    };
    let path = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("{}.png", mechanism.name)));
    write_drawing(&path, &drawing, args.width, height)
        .map_err(|e| CliError::Message(e.to_string()))?;
    eprintln!("wrote {}", path.display());
    Ok(())
}
