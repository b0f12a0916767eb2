//! `parakin swing`: the inverse dynamics along the reference swing, as CSV (the analogue of
//! the paper's Fig. 4), optionally plotted.

use super::{CliError, SpecArg};
use crate::plot::{Figure, Panel, Series, write_png};
use parakin_runtime::distribution::{
    Dims, DistributionError, DistributionSettings, minimum_norm_forces, non_redundant_forces,
};
use parakin_sim::evaluator::{Evaluator, Interpreted, Reference};
use parakin_sim::trajectory::{SwingTrajectory, Trajectory};
use std::io::Write;
use std::path::PathBuf;

/// Arguments of `parakin swing`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    spec: SpecArg,
    /// Sample interval in s; must divide the 16 s cycle into a whole number of steps.
    #[arg(long, default_value_t = 0.01, allow_hyphen_values = true)]
    dt: f64,
    /// Also plot L, f_nr and f_r over the cycle to this PNG file.
    #[arg(long, value_name = "FILE.png")]
    plot: Option<PathBuf>,
}

/// The most samples a run may ask for (dt = 16 s / 10⁷ = 1.6 µs).
const MAX_STEPS: f64 = 1e7;

/// The number of steps of `dt` in `period`, when `dt` divides it to within 1e-9 relative.
pub fn steps(period: f64, dt: f64) -> Result<usize, CliError> {
    if !(dt.is_finite() && dt > 0.0) {
        return Err(CliError::Message(format!(
            "--dt must be a positive, finite number of seconds, got {dt}"
        )));
    }
    if dt > period * (1.0 + 1e-9) {
        return Err(CliError::Message(format!(
            "--dt {dt} s is longer than the {period} s cycle"
        )));
    }
    let ratio = period / dt;
    let n = ratio.round().max(1.0);
    if n > MAX_STEPS {
        return Err(CliError::Message(format!(
            "--dt {dt} s gives {n} steps over the {period} s cycle; at most {MAX_STEPS} are allowed"
        )));
    }
    if (ratio - n).abs() > 1e-9 * n {
        return Err(CliError::Message(format!(
            "--dt {dt} s does not divide the {period} s cycle ({period}/{dt} = {ratio}): \
             {period}/dt must be a whole number, e.g. --dt 0.01, 0.02, 0.025 or 0.032"
        )));
    }
    // `n` is a whole number in 1..=1e7, exactly representable as usize.
    Ok(n as usize)
}

/// The inverse dynamics along a trajectory: per sample, t, q, L, f_nr and f_r.
#[derive(Debug, Clone, PartialEq)]
pub struct SwingTable {
    /// Number of coordinates.
    pub dof: usize,
    /// Number of actuators.
    pub actuators: usize,
    /// Sample times, s.
    pub t: Vec<f64>,
    /// Per sample: q (dof), L (actuators), f_nr (dof), f_r (actuators), in that order.
    pub rows: Vec<Vec<f64>>,
}

impl SwingTable {
    /// The CSV header: `t,q1..,L1..,f_nr1..,f_r1..`.
    pub fn header(&self) -> String {
        let mut names = vec!["t".to_string()];
        names.extend((1..=self.dof).map(|i| format!("q{i}")));
        names.extend((1..=self.actuators).map(|i| format!("L{i}")));
        names.extend((1..=self.dof).map(|i| format!("f_nr{i}")));
        names.extend((1..=self.actuators).map(|i| format!("f_r{i}")));
        names.join(",")
    }

    /// Column `offset + k` of every row, as a series.
    fn column(&self, offset: usize, k: usize) -> Vec<f64> {
        self.rows.iter().map(|r| r[offset + k]).collect()
    }
}

