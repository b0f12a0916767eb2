//! The actuators' limits checked along a run: every planned force against its actuator's
//! `limit`, every actuator coordinate against its `stroke`. A [`LimitScan`] collects, per
//! actuator, how many samples break a limit, the first and the worst, and says it as
//! warnings with numbers: which actuator, the value against the limit, at which t and q.

use parakin_model::names::{Names, short};

/// Where a sample was taken: at time `t` (a run) or at one configuration (`eval`).
#[derive(Debug, Clone, PartialEq)]
pub struct At {
    /// Time, s; `None` for a single configuration.
    pub t: Option<f64>,
    /// The configuration.
    pub q: Vec<f64>,
}

/// One actuator's violations of one limit.
#[derive(Debug, Clone, PartialEq, Default)]
struct Tally {
    /// Samples over the limit.
    count: usize,
    /// The first sample over it.
    first: Option<At>,
    /// The worst: the value, how far over (in units of the value), and where.
    worst: Option<(f64, f64, At)>,
}

impl Tally {
    fn add(&mut self, value: f64, excess: f64, at: &At) {
        self.count += 1;
        if self.first.is_none() {
            self.first = Some(at.clone());
        }
        if self.worst.as_ref().is_none_or(|(_, e, _)| excess > *e) {
            self.worst = Some((value, excess, at.clone()));
        }
    }
}

/// What a scan found over a run.
#[derive(Debug, Clone, PartialEq)]
pub struct LimitScan {
    names: Names,
    limits: Vec<f64>,
    strokes: Vec<Option<[f64; 2]>>,
    forces: Vec<Tally>,
    coordinates: Vec<Tally>,
    samples: usize,
    /// Whether the first sample broke a limit.
    start_over: bool,
    /// What the forces are, in the warnings: `planned force f_r`.
    force_label: String,
}

impl LimitScan {
    /// A scan of the actuators of `mechanism`, the forces named `force_label` in its
    /// warnings.
    pub fn new(mechanism: &parakin_model::Mechanism, force_label: &str) -> Self {
        let a = mechanism.actuators.len();
        Self {
            names: Names::of(mechanism),
            limits: mechanism.actuators.iter().map(|a| a.limit).collect(),
            strokes: mechanism.actuators.iter().map(|a| a.stroke).collect(),
            forces: vec![Tally::default(); a],
            coordinates: vec![Tally::default(); a],
            samples: 0,
            start_over: false,
            force_label: force_label.to_string(),
        }
    }

    /// Records one sample: the planned forces `forces` and the actuator coordinates
    /// `coordinates` (either may be empty) at `at`.
    pub fn sample(&mut self, forces: &[f64], coordinates: &[f64], at: &At) {
        self.samples += 1;
        let before = self.violations();
        for ((f, limit), tally) in forces.iter().zip(&self.limits).zip(&mut self.forces) {
            if !(f.abs() <= *limit) {
                tally.add(*f, f.abs() - limit, at);
            }
        }
        for ((l, stroke), tally) in coordinates
            .iter()
            .zip(&self.strokes)
            .zip(&mut self.coordinates)
        {
            if let Some([lo, hi]) = stroke {
                let excess = (lo - l).max(l - hi);
                if !(excess <= 0.0) {
                    tally.add(*l, excess, at);
                }
            }
        }
        if self.samples == 1 && self.violations() > before {
            self.start_over = true;
        }
    }

    /// Samples over a limit, counted per actuator and limit.
    fn violations(&self) -> usize {
        self.forces
            .iter()
            .chain(&self.coordinates)
            .map(|t| t.count)
            .sum()
    }

    /// Whether the first sample (the start of a run) broke a limit.
    pub fn over_at_start(&self) -> bool {
        self.start_over
    }

    /// Whether no sample broke a limit.
    pub fn is_clean(&self) -> bool {
        self.forces
            .iter()
            .chain(&self.coordinates)
            .all(|t| t.count == 0)
    }

    /// The samples recorded.
    pub fn samples(&self) -> usize {
        self.samples
    }

    fn place(&self, at: &At) -> String {
        match at.t {
            Some(t) => format!("at t = {} s, q = {}", short(t), self.names.state(&at.q)),
            None => format!("at q = {}", self.names.state(&at.q)),
        }
    }

