//! `parakin check`: everything that makes a valid spec doubtful, in one report — the first
//! thing to run on a new spec. Each finding is located at its spec line, as the spec
//! errors are, and the exit status says the worst: 0 clean, 1 warnings, 2 errors (a spec
//! that does not parse or validate is an error too, reported as every command reports it).
//!
//! The checks, at the spec's nominal parameters:
//! - **forces at home**: the minimum-norm forces f_r that hold the mechanism still at home
//!   against each actuator's `limit` (over it: error; over half of it: warning);
//! - **strokes**: home inside every `stroke` (else error), and the actuator coordinates at
//!   every corner of the coordinate ranges (outside: warning; the closest margin said);
//! - **conditioning of J_nr**: σ_min and the condition number of the position actuators'
//!   Jacobian at home, the range corners and 2000 Halton points of the range box; singular
//!   (σ_min < 1e-6) within the ranges: error; condition above 1000: warning; the pose
//!   closest to singular is named;
//! - **drivetrain modes**: each drive's series spring against the rotor reflected through
//!   its transmission and the load the actuator moves at home, f = √(k·(1/m_rotor +
//!   1/m_load))/2π with damping ratio ζ = c/(2·√(k·m)); above the 500 Hz Nyquist frequency
//!   of the 1 kHz loop: warning (the loop cannot act on it, it aliases into the force
//!   readings); above a fifth of the loop rate (200 Hz, where the loop's one-period delay
//!   alone lags 72°): warning (the force loop's gain is held down for it);
//! - **masses and inertias in scale**: a part (body, limb link, crank) 30× heavier or
//!   lighter than the median part: warning (the unit-slip case: g for kg); a body's
//!   principal moment of inertia above m·r² (r: the farthest of its points from its centre
//!   of mass), which no body of that mass and size has, or below 1e-3·m·r² (its mass
//!   all within 3 % of its size): warning.

use super::shared::{CliError, SpecArg};
use nalgebra::DMatrix;
use parakin_model::names::{Names, short};
use parakin_model::{Driven, Mechanism, SpecItem};
use parakin_runtime::distribution::{Dims, DistributionSettings, minimum_norm_forces};
use parakin_sim::evaluator::{Evaluator, Interpreted};
use std::process::ExitCode;

/// Arguments of `parakin check`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    spec: SpecArg,
}

/// How bad a finding is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Severity {
    /// A check passed; its numbers.
    Ok,
    /// Doubtful: the spec works, but probably not as meant.
    Warning,
    /// The mechanism cannot work as specified.
    Error,
}

/// One finding, at a spec item.
#[derive(Debug, Clone, PartialEq)]
pub struct Finding {
    /// How bad.
    pub severity: Severity,
    /// Where in the spec.
    pub item: SpecItem,
    /// What was found, with numbers.
    pub message: String,
    /// What to do about it.
    pub hint: Option<String>,
}

impl Finding {
    fn new(severity: Severity, item: SpecItem, message: String) -> Self {
        Self {
            severity,
            item,
            message,
            hint: None,
        }
    }

    fn hint(mut self, hint: &str) -> Self {
        self.hint = Some(hint.to_string());
        self
    }
}

/// Runs the command and returns its exit code.
pub fn run(args: &Args) -> Result<ExitCode, CliError> {
    let mechanism = args.spec.mechanism()?;
    let findings = check(&mechanism);
    print!("{}", render(&mechanism, &findings));
    let worst = findings.iter().map(|f| f.severity).max();
    Ok(match worst {
        Some(Severity::Error) => ExitCode::from(2),
        Some(Severity::Warning) => ExitCode::from(1),
        _ => ExitCode::SUCCESS,
    })
}

