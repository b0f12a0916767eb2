//! A trajectory file as written (serde structs with spans) and its resolution against a
//! mechanism: names to coordinates, expressions to numbers, every check located.

use std::collections::HashMap;

use serde::Deserialize;
use toml::Spanned;

use super::motion::{CoordinateMotion, Sinusoid, Waypoints};
use super::whole::{TrajectoryDescription, coordinate_names};
use crate::diagnostic::{Diags, Source, Span};
use crate::expr;
use crate::mechanism::{Coordinate, Mechanism};
use crate::raw::{self, SStr, SVal, SVec, Value};
use crate::resolve::{map_span, text_base};
use crate::suggest;

/// The whole trajectory file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawTrajectory {
    #[serde(default)]
    trajectory: Option<Spanned<Section>>,
    #[serde(default)]
    coordinate: Vec<Spanned<RawCoordinate>>,
}

/// `[trajectory]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Section {
    #[serde(default)]
    duration: Option<SVal>,
}

/// `[[coordinate]]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCoordinate {
    name: SStr,
    #[serde(default)]
    offset: Option<SVal>,
    #[serde(default)]
    amplitude: Option<SVal>,
    #[serde(default)]
    period: Option<SVal>,
    #[serde(default)]
    phase: Option<SVal>,
    #[serde(default)]
    waypoints: Option<Spanned<Vec<SVec>>>,
}

/// Parses the TOML, turning a syntax or shape error into a diagnostic.
pub(super) fn raw(source: &str, diags: &mut Diags) -> Option<RawTrajectory> {
    raw::parse_as::<RawTrajectory>(source, diags)
}

/// Resolves a parsed trajectory against `mechanism`; `Err` with every problem found.
pub(super) fn resolve(
    raw: &RawTrajectory,
    source: &Source,
    mechanism: &Mechanism,
) -> Result<TrajectoryDescription, Diags> {
    let mut r = Resolver {
        source,
        mechanism,
        diags: Diags::default(),
    };
    let trajectory = r.trajectory(raw);
    match trajectory {
        Some(t) if r.diags.is_empty() => Ok(t),
        _ => {
            if r.diags.is_empty() {
                r.diags.error(
                    0..0,
                    "internal error: the trajectory failed without a diagnostic",
                );
            }
            Err(r.diags)
        }
    }
}

struct Resolver<'s, 't, 'm> {
    source: &'s Source<'t>,
    mechanism: &'m Mechanism,
    diags: Diags,
}

