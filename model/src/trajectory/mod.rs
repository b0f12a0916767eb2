//! Trajectories in a mechanism's coordinates: a TOML description, parsed and checked
//! against a [`Mechanism`] with the same located diagnostics as a spec, and evaluated with
//! exact q, q̇, q̈ at any time.
//!
//! # The format
//!
//! ```toml
//! [trajectory]
//! duration = 16          # s, optional: default the longest period or last waypoint time
//!
//! [[coordinate]]         # a sinusoid: q = offset + amplitude·sin(2π·t/period + phase)
//! name = "beta"
//! offset = 0.0           # optional, default the coordinate's home
//! amplitude = 0.05
//! period = 16            # s, positive
//! phase = 0              # rad, optional, default 0
//!
//! [[coordinate]]         # waypoints (t, q): rest-to-rest quintic blends
//! name = "s"
//! waypoints = [[0, 0.30], [4, 0.32], [8, 0.30]]
//! ```
//!
//! - `[trajectory]` is optional; its one field `duration` (positive) is how long the
//!   trajectory is run (`parakin swing` samples t ∈ [0, duration]). Without it the duration
//!   is the longest period or last waypoint time of the coordinates listed; a trajectory
//!   that lists none needs it.
//! - `[[coordinate]]`: `name` (a coordinate of the spec, each at most once) and either the
//!   sinusoid's `amplitude` and `period` (with optional `offset` and `phase`) or
//!   `waypoints`. Coordinates not listed stay at their home.
//! - `waypoints`: a list of `[t, q]`, at least one, times ≥ 0 and strictly increasing.
//!   Consecutive waypoints are joined by the quintic q = q_k + (q_{k+1} − q_k)·s(τ),
//!   s(τ) = 10τ³ − 15τ⁴ + 6τ⁵, τ = (t − t_k)/(t_{k+1} − t_k): velocity and acceleration
//!   are zero at every waypoint (the coordinate comes to rest there), and each segment is
//!   monotone. Before the first waypoint q holds its value, after the last one too.
//! - Every number is a TOML number or, as in specs, a string holding an expression of the
//!   spec's parameters and `pi` (`"pi/8"`, `"2*a1"`). NaN and infinities are errors.
//! - Every motion must stay within its coordinate's `range` at all times — the whole
//!   sinusoid, offset ± |amplitude|, since the trajectory is defined for every t, and every
//!   waypoint (the quintic segments never go beyond their end points, so that check is
//!   exact). A violation is reported at the amplitude or the waypoint that leaves the range.
//!
//! Unknown fields, wrong types, unknown coordinates (with a did-you-mean hint), duplicates,
//! non-positive periods or durations and non-increasing waypoint times are errors, all those
//! of a phase reported together, located `file:line:column` with a hint ([`SpecError`]).
//!
//! # The default trajectory
//!
//! [`TrajectoryDescription::default_for`] moves every coordinate, so that any spec has a
//! trajectory: coordinate i (0-based, in the order of q) follows
//!
//! ```text
//!     q_i(t) = home_i + a_i·sin(2π·(i + 1)·t / 16 s),   a_i = ½·min(home_i − min_i, max_i − home_i),
//! ```
//!
//! over one 16 s cycle ([`DEFAULT_DURATION`]): all coordinates start at home at t = 0 and
//! return there at t = 16 s, with distinct frequencies (1, 2, 3, … cycles per 16 s) so that
//! they move independently. Each stays within half the distance from home to its nearer
//! range bound ([`DEFAULT_FRACTION`]), so inside the range by construction; a coordinate
//! whose home lies on a range bound has a_i = 0 and stays at home.

// `!(x > 0.0)` is deliberate: it is true for NaN, which must fail the check.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod motion;
mod parse;
mod whole;

pub use motion::{CoordinateMotion, Point, Sinusoid, Waypoints};
pub use whole::{DEFAULT_DURATION, DEFAULT_FRACTION, Sample, TrajectoryDescription};

use crate::diagnostic::{Diags, Source, SpecError};
use crate::mechanism::Mechanism;
use crate::text::{check_text, spec_text};

/// Parses a trajectory description for `mechanism`; `file_name` is what diagnostics call
/// the file. Every problem of the failing phase is reported, located.
pub fn parse(
    source: &str,
    file_name: &str,
    mechanism: &Mechanism,
) -> Result<TrajectoryDescription, SpecError> {
    let src = Source::new(source, file_name);
    check_text(&src)?;
    let mut diags = Diags::default();
    let Some(raw) = parse::raw(source, &mut diags) else {
        return Err(diags.into_error(&src));
    };
    parse::resolve(&raw, &src, mechanism).map_err(|d| d.into_error(&src))
}

/// Reads and parses a trajectory file for `mechanism`; an unreadable file is a
/// [`SpecError`] naming the path.
pub fn load(
    path: &std::path::Path,
    mechanism: &Mechanism,
) -> Result<TrajectoryDescription, SpecError> {
    let bytes =
        std::fs::read(path).map_err(|e| SpecError::unreadable_file(path, "trajectory", &e))?;
    let name = path.display().to_string();
    parse(spec_text(&bytes, &name)?, &name, mechanism)
}