/// The report: `file:line:column: warning: message`, the spec line, the hint; then the
/// checks that passed and a summary line.
pub fn render(mechanism: &Mechanism, findings: &[Finding]) -> String {
    use std::fmt::Write as _;
    let mut out = String::new();
    let (errors, warnings) = (
        findings
            .iter()
            .filter(|f| f.severity == Severity::Error)
            .count(),
        findings
            .iter()
            .filter(|f| f.severity == Severity::Warning)
            .count(),
    );
    for f in findings.iter().filter(|f| f.severity != Severity::Ok) {
        let place = mechanism.locations.locate(f.item);
        let kind = if f.severity == Severity::Error {
            "error"
        } else {
            "warning"
        };
        let _ = writeln!(
            out,
            "{}:{}:{}: {kind}: {}",
            place.file, place.line, place.column, f.message
        );
        let _ = writeln!(out, "  {:>4} | {}", place.line, place.text.trim_end());
        if let Some(hint) = &f.hint {
            let _ = writeln!(out, "       = hint: {hint}");
        }
    }
    let passed: Vec<&Finding> = findings
        .iter()
        .filter(|f| f.severity == Severity::Ok)
        .collect();
    if !passed.is_empty() {
        let _ = writeln!(out, "passed:");
        for f in passed {
            let _ = writeln!(out, "  ok: {}", f.message);
        }
    }
    let _ = writeln!(
        out,
        "parakin check `{}` ({} DOF, {} actuators): {errors} error{}, {warnings} warning{}",
        mechanism.name,
        mechanism.dof(),
        mechanism.actuators.len(),
        if errors == 1 { "" } else { "s" },
        if warnings == 1 { "" } else { "s" },
    );
    out
}

/// Every check of a valid mechanism, in the order of the report.
pub fn check(m: &Mechanism) -> Vec<Finding> {
    let e = Interpreted::new(m.clone());
    let names = Names::of(m);
    let mut out = Vec::new();
    out.extend(strokes(m, &e, &names));
    out.extend(forces_at_home(m, &e, &names));
    out.extend(conditioning(m, &e, &names));
    out.extend(drivetrains(m, &e, &names));
    out.extend(masses(m));
    out.extend(inertias(m));
    out
}

/// The minimum-norm forces holding still at `q`; `None` where J_r is singular or a value
/// is not finite.
fn holding_forces(e: &dyn Evaluator, q: &[f64]) -> Option<Vec<f64>> {
    let jr = e.actuator_jacobian(q);
    let tau = e.gravity_forces(q, &e.nominal_parameters());
    let (position, force) = e.role_indices();
    let rows: Vec<f64> = jr.transpose().as_slice().to_vec();
    let dims = Dims {
        actuators: jr.nrows(),
        dof: jr.ncols(),
        position: &position,
        force: &force,
    };
    let mut f = vec![0.0; jr.nrows()];
    minimum_norm_forces(
        &rows,
        &dims,
        tau.as_slice(),
        &DistributionSettings::default(),
        &mut f,
    )
    .ok()?;
    f.iter().all(|v| v.is_finite()).then_some(f)
}

fn forces_at_home(m: &Mechanism, e: &dyn Evaluator, names: &Names) -> Vec<Finding> {
    let home = m.home();
    let Some(f) = holding_forces(e, &home) else {
        return vec![Finding::new(
            Severity::Error,
            SpecItem::Whole,
            "the forces holding the mechanism at home cannot be computed: J_r is singular \
             there"
                .into(),
        )];
    };
    let mut out = Vec::new();
    let mut worst: Option<(usize, f64)> = None;
    for (i, (fi, a)) in f.iter().zip(&m.actuators).enumerate() {
        let share = fi.abs() / a.limit;
        if worst.is_none_or(|(_, s)| share > s) {
            worst = Some((i, share));
        }
        let unit = names.actuators.get(i).map_or("N", |n| n.force_unit);
        let said = format!(
            "actuator {} holds the mechanism still at home with {} {unit}, {} % of its limit {} \
             {unit}",
            names.actuator(i),
            short(*fi),
            short(100.0 * share),
            short(a.limit)
        );
        if share > 1.0 {
            out.push(
                Finding::new(Severity::Error, SpecItem::Actuator(i), said).hint(
                    "the mechanism cannot even hold still: check the masses (units: kg) and the \
                     limit (N or N·m)",
                ),
            );
        } else if share > 0.5 {
            out.push(
                Finding::new(Severity::Warning, SpecItem::Actuator(i), said)
                    .hint("little is left for motion and payload; check the masses and the limit"),
            );
        }
    }
    if out.is_empty()
        && let Some((i, share)) = worst
    {
        out.push(Finding::new(
            Severity::Ok,
            SpecItem::Actuator(i),
            format!(
                "forces at home: the largest is {} % of its limit ({} {} of {})",
                short(100.0 * share),
                short(f.get(i).copied().unwrap_or(0.0)),
                names.actuators.get(i).map_or("N", |n| n.force_unit),
                names.actuator(i)
            ),
        ));
    }
    out
}