/// Evaluates the inverse dynamics of `e` at its nominal parameters at `steps + 1` equally
/// spaced times over one period of `traj`, both ends included, and distributes it: f_nr
/// over the position actuators alone (in their actuator order), f_r the minimum-norm
/// forces of all actuators.
pub fn swing_table(
    e: &dyn Evaluator,
    traj: &SwingTrajectory,
    steps: usize,
) -> Result<SwingTable, CliError> {
    let (n, a) = (e.dof(), e.actuator_count());
    if n != SwingTrajectory::DOF {
        return Err(CliError::Message(format!(
            "the swing trajectory moves the reference robot's {} coordinates (β, φ, s, ψ, θ); \
             mechanism `{}` has {n}",
            SwingTrajectory::DOF,
            e.name()
        )));
    }
    let params = e.nominal_parameters();
    let (position, force) = super::role_indices(e);
    let dims = Dims {
        actuators: a,
        dof: n,
        position: &position,
        force: &force,
    };
    let settings = DistributionSettings::default();
    let mut table = SwingTable {
        dof: n,
        actuators: a,
        t: Vec::with_capacity(steps + 1),
        rows: Vec::with_capacity(steps + 1),
    };
    for k in 0..=steps {
        // Integer times the period over an integer: t = T exactly at the end.
        let t = traj.period * k as f64 / steps as f64;
        let state = traj.sample(t);
        let failed = |what: &str, err: DistributionError| {
            CliError::Message(format!("{what} at t = {t} s: {err}"))
        };
        let lengths = e.actuator_coordinates(&state.q);
        let jr = e.actuator_jacobian(&state.q);
        // Row-major A×N: the transpose of the column-major matrix, read column by column.
        let jr_rows: Vec<f64> = jr.transpose().as_slice().to_vec();
        let tau = e.inverse_dynamics(&state.q, &state.qd, &state.qdd, &params);
        let mut f_nr = vec![0.0; n];
        non_redundant_forces(&jr_rows, &dims, tau.as_slice(), &settings, &mut f_nr)
            .map_err(|err| failed("f_nr", err))?;
        let mut f_r = vec![0.0; a];
        minimum_norm_forces(&jr_rows, &dims, tau.as_slice(), &settings, &mut f_r)
            .map_err(|err| failed("f_r", err))?;
        let mut row = Vec::with_capacity(2 * (n + a));
        row.extend_from_slice(&state.q);
        row.extend_from_slice(lengths.as_slice());
        row.extend_from_slice(&f_nr);
        row.extend_from_slice(&f_r);
        table.t.push(t);
        table.rows.push(row);
    }
    Ok(table)
}

/// The plot of a table: actuator coordinates, f_nr and f_r over time.
pub fn figure(table: &SwingTable, position: &[usize], mechanism: &str) -> Figure {
    let (n, a) = (table.dof, table.actuators);
    let panel = |title: &str, y_label: &str, offset: usize, names: Vec<String>| {
        names
            .into_iter()
            .enumerate()
            .fold(Panel::new(title, "t (s)", y_label), |p, (k, name)| {
                p.with_series(Series::new(name, table.t.clone(), table.column(offset, k)))
            })
    };
    let actuator = |i: usize| format!("#{}", i + 1);
    Figure::new(format!(
        "{mechanism}: inverse dynamics along the swing, nominal parameters"
    ))
    .with_panel(panel(
        "Actuator coordinates L",
        "L (m; #5 in rad)",
        n,
        (0..a).map(|i| format!("L{}", i + 1)).collect(),
    ))
    .with_panel(panel(
        "Non-redundant forces f_nr (position actuators alone)",
        "f (N; #5 in N·m)",
        n + a,
        position.iter().map(|&i| actuator(i)).collect(),
    ))
    .with_panel(panel(
        "Minimum-norm distribution f_r (all actuators)",
        "f (N; #5 in N·m)",
        2 * n + a,
        (0..a).map(actuator).collect(),
    ))
}

/// Runs the command.
pub fn run(args: &Args) -> Result<(), CliError> {
    let traj = SwingTrajectory::default();
    let steps = steps(traj.period, args.dt)?;
    let evaluator: Box<dyn Evaluator> = match &args.spec.spec {
        None => Box::new(Reference::default()),
        Some(_) => Box::new(Interpreted::new(args.spec.mechanism()?)),
    };
    let table = swing_table(evaluator.as_ref(), &traj, steps)?;
    let home = evaluator.home();
    let start = traj.sample(0.0).q;
    if home.iter().zip(&start).any(|(h, s)| (h - s).abs() > 1e-9) {
        eprintln!("warning: the swing starts at q = {start:?}, not at the spec's home {home:?}");
    }
    // The plot first: when it fails, nothing has been printed.
    if let Some(path) = &args.plot {
        let roles = evaluator.force_controlled();
        let position: Vec<usize> = (0..table.actuators).filter(|&i| !roles[i]).collect();
        write_png(
            path,
            &figure(&table, &position, evaluator.name()),
            1400,
            1200,
        )
        .map_err(|e| CliError::Message(e.to_string()))?;
        eprintln!("wrote {}", path.display());
    }
    write_csv(&table)
}