    fn how_often(&self, tally: &Tally) -> String {
        if self.samples <= 1 {
            return String::new();
        }
        let first = tally
            .first
            .as_ref()
            .and_then(|at| at.t)
            .map_or(String::new(), |t| {
                format!(", the first at t = {} s", short(t))
            });
        format!(
            "; {} of {} samples over it{first}",
            tally.count, self.samples
        )
    }

    /// One warning per actuator and limit broken, the worst sample's numbers.
    pub fn warnings(&self) -> Vec<String> {
        let mut out = Vec::new();
        for (i, tally) in self.forces.iter().enumerate() {
            let (Some((value, _, at)), Some(limit)) = (&tally.worst, self.limits.get(i)) else {
                continue;
            };
            let unit = self.names.actuators.get(i).map_or("N", |a| a.force_unit);
            out.push(format!(
                "actuator {}: {} {} {unit} is over its limit {} {unit} ({}×) {}{}",
                self.names.actuator(i),
                self.force_label,
                short(*value),
                short(*limit),
                short(value.abs() / limit),
                self.place(at),
                self.how_often(tally)
            ));
        }
        for (i, tally) in self.coordinates.iter().enumerate() {
            let (Some((value, excess, at)), Some(Some([lo, hi]))) =
                (&tally.worst, self.strokes.get(i))
            else {
                continue;
            };
            let unit = self.names.actuators.get(i).map_or("m", |a| a.length_unit);
            out.push(format!(
                "actuator {}: coordinate L = {} {unit} is outside its stroke [{}, {}] {unit} \
                 by {} {unit} {}{}",
                self.names.actuator(i),
                short(*value),
                short(*lo),
                short(*hi),
                short(*excess),
                self.place(at),
                self.how_often(tally)
            ));
        }
        out
    }

    /// The warnings as JSON strings.
    pub fn warnings_json(&self) -> serde_json::Value {
        serde_json::Value::Array(
            self.warnings()
                .into_iter()
                .map(serde_json::Value::String)
                .collect(),
        )
    }

    /// Prints the warnings on stderr, each `warning: …`.
    pub fn print(&self) {
        for w in self.warnings() {
            eprintln!("warning: {w}");
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_force_over_its_limit_is_said_with_numbers() {
        let m = parakin_model::reference();
        let mut scan = LimitScan::new(&m, "planned force f_r");
        let q = m.home();
        let mut f = vec![10.0; 7];
        scan.sample(
            &f,
            &[],
            &At {
                t: Some(0.0),
                q: q.clone(),
            },
        );
        assert!(scan.is_clean());
        f[5] = -1500.0;
        scan.sample(
            &f,
            &[],
            &At {
                t: Some(0.5),
                q: q.clone(),
            },
        );
        f[5] = -1200.0;
        scan.sample(&f, &[], &At { t: Some(1.0), q });
        let w = scan.warnings();
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(
            w[0].starts_with(
                "actuator #6 l1: planned force f_r -1500 N is over its limit 1000 N (1.5×) \
                 at t = 0.5 s, q = (beta = 0"
            ),
            "{}",
            w[0]
        );
        assert!(
            w[0].ends_with("2 of 3 samples over it, the first at t = 0.5 s"),
            "{}",
            w[0]
        );
    }

    #[test]
    fn a_coordinate_outside_its_stroke_is_said_with_numbers() {
        let m = parakin_model::parse(
            include_str!("../../../model/specs/planar_3rpr.toml"),
            "planar_3rpr.toml",
        )
        .expect("spec");
        let mut scan = LimitScan::new(&m, "planned force f_r");
        scan.sample(
            &[],
            &[0.9, 0.5, 0.5, 0.2],
            &At {
                t: None,
                q: m.home(),
            },
        );
        let w = scan.warnings();
        assert_eq!(w.len(), 2, "{w:?}");
        assert!(
            w[0].starts_with(
                "actuator #1 leg1: coordinate L = 0.9 m is outside its stroke [0.25, 0.8] m \
                 by 0.1 m at q = (x = 0"
            ),
            "{}",
            w[0]
        );
        assert!(
            w[1].contains("#4 leg4") && w[1].contains("by 0.05 m"),
            "{}",
            w[1]
        );
    }
}