/// The corners of the coordinate ranges (for at most 10 coordinates; beyond, each
/// coordinate's two ends with the others at home).
fn corners(m: &Mechanism) -> Vec<Vec<f64>> {
    let n = m.dof();
    let home = m.home();
    if n <= 10 {
        (0..1usize << n)
            .map(|bits| {
                m.coordinates
                    .iter()
                    .enumerate()
                    .map(|(k, c)| {
                        if (bits >> k) & 1 == 0 {
                            c.range[0]
                        } else {
                            c.range[1]
                        }
                    })
                    .collect()
            })
            .collect()
    } else {
        let mut out = Vec::new();
        for (k, c) in m.coordinates.iter().enumerate() {
            for end in c.range {
                let mut q = home.clone();
                if let Some(v) = q.get_mut(k) {
                    *v = end;
                }
                out.push(q);
            }
        }
        out
    }
}

/// Whether every dyad reaches its far point at `q`.
fn dyads_reach(e: &dyn Evaluator, q: &[f64]) -> bool {
    e.dyad_margins(q)
        .iter()
        .all(|&margin| margin >= parakin_model::Dyad::FOLD_MARGIN)
}

fn strokes(m: &Mechanism, e: &dyn Evaluator, names: &Names) -> Vec<Finding> {
    let mut out = Vec::new();
    let home = m.home();
    let at_home = e.actuator_coordinates(&home);
    let corners: Vec<(Vec<f64>, Vec<f64>)> = corners(m)
        .into_iter()
        .filter(|q| dyads_reach(e, q))
        .map(|q| {
            let l = e.actuator_coordinates(&q).as_slice().to_vec();
            (q, l)
        })
        .collect();
    let mut closest: Option<(usize, f64, f64)> = None;
    for (i, a) in m.actuators.iter().enumerate() {
        let Some([lo, hi]) = a.stroke else {
            continue;
        };
        let unit = names.actuators.get(i).map_or("m", |n| n.length_unit);
        let l0 = at_home.get(i).copied().unwrap_or(f64::NAN);
        if !(lo <= l0 && l0 <= hi) {
            out.push(
                Finding::new(
                    Severity::Error,
                    SpecItem::Actuator(i),
                    format!(
                        "actuator {}: home is outside its stroke [{}, {}] {unit}: L = {} {unit} at \
                         home",
                        names.actuator(i),
                        short(lo),
                        short(hi),
                        short(l0)
                    ),
                )
                .hint("widen `stroke` or move home"),
            );
            continue;
        }
        let mut worst: Option<(f64, f64, &Vec<f64>)> = None;
        for (q, l) in &corners {
            let li = l.get(i).copied().unwrap_or(f64::NAN);
            let margin = (li - lo).min(hi - li);
            if worst.is_none_or(|(w, _, _)| margin < w) {
                worst = Some((margin, li, q));
            }
        }
        let Some((margin, li, q)) = worst else {
            continue;
        };
        if margin < 0.0 {
            out.push(
                Finding::new(
                    Severity::Warning,
                    SpecItem::Actuator(i),
                    format!(
                        "actuator {}: at the range corner q = {} its coordinate L = {} {unit} is \
                         outside its stroke [{}, {}] {unit} by {} {unit}",
                        names.actuator(i),
                        names.state(q),
                        short(li),
                        short(lo),
                        short(hi),
                        short(-margin)
                    ),
                )
                .hint("the ranges promise poses the stroke cannot reach: narrow the ranges or widen the stroke"),
            );
        } else if closest.is_none_or(|(_, s, _)| margin / (hi - lo) < s) {
            closest = Some((i, margin / (hi - lo), margin));
        }
    }
    if let Some((i, share, margin)) = closest {
        out.push(Finding::new(
            Severity::Ok,
            SpecItem::Actuator(i),
            format!(
                "strokes at the {} range corners: the closest is {} with {} {} to spare ({} % of \
                 its stroke)",
                corners.len(),
                names.actuator(i),
                short(margin),
                names.actuators.get(i).map_or("m", |n| n.length_unit),
                short(100.0 * share)
            ),
        ));
    }
    out
}