impl Resolver<'_, '_, '_> {
    fn trajectory(&mut self, raw: &RawTrajectory) -> Option<TrajectoryDescription> {
        let section = raw.trajectory.as_ref();
        let duration = match section.and_then(|s| s.get_ref().duration.as_ref()) {
            None => Some(None),
            Some(value) => self.positive(value, "duration").map(Some),
        };

        let mut motions: Vec<CoordinateMotion> = self
            .mechanism
            .coordinates
            .iter()
            .map(|c| CoordinateMotion::Hold(c.home))
            .collect();
        let mut listed: HashMap<usize, Span> = HashMap::new();
        let mut ok = true;
        for entry in &raw.coordinate {
            let entry = entry.get_ref();
            let Some(index) = self.coordinate(&entry.name, &mut listed) else {
                // Still check the rest of the entry, without a range to check it against.
                let _ = self.motion(entry, None);
                ok = false;
                continue;
            };
            let coordinate = self.mechanism.coordinates.get(index);
            match (self.motion(entry, coordinate), motions.get_mut(index)) {
                (Some(motion), Some(slot)) => *slot = motion,
                _ => ok = false,
            }
        }

        let duration = match duration? {
            Some(d) => d,
            None => {
                let natural = motions
                    .iter()
                    .filter_map(CoordinateMotion::natural_duration)
                    .fold(0.0, f64::max);
                if !(natural > 0.0) && ok {
                    let at = section.map_or(0..0, |s| s.span());
                    self.diags.error_hint(
                        at,
                        "the trajectory has no length: it moves no coordinate over time",
                        "give `duration = …` (s) in `[trajectory]`",
                    );
                    return None;
                }
                natural
            }
        };
        ok.then(|| TrajectoryDescription {
            duration,
            names: coordinate_names(self.mechanism),
            motions,
        })
    }

    /// The index of the coordinate `name`, reporting an unknown or a repeated one.
    fn coordinate(&mut self, name: &SStr, listed: &mut HashMap<usize, Span>) -> Option<usize> {
        let coordinates = &self.mechanism.coordinates;
        let Some(index) = coordinates.iter().position(|c| &c.name == name.get_ref()) else {
            let known: Vec<&str> = coordinates.iter().map(|c| c.name.as_str()).collect();
            self.diags.error_hint(
                name.span(),
                format!(
                    "unknown coordinate `{}` of mechanism `{}`",
                    name.get_ref(),
                    self.mechanism.name
                ),
                suggest::unknown_hint(name.get_ref(), "coordinates", &known),
            );
            return None;
        };
        if let Some(first) = listed.get(&index) {
            let line = self.source.line(first.start);
            self.diags.error_hint(
                name.span(),
                format!("duplicate coordinate `{}`", name.get_ref()),
                format!(
                    "the first `{}` is at line {line}; list each coordinate once",
                    name.get_ref()
                ),
            );
            return None;
        }
        listed.insert(index, name.span());
        Some(index)
    }

    /// The motion of one entry, checked against its coordinate's range where known.
    fn motion(
        &mut self,
        entry: &RawCoordinate,
        coordinate: Option<&Coordinate>,
    ) -> Option<CoordinateMotion> {
        let name = entry.name.get_ref();
        let sinusoid_fields = [
            ("amplitude", &entry.amplitude),
            ("period", &entry.period),
            ("offset", &entry.offset),
            ("phase", &entry.phase),
        ];
        match &entry.waypoints {
            Some(waypoints) => {
                let mut clash = false;
                for (field, value) in sinusoid_fields {
                    if let Some(value) = value {
                        self.diags.error_hint(
                            value.span(),
                            format!("coordinate `{name}` has both `waypoints` and `{field}`"),
                            "a coordinate follows either a sinusoid (`amplitude`, `period`, \
                             optional `offset`, `phase`) or `waypoints`, not both",
                        );
                        clash = true;
                    }
                }
                let waypoints = self.waypoints(waypoints, coordinate);
                if clash {
                    return None;
                }
                waypoints.map(CoordinateMotion::Waypoints)
            }
            None => self
                .sinusoid(entry, coordinate)
                .map(CoordinateMotion::Sinusoid),
        }
    }

    fn sinusoid(
        &mut self,
        entry: &RawCoordinate,
        coordinate: Option<&Coordinate>,
    ) -> Option<Sinusoid> {
        let name = entry.name.get_ref();
        let (Some(amplitude_value), Some(period_value)) = (&entry.amplitude, &entry.period) else {
            let missing: Vec<&str> = [("amplitude", &entry.amplitude), ("period", &entry.period)]
                .iter()
                .filter(|(_, v)| v.is_none())
                .map(|(f, _)| *f)
                .collect();
            let what = if entry.offset.is_none() && entry.phase.is_none() && missing.len() == 2 {
                format!("coordinate `{name}` has no motion")
            } else {
                format!(
                    "the sinusoid of coordinate `{name}` is missing `{}`",
                    missing.join("` and `")
                )
            };
            self.diags.error_hint(
                entry.name.span(),
                what,
                "give `amplitude` and `period` (a sinusoid, optional `offset` and `phase`) or \
                 `waypoints = [[t, q], …]`",
            );
            return None;
        };
        let amplitude = self.number(amplitude_value);
        let period = self.positive(period_value, "period");
        let phase = match &entry.phase {
            Some(v) => self.number(v),
            None => Some(0.0),
        };
        let offset = match (&entry.offset, coordinate) {
            (Some(v), _) => self.number(v),
            (None, Some(c)) => Some(c.home),
            (None, None) => Some(0.0),
        };
        let sinusoid = Sinusoid {
            offset: offset?,
            amplitude: amplitude?,
            period: period?,
            phase: phase?,
        };
        let coordinate = coordinate?;
        let (lo, hi) = CoordinateMotion::Sinusoid(sinusoid).extremes();
        let [min, max] = coordinate.range;
        let (bad, reached, highest) = if hi > max {
            (true, hi, true)
        } else if lo < min {
            (true, lo, false)
        } else {
            (false, 0.0, false)
        };
        if bad {
            // Point at the amplitude unless the offset alone is outside.
            let at = match &entry.offset {
                Some(offset) if !(min..=max).contains(&sinusoid.offset) => offset.span(),
                _ => amplitude_value.span(),
            };
            let t = sinusoid.time_of_extreme(highest);
            self.diags.error_hint(
                at,
                format!(
                    "coordinate `{name}` leaves its range [{min}, {max}]: the sinusoid reaches \
                     {reached} at t = {} s",
                    round(t)
                ),
                format!(
                    "offset ± |amplitude| = {} ± {} must lie within [{min}, {max}]",
                    sinusoid.offset,
                    sinusoid.amplitude.abs()
                ),
            );
            return None;
        }
        Some(sinusoid)
    }

    fn waypoints(
        &mut self,
        list: &Spanned<Vec<SVec>>,
        coordinate: Option<&Coordinate>,
    ) -> Option<Waypoints> {
        let items = list.get_ref();
        if items.is_empty() {
            self.diags.error_hint(
                list.span(),
                "`waypoints` is empty",
                "write `waypoints = [[t0, q0], [t1, q1], …]`, at least one",
            );
            return None;
        }
        let mut points: Vec<(f64, f64)> = Vec::with_capacity(items.len());
        let mut ok = true;
        // The previous waypoint's time, where it was valid, with its span.
        let mut previous: Option<(f64, Span)> = None;
        for item in items {
            let [t_value, q_value] = item.get_ref().as_slice() else {
                self.diags.error_hint(
                    item.span(),
                    format!("a waypoint needs 2 values, found {}", item.get_ref().len()),
                    "write each waypoint as `[t, q]` (s, then rad or m)",
                );
                ok = false;
                previous = None;
                continue;
            };
            let t = self.number(t_value);
            let q = self.number(q_value);
            let (Some(t), Some(q)) = (t, q) else {
                ok = false;
                previous = None;
                continue;
            };
            if t < 0.0 {
                self.diags.error_hint(
                    t_value.span(),
                    format!("waypoint time {t} is negative"),
                    "the trajectory starts at t = 0; waypoint times are ≥ 0",
                );
                ok = false;
            }
            let out_of_order = previous.as_ref().filter(|(before, _)| !(t > *before));
            if let Some((before, at)) = out_of_order {
                let line = self.source.line(at.start);
                self.diags.error_hint(
                    t_value.span(),
                    format!("waypoint time {t} is not after the previous one, {before}"),
                    format!(
                        "waypoint times must strictly increase (the previous waypoint is at \
                         line {line})"
                    ),
                );
                ok = false;
            }
            previous = Some((t, t_value.span()));
            if let Some(c) = coordinate {
                let [min, max] = c.range;
                if !(min..=max).contains(&q) && ok {
                    self.diags.error_hint(
                        q_value.span(),
                        format!(
                            "coordinate `{}` leaves its range [{min}, {max}]: waypoint q = {q} \
                             at t = {t} s",
                            c.name
                        ),
                        format!("waypoints of `{}` must lie within [{min}, {max}]", c.name),
                    );
                    ok = false;
                }
            }
            points.push((t, q));
        }
        if !ok {
            return None;
        }
        let waypoints = Waypoints::new(points);
        if waypoints.is_none() {
            self.diags.error(
                list.span(),
                "internal error: waypoints accepted here but refused by `Waypoints::new`",
            );
        }
        waypoints
    }

    /// A positive number (`duration`, `period`).
    fn positive(&mut self, value: &SVal, field: &str) -> Option<f64> {
        let v = self.number(value)?;
        if !(v > 0.0) {
            self.diags.error_hint(
                value.span(),
                format!("`{field}` must be positive, got {v}"),
                format!("give `{field}` in seconds, greater than 0"),
            );
            return None;
        }
        Some(v)
    }

    /// A finite number: a TOML number, or an expression of the spec's parameters.
    fn number(&mut self, value: &SVal) -> Option<f64> {
        let span = value.span();
        match value.get_ref() {
            Value::Number(v) if v.is_finite() => Some(*v),
            Value::Number(v) => {
                self.diags.error_hint(
                    span,
                    format!("value `{v}` is not finite"),
                    "every number of a trajectory must be finite",
                );
                None
            }
            Value::Expr(text) => self.expression(text, span),
        }
    }

    fn expression(&mut self, text: &str, span: Span) -> Option<f64> {
        let base = text_base(self.source.text, &span, text);
        let parsed = match expr::parse(text) {
            Ok(e) => e,
            Err(e) => {
                self.diags
                    .push(map_span(base, &span, &e.span), e.message, e.hint);
                return None;
            }
        };
        let parameters = &self.mechanism.parameters;
        let mut known = true;
        for (name, inner) in parsed.names() {
            if !parameters.iter().any(|(p, _)| p == name) {
                let names: Vec<&str> = parameters.iter().map(|(p, _)| p.as_str()).collect();
                self.diags.error_hint(
                    map_span(base, &span, &inner),
                    format!("unknown parameter `{name}`"),
                    suggest::unknown_hint(name, "the spec's parameters", &names),
                );
                known = false;
            }
        }
        if !known {
            return None;
        }
        let lookup = |name: &str| self.mechanism.parameter(name);
        match parsed.eval(&lookup) {
            Ok(v) => Some(v),
            Err(e) => {
                self.diags
                    .push(map_span(base, &span, &e.span), e.message, e.hint);
                None
            }
        }
    }
}

/// A time for a message: rounded to 1 µs, so that 4.000000000000001 reads 4.
fn round(t: f64) -> f64 {
    (t * 1e6).round() / 1e6
}
