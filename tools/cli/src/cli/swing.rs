//! `parakin swing`: the inverse dynamics along a trajectory, as CSV (for the reference
//! robot along its swing, the analogue of the paper's Fig. 4), optionally plotted. Any spec
//! works: the reference robot's coordinates get the paper's swing, other specs their
//! default trajectory (`parakin_model::trajectory`), and `--trajectory FILE` any other.

use super::desired::Desired;
use super::shared::{CliError, SpecArg};
use crate::floats::format_float;
use crate::limits::{At, LimitScan};
use parakin_model::Mechanism;
use parakin_model::names::Names;
use parakin_plot::{Figure, Panel, PlotSeries, write_png};
use parakin_runtime::distribution::{
    Dims, DistributionError, DistributionSettings, minimum_norm_forces, non_redundant_forces,
};
use parakin_sim::evaluator::{Evaluator, Interpreted, Reference};
use std::io::Write;
use std::path::PathBuf;

/// Arguments of `parakin swing`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    spec: SpecArg,
    /// Trajectory file (TOML: `[[coordinate]]` sinusoids or waypoints, see docs/commands.md);
    /// default: the paper's swing for the reference robot's coordinates, the spec's default
    /// trajectory (every coordinate a sinusoid about home over 16 s) for any other spec.
    #[arg(long, value_name = "PATH")]
    trajectory: Option<PathBuf>,
    /// Sample interval in s; must divide the trajectory's duration (16 s for the swing and
    /// the default trajectory) into a whole number of steps.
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
        let examples = if period == 16.0 {
            "0.01, 0.02, 0.025 or 0.032".to_string()
        } else {
            format!("{} or {}", period / 100.0, period / 1000.0)
        };
        return Err(CliError::Message(format!(
            "--dt {dt} s does not divide the {period} s cycle ({period}/{dt} = {ratio}): \
             {period}/dt must be a whole number, e.g. --dt {examples}"
        )));
    }
    // `n` is a whole number in 1..=1e7, exactly representable as usize.
    Ok(n as usize)
}

/// The inverse dynamics along a trajectory: per sample, t, q, L, f_nr and f_r.
#[derive(Debug, Clone, PartialEq)]
pub struct SwingTable {
    /// The mechanism's names, for the header and the plot.
    pub names: Names,
    /// The position actuators (0-based), in the order of f_nr.
    pub position: Vec<usize>,
    /// The planned forces f_r and the actuator coordinates L against the limits and
    /// strokes, over every sample.
    pub limits: LimitScan,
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
    /// The CSV header: `t`, the coordinates by name, then per actuator (number and name)
    /// `L1_leg1…`, `f_nr1_leg1…` (the position actuators), `f_r1_leg1…`.
    pub fn header(&self) -> String {
        let names = &self.names;
        let mut columns = vec!["t".to_string()];
        columns.extend((0..self.dof).map(|i| names.coordinate(i)));
        columns.extend((0..self.actuators).map(|i| names.actuator_column("L", i)));
        columns.extend(
            self.position
                .iter()
                .map(|&i| names.actuator_column("f_nr", i)),
        );
        columns.extend((0..self.actuators).map(|i| names.actuator_column("f_r", i)));
        columns.join(",")
    }

    /// Column `offset + k` of every row, as a series (NaN, which a plot leaves out, where a
    /// row is shorter than the header says).
    fn column(&self, offset: usize, k: usize) -> Vec<f64> {
        self.rows
            .iter()
            .map(|r| r.get(offset + k).copied().unwrap_or(f64::NAN))
            .collect()
    }
}