/// The radical inverse of `k` in base `b` (the Halton sequence's coordinate).
fn radical_inverse(mut k: usize, b: usize) -> f64 {
    let (mut value, mut scale) = (0.0, 1.0 / b as f64);
    while k > 0 {
        value += (k % b) as f64 * scale;
        k /= b;
        scale /= b as f64;
    }
    value
}

/// The first primes, one Halton base per coordinate.
const PRIMES: [usize; 16] = [2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41, 43, 47, 53];

/// σ_min and σ_max of J_nr (the position actuators' rows of J_r) at `q`.
fn jnr_singular_values(e: &dyn Evaluator, position: &[usize], q: &[f64]) -> Option<(f64, f64)> {
    let jr = e.actuator_jacobian(q);
    let n = jr.ncols();
    if position.len() != n {
        return None;
    }
    let jnr = DMatrix::from_fn(n, n, |r, c| {
        position
            .get(r)
            .and_then(|&p| jr.get((p, c)))
            .copied()
            .unwrap_or(f64::NAN)
    });
    if jnr.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let s = jnr.singular_values();
    Some((s.min(), s.max()))
}

fn conditioning(m: &Mechanism, e: &dyn Evaluator, names: &Names) -> Vec<Finding> {
    const SAMPLES: usize = 2000;
    let (position, _) = e.role_indices();
    let mut poses = vec![m.home()];
    poses.extend(corners(m));
    poses.extend((1..=SAMPLES).map(|k| {
        m.coordinates
            .iter()
            .enumerate()
            .map(|(i, c)| {
                let u = radical_inverse(k, PRIMES.get(i).copied().unwrap_or(2));
                c.range[0] + u * (c.range[1] - c.range[0])
            })
            .collect()
    }));
    let mut worst: Option<(f64, f64, Vec<f64>)> = None;
    let mut largest_condition: f64 = 0.0;
    let mut evaluated = 0;
    for q in poses {
        if !dyads_reach(e, &q) {
            continue;
        }
        let Some((lo, hi)) = jnr_singular_values(e, &position, &q) else {
            continue;
        };
        evaluated += 1;
        largest_condition = largest_condition.max(if lo > 0.0 { hi / lo } else { f64::INFINITY });
        if worst.as_ref().is_none_or(|(w, _, _)| lo < *w) {
            worst = Some((lo, hi, q));
        }
    }
    let all: Vec<usize> = (0..m.dof()).collect();
    let Some((lo, hi, q)) = worst else {
        return vec![Finding::new(
            Severity::Warning,
            SpecItem::Whole,
            "J_nr could not be evaluated at any pose of the ranges (dyads out of reach?)".into(),
        )];
    };
    let said = format!(
        "J_nr over the ranges ({evaluated} poses: home, the corners, Halton points): smallest \
         σ_min {} at q = {} (condition {}), largest condition {}",
        short(lo),
        names.state(&q),
        short(hi / lo),
        short(largest_condition)
    );
    let item = SpecItem::Coordinate(*all.first().unwrap_or(&0));
    if !(lo >= 1e-6) {
        vec![Finding::new(Severity::Error, item, said).hint(
            "the position actuators lose control of a direction within the ranges: narrow the \
             ranges around the singular pose, or move the anchor points",
        )]
    } else if largest_condition > 1e3 {
        vec![Finding::new(Severity::Warning, item, said).hint(
            "close to singular: forces and position errors grow by the condition number there",
        )]
    } else {
        vec![Finding::new(Severity::Ok, item, said)]
    }
}

/// The inertia each actuator moves at `q`: 1/(J_r·M⁻¹·J_rᵀ)_ii (kg or kg·m²).
fn load_inertias(e: &dyn Evaluator, q: &[f64]) -> Vec<f64> {
    let jr = e.actuator_jacobian(q);
    let mass = e.mass_matrix(q, &e.nominal_parameters());
    let Some(inverse) = mass.try_inverse() else {
        return vec![f64::INFINITY; jr.nrows()];
    };
    let seen = &jr * inverse * jr.transpose();
    (0..jr.nrows())
        .map(|i| {
            let d = seen.get((i, i)).copied().unwrap_or(0.0);
            if d > 0.0 { 1.0 / d } else { f64::INFINITY }
        })
        .collect()
}