/// A float for the CSV: its shortest exact form, in exponent notation when that is shorter
/// (|v| < 1e-5 or ≥ 1e16); −0 as 0.
pub fn format_float(v: f64) -> String {
    let v = v + 0.0;
    if v != 0.0 && v.is_finite() && !(1e-5..1e16).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// Prints the table as CSV on stdout, floats in their shortest exact form.
fn write_csv(table: &SwingTable) -> Result<(), CliError> {
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    let failed = |e: std::io::Error| CliError::Message(format!("cannot write the CSV: {e}"));
    writeln!(out, "{}", table.header()).map_err(failed)?;
    for (t, row) in table.t.iter().zip(&table.rows) {
        write!(out, "{}", format_float(*t)).map_err(failed)?;
        for v in row {
            write!(out, ",{}", format_float(*v)).map_err(failed)?;
        }
        writeln!(out).map_err(failed)?;
    }
    out.flush().map_err(failed)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floats_are_short_and_exact() {
        for v in [
            0.0,
            -0.0,
            0.3,
            -23.76268695735409,
            2.0410779985789222e-17,
            1e-5,
            9.9e-6,
            1e300,
        ] {
            let text = format_float(v);
            assert_eq!(text.parse::<f64>().ok(), Some(v + 0.0), "{v} as {text}");
            assert!(!text.starts_with("-0") || v != 0.0, "{text}");
        }
        assert_eq!(format_float(-0.0), "0");
        assert_eq!(
            format_float(2.0410779985789222e-17),
            "2.0410779985789222e-17"
        );
        assert_eq!(format_float(16.0), "16");
    }

    #[test]
    fn dt_must_divide_the_cycle() {
        assert_eq!(steps(16.0, 0.01).ok(), Some(1600));
        assert_eq!(steps(16.0, 1.0).ok(), Some(16));
        assert_eq!(steps(16.0, 16.0).ok(), Some(1));
        assert_eq!(steps(16.0, 0.001).ok(), Some(16000));
        for bad in [0.0, -0.01, f64::NAN, f64::INFINITY, 0.03, 17.0, 1e-9] {
            assert!(steps(16.0, bad).is_err(), "dt = {bad}");
        }
    }

    /// f_r and f_nr both produce τ_req: J_rᵀ·f_r = τ and J_nrᵀ·f_nr = τ along the swing,
    /// and the forces are finite.
    #[test]
    fn the_distributions_reproduce_the_required_forces() {
        let e = Reference::default();
        let traj = SwingTrajectory::default();
        let table = swing_table(&e, &traj, 32).expect("table");
        let (n, a) = (table.dof, table.actuators);
        assert_eq!((n, a, table.rows.len()), (5, 7, 33));
        let params = e.nominal_parameters();
        let roles = e.force_controlled();
        for (t, row) in table.t.iter().zip(&table.rows) {
            let s = traj.sample(*t);
            let jr = e.actuator_jacobian(&s.q);
            let tau = e.inverse_dynamics(&s.q, &s.qd, &s.qdd, &params);
            let f_r = nalgebra::DVector::from_column_slice(&row[2 * n + a..]);
            let mut f_nr_full = nalgebra::DVector::zeros(a);
            let mut k = 0;
            for i in 0..a {
                if !roles[i] {
                    f_nr_full[i] = row[n + a + k];
                    k += 1;
                }
            }
            let scale = tau.amax().max(1.0);
            assert!(
                (jr.transpose() * &f_r - &tau).amax() < 1e-9 * scale,
                "f_r at {t}"
            );
            assert!(
                (jr.transpose() * &f_nr_full - &tau).amax() < 1e-9 * scale,
                "f_nr at {t}"
            );
            assert!(row.iter().all(|v| v.is_finite()));
            // The trajectory's q is what the table reports.
            assert_eq!(&row[..n], &s.q);
        }
    }
}
