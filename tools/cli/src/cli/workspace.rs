//! `parakin workspace`: heat maps and a CSV of where the mechanism can go, over slices of
//! its coordinate ranges (see [`crate::workspace`]), with a summary table on stdout.

use super::shared::{CliError, SpecArg};
use crate::workspace::output::{Axes, slice_figure, write_csv};
use crate::workspace::{Payload, Probe, SliceMap, default_pairs, parse_pair};
use parakin_model::Mechanism;
use parakin_model::names::{actuator_units, coordinate_units};
use parakin_plot::write_heat_png;
use parakin_sim::evaluator::{Evaluator, Interpreted};
use rayon::prelude::*;
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// Arguments of `parakin workspace`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    spec: SpecArg,
    /// Grid points per coordinate of each slice (at least 2); an odd number puts the
    /// middle of each range on the grid.
    #[arg(long, default_value_t = 51, allow_hyphen_values = true)]
    grid: i64,
    /// Mass held, kg: a point mass at the origin of the payload body.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    payload: f64,
    /// The body carrying the payload; default: the body farthest from the base in the
    /// kinematic tree (the first such in spec order).
    #[arg(long, value_name = "NAME")]
    body: Option<String>,
    /// Map only this pair of coordinates (names or 1-based numbers, `beta,phi`); default:
    /// every pair for up to 6 coordinates, else the pairs of neighbours (q1,q2), (q2,q3), ….
    #[arg(long, value_name = "A,B")]
    pair: Option<String>,
    /// Folder for `workspace.csv` and one `A_B.png` per slice (created if missing).
    #[arg(long, value_name = "DIR", default_value = "out/workspace")]
    out: PathBuf,
    /// Worker threads (at most the machine's cores, the default).
    #[arg(long)]
    threads: Option<usize>,
}

/// The largest grid allowed: 10⁶ points per slice.
const MAX_GRID: i64 = 1000;
/// Size of each slice's PNG.
const FIGURE_SIZE: (u32, u32) = (1500, 1250);

/// The compiled kernels of the mechanism the registry hands over, behind the evaluator
/// interface.
struct CompiledKernels;

impl parakin_kernel::MechanismVisitor for CompiledKernels {
    type Output = Box<dyn Evaluator + Sync>;

    fn visit<
        M: parakin_kernel::Mechanism<N, A, P>,
        const N: usize,
        const A: usize,
        const P: usize,
        const R: usize,
    >(
        self,
    ) -> Self::Output {
        Box::new(parakin_sim::evaluator::CompiledEvaluator::<M, N, A, P>::default())
    }
}

/// What a workspace map is asked for, besides the spec.
#[derive(Debug, Clone, PartialEq)]
pub struct Request {
    /// Grid points per coordinate of each slice (2 to 1000).
    pub grid: i64,
    /// Mass held, kg, at the origin of `body`.
    pub payload: f64,
    /// The body carrying the payload; `None` for the body farthest from the base.
    pub body: Option<String>,
    /// One pair of coordinates (`beta,phi`, names or 1-based numbers), or `None` for the
    /// default pairs.
    pub pair: Option<String>,
    /// Worker threads, at most the machine's cores; `None` for all cores.
    pub threads: Option<usize>,
    /// A progress bar on a terminal's stderr (the command line) or none.
    pub progress: bool,
}

/// The maps of one request.
#[derive(Debug, Clone)]
pub struct Maps {
    /// The mechanism mapped.
    pub mechanism: Mechanism,
    /// The coordinates' names.
    pub names: Vec<String>,
    /// The payload's body.
    pub body: usize,
    /// Whether a payload is held (`payload > 0`).
    pub payload: bool,
    /// The grid size.
    pub grid: usize,
    /// One map per slice.
    pub maps: Vec<SliceMap>,
    /// Where holding still at home already needs more than an actuator's limit (every
    /// slice through home starts over it): one warning per actuator.
    pub warnings: Vec<String>,
    /// Why the slices without a reachable point have none (their points closest to every
    /// limit), if there are such slices.
    pub empty: Option<String>,
}