fn drivetrains(m: &Mechanism, e: &dyn Evaluator, names: &Names) -> Vec<Finding> {
    const NYQUIST: f64 = 500.0;
    let loads = load_inertias(e, &m.home());
    let mut out = Vec::new();
    let mut modes = Vec::new();
    for (i, a) in m.actuators.iter().enumerate() {
        let Some(d) = a.drive else {
            continue;
        };
        if !(d.stiffness > 0.0 && d.stiffness.is_finite()) {
            continue;
        }
        let r = d.transmission.output_per_motor_radian();
        let rotor = d.rotor_inertia / (r * r);
        let load = loads.get(i).copied().unwrap_or(f64::INFINITY);
        let compliance = 1.0 / rotor + if load.is_finite() { 1.0 / load } else { 0.0 };
        let frequency = (d.stiffness * compliance).sqrt() / std::f64::consts::TAU;
        let effective = 1.0 / compliance;
        let zeta = d.damping / (2.0 * (d.stiffness * effective).sqrt());
        let unit = names
            .actuators
            .get(i)
            .map_or("kg", |n| if n.force_unit == "N" { "kg" } else { "kg·m²" });
        let stiffness_unit = if unit == "kg" { "N/m" } else { "N·m/rad" };
        let said = format!(
            "actuator {}: its drivetrain mode (stiffness {} {stiffness_unit}, rotor {} {unit} \
             through the transmission, load {} {unit} at home) is at {} Hz, damping ratio {}",
            names.actuator(i),
            short(d.stiffness),
            short(rotor),
            short(load),
            short(frequency),
            short(zeta)
        );
        if !frequency.is_finite() {
            continue;
        }
        modes.push((i, frequency, zeta));
        if frequency > NYQUIST {
            out.push(Finding::new(Severity::Warning, SpecItem::Actuator(i), said + ", above the 500 Hz Nyquist frequency of the 1 kHz loop").hint(
                "the loop cannot act on this mode and it aliases into the force readings: check the stiffness (N/m or N·m/rad) and rotor inertia (kg·m²), or damp it",
            ));
        } else if frequency > NYQUIST * 0.4 {
            out.push(Finding::new(Severity::Warning, SpecItem::Actuator(i), said + ", above a fifth of the 1 kHz loop rate").hint(
                "the one-period delay of the loop lags 72° or more there: the force loop's gain is held down for this mode (the runtime's drive model does so), so force tracking is slower; a softer spring or a heavier rotor lowers the mode",
            ));
        }
    }
    if out.is_empty() && !modes.is_empty() {
        let (lo, hi) = modes
            .iter()
            .fold((f64::MAX, f64::MIN), |(lo, hi), (_, f, _)| {
                (lo.min(*f), hi.max(*f))
            });
        let first = modes.first().map_or(0, |(i, _, _)| *i);
        out.push(Finding::new(
            Severity::Ok,
            SpecItem::Actuator(first),
            format!(
                "drivetrain modes of {} drives at {}–{} Hz, below the 500 Hz Nyquist frequency of \
                 the 1 kHz loop and below a fifth of its rate (200 Hz)",
                modes.len(),
                short(lo),
                short(hi)
            ),
        ));
    }
    out
}