/// Evaluates the inverse dynamics of `e` at its nominal parameters at `steps + 1` equally
/// spaced times over the duration of `traj`, both ends included, and distributes it: f_nr
/// over the position actuators alone (in their actuator order), f_r the minimum-norm
/// forces of all actuators. `mechanism` names the coordinates and gives their ranges.
///
/// A sample outside a coordinate's range, a singular J_nr or J_r, or a kernel value that
/// is not finite is an error naming the time and the state. Forces over their actuator's
/// `limit` and coordinates outside its `stroke` are collected in [`SwingTable::limits`].
pub fn swing_table(
    e: &dyn Evaluator,
    mechanism: &Mechanism,
    traj: &Desired,
    steps: usize,
) -> Result<SwingTable, CliError> {
    let (n, a) = (e.dof(), e.actuator_count());
    if traj.dof() != n || mechanism.dof() != n {
        return Err(CliError::Message(format!(
            "{} moves {} coordinates; mechanism `{}` has {n}",
            traj.label(),
            traj.dof(),
            e.name()
        )));
    }
    let params = e.nominal_parameters();
    let (position, force) = e.role_indices();
    let dims = Dims {
        actuators: a,
        dof: n,
        position: &position,
        force: &force,
    };
    let settings = DistributionSettings::default();
    let mut table = SwingTable {
        names: Names::of(mechanism),
        position: position.clone(),
        limits: LimitScan::new(mechanism, "planned force f_r"),
        dof: n,
        actuators: a,
        t: Vec::with_capacity(steps + 1),
        rows: Vec::with_capacity(steps + 1),
    };
    let duration = traj.duration();
    for k in 0..=steps {
        // Integer times the duration over an integer: t = duration exactly at the end.
        let t = duration * k as f64 / steps as f64;
        let state = traj.sample(t);
        let at = || {
            format!(
                "at t = {} s, {}",
                format_float(t),
                describe_state(mechanism, &state.q)
            )
        };
        check_ranges(mechanism, &state.q).map_err(|why| {
            CliError::Message(format!(
                "{} {why} at t = {} s",
                traj.label(),
                format_float(t)
            ))
        })?;
        check_dyads(mechanism, &state.q)
            .map_err(|why| CliError::Message(format!("{} {why} {}", traj.label(), at())))?;
        let failed = |what: &str, err: DistributionError| {
            CliError::Message(format!("{what} {}: {err}", at()))
        };
        let lengths = e.actuator_coordinates(&state.q);
        let jr = e.actuator_jacobian(&state.q);
        // Row-major A×N: the transpose of the column-major matrix, read column by column.
        let jr_rows: Vec<f64> = jr.transpose().as_slice().to_vec();
        let tau = e.inverse_dynamics(&state.q, &state.qd, &state.qdd, &params);
        finite("L", lengths.as_slice())
            .map_err(|why| CliError::Message(format!("{why} {}", at())))?;
        finite("J_r", &jr_rows).map_err(|why| CliError::Message(format!("{why} {}", at())))?;
        finite("τ_req", tau.as_slice())
            .map_err(|why| CliError::Message(format!("{why} {}", at())))?;
        let mut f_nr = vec![0.0; n];
        non_redundant_forces(&jr_rows, &dims, tau.as_slice(), &settings, &mut f_nr)
            .map_err(|err| failed("f_nr", err))?;
        let mut f_r = vec![0.0; a];
        minimum_norm_forces(&jr_rows, &dims, tau.as_slice(), &settings, &mut f_r)
            .map_err(|err| failed("f_r", err))?;
        finite("f_nr", &f_nr).map_err(|why| CliError::Message(format!("{why} {}", at())))?;
        finite("f_r", &f_r).map_err(|why| CliError::Message(format!("{why} {}", at())))?;
        table.limits.sample(
            &f_r,
            lengths.as_slice(),
            &At {
                t: Some(t),
                q: state.q.clone(),
            },
        );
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

/// `q = (beta = 0, phi = 0.1, …)`: the state by coordinate name.
fn describe_state(mechanism: &Mechanism, q: &[f64]) -> String {
    let items: Vec<String> = mechanism
        .coordinates
        .iter()
        .zip(q)
        .map(|(c, v)| format!("{} = {}", c.name, format_float(*v)))
        .collect();
    format!("q = ({})", items.join(", "))
}

/// Whether every coordinate of `q` lies within its range; the first that does not, said.
fn check_ranges(mechanism: &Mechanism, q: &[f64]) -> Result<(), String> {
    for (c, v) in mechanism.coordinates.iter().zip(q) {
        if !(c.range[0] <= *v && *v <= c.range[1]) {
            return Err(format!(
                "leaves the range [{}, {}] of coordinate `{}`: {} = {}",
                c.range[0],
                c.range[1],
                c.name,
                c.name,
                format_float(*v)
            ));
        }
    }
    Ok(())
}

/// Whether every dyad of `mechanism` reaches its far point at `q`, away from its fold
/// ([`parakin_model::Dyad::margin`] ≥ [`parakin_model::Dyad::FOLD_MARGIN`]); the first that does not, said.
pub fn check_dyads(mechanism: &Mechanism, q: &[f64]) -> Result<(), String> {
    if mechanism.dyads.is_empty() {
        return Ok(());
    }
    let poses =
        parakin_model::tree_kinematics::body_poses(mechanism, q).map_err(|e| e.to_string())?;
    for dyad in &mechanism.dyads {
        let far = poses
            .get(dyad.to.body)
            .ok_or_else(|| format!("dyad `{}`: its far point is on no body", dyad.name))?;
        let p = far.apply(dyad.to.point);
        let margin = dyad.margin(p);
        if margin < 0.0 {
            let d = (nalgebra::Vector3::from(p) - nalgebra::Vector3::from(dyad.from.point)).norm();
            return Err(format!(
                "leaves the reach of dyad `{}` (reach margin {}: |P − B| = {} m, crank {} m, \
                 distal link {} m)",
                dyad.name,
                format_float(margin),
                format_float(d),
                dyad.proximal,
                dyad.distal
            ));
        }
        if margin < parakin_model::Dyad::FOLD_MARGIN {
            return Err(format!(
                "folds dyad `{}`: its crank and distal link are aligned (reach margin {})",
                dyad.name,
                format_float(margin)
            ));
        }
    }
    Ok(())
}

/// Whether every value of the kernel output `what` is finite; the first that is not, said
/// (`L3 is NaN`, 1-based).
fn finite(what: &str, values: &[f64]) -> Result<(), String> {
    match values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        None => Ok(()),
        Some((i, v)) => Err(format!(
            "the kernels cannot handle this pose: {what}[{}] is {v}",
            i + 1
        )),
    }
}

/// The plot of a table: actuator coordinates, f_nr and f_r over time, every actuator by
/// its number and name, the units from the spec.
pub fn figure(table: &SwingTable, along: &str) -> Figure {
    let (n, a) = (table.dof, table.actuators);
    let names = &table.names;
    let panel = |title: &str, y_label: String, offset: usize, actuators: &[usize]| {
        actuators
            .iter()
            .enumerate()
            .fold(Panel::new(title, "t (s)", y_label), |p, (k, &i)| {
                p.with_series(PlotSeries::new(
                    names.actuator(i),
                    table.t.clone(),
                    table.column(offset, k),
                ))
            })
    };
    let all = names.all();
    Figure::new(format!(
        "{}: inverse dynamics along {along}, nominal parameters",
        names.mechanism
    ))
    .with_panel(panel(
        "Actuator coordinates L",
        format!("L ({})", names.length_unit(&all)),
        n,
        all.get(..a).unwrap_or(&all),
    ))
    .with_panel(panel(
        "Non-redundant forces f_nr (position actuators alone)",
        format!("f ({})", names.force_unit(&table.position)),
        n + a,
        &table.position,
    ))
    .with_panel(panel(
        &format!(
            "Minimum-norm distribution f_r (all actuators; {})",
            names.redundant_drives()
        ),
        format!("f ({})", names.force_unit(&all)),
        2 * n + a,
        all.get(..a).unwrap_or(&all),
    ))
}

/// Runs the command.
pub fn run(args: &Args) -> Result<(), CliError> {
    let mechanism = args.spec.mechanism()?;
    let traj = Desired::choose(&mechanism, args.trajectory.as_deref())?;
    let steps = steps(traj.duration(), args.dt)?;
    let home = mechanism.home();
    let evaluator: Box<dyn Evaluator> = match &args.spec.spec {
        None => Box::new(Reference::default()),
        Some(_) => Box::new(Interpreted::new(mechanism.clone())),
    };
    let table = swing_table(evaluator.as_ref(), &mechanism, &traj, steps)?;
    if let Desired::Swing(_) = traj {
        let start = traj.sample(0.0).q;
        if home.iter().zip(&start).any(|(h, s)| (h - s).abs() > 1e-9) {
            eprintln!(
                "warning: the swing starts at q = {start:?}, not at the spec's home {home:?}"
            );
        }
    }
    table.limits.print();
    // The plot first: when it fails, nothing has been printed.
    if let Some(path) = &args.plot {
        write_png(path, &figure(&table, traj.label()), 1400, 1200)
            .map_err(|e| CliError::Message(e.to_string()))?;
        eprintln!("wrote {}", path.display());
    }
    write_csv(&table)
}

/// Prints the table as CSV on stdout, floats in their shortest exact form.
fn write_csv(table: &SwingTable) -> Result<(), CliError> {
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    let written = (|| {
        writeln!(out, "{}", table.header())?;
        for (t, row) in table.t.iter().zip(&table.rows) {
            write!(out, "{}", format_float(*t))?;
            for v in row {
                write!(out, ",{}", format_float(*v))?;
            }
            writeln!(out)?;
        }
        out.flush()
    })();
    match written {
        // Whoever reads the CSV has stopped (`| head`; where SIGPIPE does not end the
        // process first): a quiet end, as a Unix tool's.
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        Err(e) => Err(CliError::Message(format!("cannot write the CSV: {e}"))),
        Ok(()) => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use parakin_sim::trajectory::{SwingTrajectory, Trajectory};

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
        let swing = SwingTrajectory::default();
        let traj = Desired::Swing(swing);
        let table = swing_table(&e, &parakin_model::reference(), &traj, 32).expect("table");
        let (n, a) = (table.dof, table.actuators);
        assert_eq!((n, a, table.rows.len()), (5, 7, 33));
        let params = e.nominal_parameters();
        let roles = e.force_controlled();
        for (t, row) in table.t.iter().zip(&table.rows) {
            let s = swing.sample(*t);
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