/// Maps spec `text` as `parakin workspace` does: the compiled kernels where the spec is
/// built in (by its text's hash), else the interpreter.
pub fn maps(text: &str, name: &str, request: &Request) -> Result<Maps, CliError> {
    let grid = grid_size(request.grid)?;
    if !(request.payload.is_finite() && request.payload >= 0.0) {
        return Err(CliError::Message(format!(
            "--payload must be a mass of 0 kg or more, got {}",
            request.payload
        )));
    }
    let mechanism = super::shared::load(text, name)?;
    let hash = parakin_codegen::emit::spec_hash(text);
    let evaluator: Box<dyn Evaluator + Sync> =
        match parakin_generated::visit_spec(hash, CompiledKernels) {
            Some(compiled) => compiled,
            None => Box::new(Interpreted::new(mechanism.clone())),
        };
    let names: Vec<String> = mechanism
        .coordinates
        .iter()
        .map(|c| c.name.clone())
        .collect();
    let pairs = match &request.pair {
        Some(text) => vec![parse_pair(text, &names)?],
        None => default_pairs(names.len()),
    };
    if pairs.is_empty() {
        return Err(CliError::Message(format!(
            "mechanism `{}` has {} coordinate: a slice needs two",
            mechanism.name,
            names.len()
        )));
    }
    let body = payload_body(&mechanism, request.body.as_deref())?;
    let payload = (request.payload > 0.0).then(|| Payload {
        body,
        weight: mechanism.gravity.map(|g| g * request.payload),
    });
    let probe = Probe::new(evaluator.as_ref(), payload);
    check_home(&probe, &mechanism)?;
    let warnings = warnings_at_home(&probe, &mechanism);
    if request.progress {
        for w in &warnings {
            eprintln!("warning: {w}");
        }
    }
    let threads = thread_count(request.threads)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| CliError::Message(format!("cannot start {threads} threads: {e}")))?;
    let ranges: Vec<[f64; 2]> = mechanism.coordinates.iter().map(|c| c.range).collect();
    let home = mechanism.home();
    let compute = |done: &AtomicUsize| {
        pool.install(|| {
            pairs
                .iter()
                .map(|&pair| SliceMap::compute(&probe, pair, &ranges, &home, grid, done))
                .collect::<Result<Vec<_>, String>>()
        })
    };
    let maps = if request.progress {
        with_progress(pairs.len() * grid * grid, compute)?
    } else {
        compute(&AtomicUsize::new(0))?
    };
    // A slice without a reachable point is explained, not refused: the command writes
    // its files first, so that the user sees why.
    let empty = empty_slices(&maps, &mechanism, &names)?;
    Ok(Maps {
        mechanism,
        names,
        body,
        payload: payload.is_some(),
        grid,
        maps,
        warnings,
        empty,
    })
}

/// Runs the command.
pub fn run(args: &Args) -> Result<(), CliError> {
    let (text, name) = args.spec.source()?;
    let request = Request {
        grid: args.grid,
        payload: args.payload,
        body: args.body.clone(),
        pair: args.pair.clone(),
        threads: args.threads,
        progress: true,
    };
    let Maps {
        mechanism,
        names,
        body,
        payload,
        grid,
        maps,
        empty,
        ..
    } = maps(&text, &name, &request)?;
    // The figures need the rayon pool too.
    let threads = thread_count(args.threads)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| CliError::Message(format!("cannot start {threads} threads: {e}")))?;

    std::fs::create_dir_all(&args.out)
        .map_err(|e| CliError::Message(format!("cannot create {}: {e}", args.out.display())))?;
    let csv_path = args.out.join("workspace.csv");
    write_file(&csv_path, |out| write_csv(out, &maps, &names))?;
    eprintln!("wrote {}", csv_path.display());
    let units = coordinate_units(&mechanism);
    let axes = Axes {
        names: &names,
        units: &units,
    };
    let force_unit = force_unit(&mechanism);
    let held = if payload {
        let name = mechanism.bodies.get(body).map_or("?", |b| b.name.as_str());
        format!("{} kg on `{name}`", args.payload)
    } else {
        "no payload".to_string()
    };
    let figures: Vec<(PathBuf, _)> = maps
        .iter()
        .map(|map| {
            let (a, b) = map.pair.names(&names)?;
            let title = format!(
                "{}: workspace slice {a} × {b} (others at home), {held}, {grid}×{grid}",
                mechanism.name
            );
            Ok((
                args.out.join(format!("{a}_{b}.png")),
                slice_figure(map, &axes, &title, force_unit)?,
            ))
        })
        .collect::<Result<_, String>>()?;
    pool.install(|| {
        figures.par_iter().try_for_each(|(path, figure)| {
            write_heat_png(path, figure, FIGURE_SIZE.0, FIGURE_SIZE.1)
                .map_err(|e| CliError::Message(e.to_string()))
        })
    })?;
    for (path, _) in &figures {
        eprintln!("wrote {}", path.display());
    }
    print_summary(&mechanism.name, &maps, &names, force_unit, &held)?;
    match empty {
        None => Ok(()),
        Some(why) => Err(CliError::Message(format!(
            "{why}; the CSV and the figures show the slices"
        ))),
    }
}