/// Every part's mass with what it is: bodies (their index), limb links, cranks.
fn parts(m: &Mechanism) -> Vec<(String, f64, SpecItem)> {
    let mut out = Vec::new();
    for (b, body) in m.bodies.iter().enumerate() {
        if let Some(i) = body.inertia {
            out.push((format!("body `{}`", body.name), i.mass, SpecItem::Body(b)));
        }
    }
    let actuator_of = |driven: Driven| {
        m.actuators
            .iter()
            .position(|a| a.driven == driven)
            .map_or(SpecItem::Whole, SpecItem::Actuator)
    };
    for (k, l) in m.limbs.iter().enumerate() {
        let item = actuator_of(Driven::Limb(k));
        out.push((
            format!("the lower link of limb `{}`", l.name),
            l.lower_link.mass,
            item,
        ));
        out.push((
            format!("the upper link of limb `{}`", l.name),
            l.upper_link.mass,
            item,
        ));
    }
    for (k, d) in m.dyads.iter().enumerate() {
        let item = actuator_of(Driven::Dyad(k));
        out.push((
            format!("the crank of dyad `{}`", d.name),
            d.proximal_link.mass,
            item,
        ));
        out.push((
            format!("the distal link of dyad `{}`", d.name),
            d.distal_link.mass,
            item,
        ));
    }
    out
}

fn masses(m: &Mechanism) -> Vec<Finding> {
    const FACTOR: f64 = 30.0;
    let parts = parts(m);
    let mut weights: Vec<f64> = parts.iter().map(|p| p.1).filter(|w| *w > 0.0).collect();
    if weights.len() < 3 {
        return Vec::new();
    }
    weights.sort_by(f64::total_cmp);
    let median = weights.get(weights.len() / 2).copied().unwrap_or(0.0);
    let mut out = Vec::new();
    for (what, mass, item) in &parts {
        if *mass <= 0.0 {
            continue;
        }
        let ratio = mass / median;
        if !(1.0 / FACTOR..=FACTOR).contains(&ratio) {
            let how = if ratio > 1.0 {
                format!("{}× heavier than", short(ratio))
            } else {
                format!("{}× lighter than", short(1.0 / ratio))
            };
            out.push(
                Finding::new(
                    Severity::Warning,
                    *item,
                    format!(
                        "{what} weighs {} kg, {how} the median part ({} kg of {} parts)",
                        short(*mass),
                        short(median),
                        weights.len()
                    ),
                )
                .hint("a unit slip? masses are in kg (2000 for 2.0 is g for kg)"),
            );
        }
    }
    if out.is_empty() {
        out.push(Finding::new(
            Severity::Ok,
            SpecItem::Whole,
            format!(
                "masses in scale: {} parts from {} to {} kg, median {} kg",
                weights.len(),
                short(weights.first().copied().unwrap_or(0.0)),
                short(weights.last().copied().unwrap_or(0.0)),
                short(median)
            ),
        ));
    }
    out
}

fn inertias(m: &Mechanism) -> Vec<Finding> {
    // Every point of each body, in its own frame.
    let mut points: Vec<Vec<[f64; 3]>> = vec![Vec::new(); m.bodies.len()];
    let mut add = |b: usize, p: [f64; 3]| {
        if let Some(list) = points.get_mut(b) {
            list.push(p);
        }
    };
    for p in &m.points {
        add(p.at.body, p.at.point);
    }
    for j in &m.joints {
        add(j.parent, j.parent_point);
        add(j.child, j.child_point);
    }
    for l in &m.limbs {
        add(l.from.body, l.from.point);
        add(l.to.body, l.to.point);
    }
    for d in &m.dyads {
        add(d.to.body, d.to.point);
    }
    let mut out = Vec::new();
    let mut checked = 0;
    for (b, body) in m.bodies.iter().enumerate() {
        let Some(inertia) = body.inertia else {
            continue;
        };
        let radius = points.get(b).map_or(0.0, |list| {
            list.iter()
                .map(|p| {
                    let d: f64 = p
                        .iter()
                        .zip(&inertia.com)
                        .map(|(x, c)| (x - c).powi(2))
                        .sum();
                    d.sqrt()
                })
                .fold(0.0, f64::max)
        });
        if !(inertia.mass > 0.0 && radius > 0.0) {
            continue;
        }
        let [r0, r1, r2] = inertia.inertia_com;
        let tensor = nalgebra::Matrix3::new(
            r0[0], r0[1], r0[2], r1[0], r1[1], r1[2], r2[0], r2[1], r2[2],
        );
        let moments = tensor.symmetric_eigenvalues();
        let (lo, hi) = (moments.min(), moments.max());
        let scale = inertia.mass * radius * radius;
        checked += 1;
        let said = |what: &str| {
            format!(
                "body `{}`: its largest principal moment of inertia {} kg·m² is {what} m·r² = {} \
                 kg·m² ({} kg, its farthest point {} m from its centre of mass)",
                body.name,
                short(hi),
                short(scale),
                short(inertia.mass),
                short(radius)
            )
        };
        if hi > scale * 1.0000001 {
            out.push(
                Finding::new(Severity::Warning, SpecItem::Body(b), said("above"))
                    .hint("no body of this mass within this radius has it: a unit slip (kg·m² for kg·cm²?) or a misplaced mass or points"),
            );
        } else if hi < 1e-3 * scale {
            out.push(
                Finding::new(
                    Severity::Warning,
                    SpecItem::Body(b),
                    format!("{}; its smallest {} kg·m²", said("below 1e-3 ×"), short(lo)),
                )
                .hint("far too small for the body's mass and size: a unit slip (g·mm² for kg·m²?)"),
            );
        }
    }
    if out.is_empty() && checked > 0 {
        out.push(Finding::new(
            Severity::Ok,
            SpecItem::Whole,
            format!(
                "inertias of {checked} bod{} consistent with their masses and sizes (within \
                 1e-3·m·r² to m·r², r the farthest point's distance)",
                if checked == 1 { "y" } else { "ies" }
            ),
        ));
    }
    out
}

/// The findings' severities, for tests.
#[cfg(test)]
fn severities(findings: &[Finding]) -> Vec<Severity> {
    findings.iter().map(|f| f.severity).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(name: &str) -> (String, Mechanism) {
        let text = std::fs::read_to_string(
            std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("../../model/specs")
                .join(name),
        )
        .expect("spec");
        let m = parakin_model::parse(&text, name).expect("valid");
        (text, m)
    }

    /// The shipped specs pass without errors (a warning says something about the spec; it
    /// is printed for the reader of the test log).
    #[test]
    fn the_shipped_specs_have_no_errors() {
        for name in [
            "three_platform.toml",
            "planar_3rpr.toml",
            "hexapod.toml",
            "five_bar_redundant.toml",
        ] {
            let (_, m) = spec(name);
            let findings = check(&m);
            println!("{}", render(&m, &findings));
            assert!(
                !severities(&findings).contains(&Severity::Error),
                "{name}: {}",
                render(&m, &findings)
            );
            assert!(severities(&findings).contains(&Severity::Ok), "{name}");
        }
    }

    /// The unit slip of the issue: a platform of 2500 kg instead of 2.5 kg. Its mass is out
    /// of scale, its inertia too small for it, and the forces at home over their limits;
    /// each finding at its line.
    #[test]
    fn a_unit_slip_is_found_and_located() {
        let (text, _) = spec("planar_3rpr.toml");
        let slipped = text.replace("mass = 2.5\n", "mass = 2500\n");
        assert_ne!(slipped, text);
        let m = parakin_model::parse(&slipped, "slip.toml").expect("valid");
        let findings = check(&m);
        let report = render(&m, &findings);
        let line = slipped
            .lines()
            .position(|l| l == "name = \"platform\"")
            .expect("line")
            + 1;
        assert!(
            report.contains(&format!(
                "slip.toml:{line}:8: warning: body `platform` weighs 2500 kg, 4167× heavier than the median part (0.6 kg of 9 parts)"
            )),
            "{report}"
        );
        assert!(
            report.contains("error: actuator #1 leg1 holds the mechanism still at home with -9387 N, 1877 % of its limit 500 N"),
            "{report}"
        );
        assert!(
            report.contains(&format!(
                "slip.toml:{line}:8: warning: body `platform`: its largest principal moment of \
                 inertia 0.02 kg·m² is below 1e-3 × m·r²"
            )),
            "{report}"
        );
        assert!(report.ends_with("4 errors, 2 warnings\n"), "{report}");
        assert_eq!(
            findings.iter().map(|f| f.severity).max(),
            Some(Severity::Error)
        );
    }

    #[test]
    fn halton_points_fill_the_unit_interval() {
        assert_eq!(radical_inverse(1, 2), 0.5);
        assert_eq!(radical_inverse(2, 2), 0.25);
        assert_eq!(radical_inverse(1, 3), 1.0 / 3.0);
    }
}