/// A warning where holding still at home (the mechanism's weight and the payload) already
/// needs more than an actuator's limit: every slice through home starts over it.
fn warnings_at_home(probe: &Probe<'_>, mechanism: &Mechanism) -> Vec<String> {
    let mut warnings = Vec::new();
    let home = mechanism.home();
    let report = probe.evaluate(&home);
    let names = parakin_model::names::Names::of(mechanism);
    let limits: Vec<f64> = mechanism.actuators.iter().map(|a| a.limit).collect();
    for blocker in &report.blockers {
        if let crate::workspace::Blocker::Force(i) = blocker {
            let force = probe.forces_at(&home).and_then(|f| f.get(*i).copied());
            let (Some(f), Some(limit)) = (force, limits.get(*i)) else {
                continue;
            };
            let unit = names.actuators.get(*i).map_or("N", |a| a.force_unit);
            warnings.push(format!(
                "holding still at home needs more than a limit: actuator {} needs {} {unit} \
                 against its limit {} {unit} ({}×) at q = {}",
                names.actuator(*i),
                parakin_model::names::short(f),
                parakin_model::names::short(*limit),
                parakin_model::names::short(f.abs() / limit),
                names.state(&home)
            ));
        }
    }
    warnings
}

/// `--grid` as a count: 2..=[`MAX_GRID`].
fn grid_size(grid: i64) -> Result<usize, CliError> {
    if !(2..=MAX_GRID).contains(&grid) {
        return Err(CliError::Message(format!(
            "--grid must be 2 to {MAX_GRID} points per coordinate, got {grid}"
        )));
    }
    // In 2..=1000: exact.
    Ok(grid as usize)
}

/// `--threads`, or the machine's cores; never more than the cores.
fn thread_count(requested: Option<usize>) -> Result<usize, CliError> {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    match requested {
        None => Ok(cores),
        Some(0) => Err(CliError::Message("--threads must be at least 1".into())),
        Some(n) => Ok(n.min(cores)),
    }
}

/// The payload's body: `name`, or the moving body farthest from the base in the tree
/// (the first such in body order).
pub fn payload_body(mechanism: &Mechanism, name: Option<&str>) -> Result<usize, CliError> {
    let moving: Vec<&str> = mechanism
        .bodies
        .iter()
        .skip(1)
        .map(|b| b.name.as_str())
        .collect();
    match name {
        Some(name) => match mechanism.body_index(name) {
            Some(0) => Err(CliError::Message(format!(
                "--body `{name}` is the fixed base; the payload needs a moving body: {}",
                moving.join(", ")
            ))),
            Some(i) => Ok(i),
            None => Err(CliError::Message(format!(
                "--body: mechanism `{}` has no body `{name}`; its moving bodies are {}",
                mechanism.name,
                moving.join(", ")
            ))),
        },
        None => {
            // Joints are ordered parent first, so one pass gives every depth (a validated
            // mechanism's joints join its bodies; one that does not is refused).
            let mut depth = vec![0usize; mechanism.bodies.len()];
            for joint in &mechanism.joints {
                let parent = depth.get(joint.parent).copied();
                match (parent, depth.get_mut(joint.child)) {
                    (Some(d), Some(child)) => *child = d + 1,
                    _ => {
                        return Err(CliError::Message(format!(
                            "mechanism `{}`: joint `{}` joins a body that does not exist",
                            mechanism.name, joint.name
                        )));
                    }
                }
            }
            let deepest = depth.iter().copied().max().unwrap_or(0);
            depth
                .iter()
                .position(|&d| d == deepest && d > 0)
                .ok_or_else(|| {
                    CliError::Message(format!("mechanism `{}` has no moving body", mechanism.name))
                })
        }
    }
}

/// Home must lie within every stroke (the model cannot check it: it has no kinematics).
fn check_home(probe: &Probe<'_>, mechanism: &Mechanism) -> Result<(), CliError> {
    let home = mechanism.home();
    let units = actuator_units(mechanism);
    match probe.stroke_violations(&home) {
        Err(i) => Err(CliError::Message(format!(
            "the actuator coordinate L{} of `{}` is not finite at home",
            i + 1,
            mechanism.name
        ))),
        Ok(outside) => match outside.first() {
            None => Ok(()),
            Some(&(i, l)) => {
                let (Some(a), Some((unit, _))) = (mechanism.actuators.get(i), units.get(i)) else {
                    return Err(CliError::Message(format!(
                        "home is outside the stroke of actuator L{}, which `{}` does not have",
                        i + 1,
                        mechanism.name
                    )));
                };
                let [lo, hi] = a.stroke_or_unbounded();
                Err(CliError::Message(format!(
                    "home is outside the stroke of actuator #{} `{}`: L{} = {} {} at home, \
                     stroke [{lo}, {hi}]; widen `stroke` in the spec or move home",
                    a.number,
                    a.name,
                    i + 1,
                    crate::floats::format_float(l),
                    unit
                )))
            }
        },
    }
}

/// The error naming every slice without a reachable point, what stopped its points, and
/// where a force limit stopped them, its point closest to every limit: the actuator, its
/// force against its limit and the coordinates there; `None` when every slice has one.
fn empty_slices(
    maps: &[SliceMap],
    mechanism: &Mechanism,
    names: &[String],
) -> Result<Option<String>, CliError> {
    let labels = parakin_model::names::Names::of(mechanism);
    let limits: Vec<f64> = mechanism.actuators.iter().map(|a| a.limit).collect();
    let mut empty = Vec::new();
    for m in maps
        .iter()
        .filter(|m| m.points.iter().all(|p| !p.reachable()))
    {
        let (a, b) = m.pair.names(names)?;
        let why: Vec<String> = m
            .blocker_tally()
            .iter()
            .map(|(kind, count)| format!("{count} {kind}"))
            .collect();
        let mut text = format!("{a} × {b} ({} points: {})", m.points.len(), why.join(", "));
        let best = m
            .coordinates()
            .zip(&m.points)
            .filter_map(|(xy, p)| p.holding.map(|h| (xy, h)))
            .min_by(|(_, h), (_, k)| h.utilisation.total_cmp(&k.utilisation));
        if let Some(((x, y), h)) = best {
            let unit = labels
                .actuators
                .get(h.critical)
                .map_or("N", |a| a.force_unit);
            let limit = limits.get(h.critical).copied().unwrap_or(f64::NAN);
            let short = parakin_model::names::short;
            text.push_str(&format!(
                "; its point closest to every limit, {a} = {}, {b} = {}, needs {} {unit} of \
                 actuator {} against its limit {} {unit} ({}×)",
                short(x),
                short(y),
                short(h.critical_force),
                labels.actuator(h.critical),
                short(limit),
                short(h.utilisation)
            ));
        }
        empty.push(text);
    }
    if empty.is_empty() {
        Ok(None)
    } else {
        Ok(Some(format!(
            "no reachable point in slice {}",
            empty.join("; slice ")
        )))
    }
}

/// `N` when every drive is linear, else `N or N·m`.
fn force_unit(mechanism: &Mechanism) -> &'static str {
    if actuator_units(mechanism).iter().all(|(_, f)| *f == "N") {
        "N"
    } else {
        "N or N·m"
    }
}

/// Writes a file atomically through a buffer, the error naming it.
fn write_file(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), CliError> {
    parakin_atomic::write_with(path, write).map_err(CliError::Message)
}

/// Runs `work` with a progress bar on stderr, when stderr is a terminal and the work takes
/// more than a second; `work` counts the finished points of `total` in its argument.
fn with_progress<T: Send>(total: usize, work: impl FnOnce(&AtomicUsize) -> T + Send) -> T {
    let done = AtomicUsize::new(0);
    let finished = AtomicBool::new(false);
    let terminal = std::io::stderr().is_terminal();
    std::thread::scope(|scope| {
        if terminal {
            scope.spawn(|| {
                let start = Instant::now();
                let mut shown = false;
                while !finished.load(Ordering::Acquire) {
                    std::thread::sleep(Duration::from_millis(100));
                    if start.elapsed() >= Duration::from_secs(1)
                        && !finished.load(Ordering::Acquire)
                    {
                        let d = done.load(Ordering::Relaxed);
                        eprint!("\r{}", progress_line(d, total, start.elapsed()));
                        shown = true;
                    }
                }
                if shown {
                    // Clear the bar's line.
                    eprint!("\r\x1b[2K");
                }
            });
        }
        let result = work(&done);
        finished.store(true, Ordering::Release);
        result
    })
}

/// `mapping [########------------]  40%  4000/10000 points  1.2 s`.
fn progress_line(done: usize, total: usize, elapsed: Duration) -> String {
    const WIDTH: usize = 30;
    let fraction = if total == 0 {
        1.0
    } else {
        done as f64 / total as f64
    };
    let filled = ((fraction * WIDTH as f64).round() as usize).min(WIDTH);
    format!(
        "mapping [{}{}] {:3.0}%  {done}/{total} points  {:.1} s",
        "#".repeat(filled),
        "-".repeat(WIDTH - filled),
        fraction * 100.0,
        elapsed.as_secs_f64()
    )
}

/// The per-slice summary on stdout, as a Markdown table.
fn print_summary(
    mechanism: &str,
    maps: &[SliceMap],
    names: &[String],
    unit: &str,
    held: &str,
) -> Result<(), CliError> {
    println!("parakin workspace — `{mechanism}`, {held}; over each slice's reachable points:");
    println!();
    println!("| slice | reachable | min σ_min(J_nr) | max cond(J_nr) | max force ({unit}) |");
    println!("|---|---:|---:|---:|---:|");
    let number = |v: Option<f64>| v.map_or("—".to_string(), |x| format!("{x:.4}"));
    for m in maps {
        let s = m.summary();
        let (a, b) = m.pair.names(names)?;
        println!(
            "| {a} × {b} | {:.1} % | {} | {} | {} |",
            100.0 * s.reachable_fraction,
            number(s.min_sigma_non_redundant),
            number(s.max_condition_non_redundant),
            number(s.max_force),
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_payload_body_is_the_deepest() {
        let m = parakin_model::reference();
        let b = payload_body(&m, None).unwrap_or(0);
        assert!(b > 0);
        assert_eq!(payload_body(&m, Some(&m.bodies[b].name)).ok(), Some(b));
        assert!(payload_body(&m, Some("no_such_body")).is_err());
        assert!(payload_body(&m, Some(&m.bodies[0].name)).is_err());
    }

    #[test]
    fn progress_lines() {
        let line = progress_line(5, 10, Duration::from_millis(1500));
        assert!(
            line.contains(" 50%") && line.contains("5/10 points"),
            "{line}"
        );
        assert!(line.contains(&format!("[{}{}]", "#".repeat(15), "-".repeat(15))));
        assert!(progress_line(0, 0, Duration::ZERO).contains("100%"));
    }

    #[test]
    fn grid_sizes() {
        assert_eq!(grid_size(2).ok(), Some(2));
        assert!(grid_size(1).is_err());
        assert!(grid_size(-3).is_err());
        assert!(grid_size(MAX_GRID + 1).is_err());
    }
}
