//! The trajectory itself ([`TrajectoryDescription`]): the motion of every coordinate of a
//! mechanism, in the order of q, and its samples; the default one of any mechanism. The
//! description's parser (`parse`) builds it, and the parse and load of `super` return it;
//! it knows neither.

use super::motion::{CoordinateMotion, Point, Sinusoid};
use crate::mechanism::Mechanism;

/// The length of the default trajectory's cycle, s.
pub const DEFAULT_DURATION: f64 = 16.0;
/// The default trajectory's amplitude as a fraction of the distance from home to the nearer
/// range bound.
pub const DEFAULT_FRACTION: f64 = 0.5;

/// A trajectory in every coordinate of a mechanism, in the order of q.
#[derive(Debug, Clone, PartialEq)]
pub struct TrajectoryDescription {
    pub(super) duration: f64,
    pub(super) names: Vec<String>,
    pub(super) motions: Vec<CoordinateMotion>,
}

/// q, q̇ and q̈ of every coordinate at one time.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// q.
    pub q: Vec<f64>,
    /// q̇.
    pub qd: Vec<f64>,
    /// q̈.
    pub qdd: Vec<f64>,
}

impl TrajectoryDescription {
    /// The default trajectory of `mechanism` (see the [module documentation](super)): every
    /// coordinate a sinusoid about home of a distinct frequency, within its range.
    pub fn default_for(mechanism: &Mechanism) -> TrajectoryDescription {
        let motions = mechanism
            .coordinates
            .iter()
            .enumerate()
            .map(|(i, c)| {
                let room = (c.home - c.range[0]).min(c.range[1] - c.home).max(0.0);
                CoordinateMotion::Sinusoid(Sinusoid {
                    offset: c.home,
                    amplitude: DEFAULT_FRACTION * room,
                    period: DEFAULT_DURATION / (i + 1) as f64,
                    phase: 0.0,
                })
            })
            .collect();
        TrajectoryDescription {
            duration: DEFAULT_DURATION,
            names: coordinate_names(mechanism),
            motions,
        }
    }

    /// Every coordinate held at home for `duration` seconds.
    pub fn at_home(mechanism: &Mechanism, duration: f64) -> TrajectoryDescription {
        TrajectoryDescription {
            duration,
            names: coordinate_names(mechanism),
            motions: mechanism
                .coordinates
                .iter()
                .map(|c| CoordinateMotion::Hold(c.home))
                .collect(),
        }
    }

    /// How long the trajectory is run, s.
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// The number of coordinates.
    pub fn dof(&self) -> usize {
        self.motions.len()
    }

    /// The coordinates' names, in the order of q.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// The motion of each coordinate, in the order of q.
    pub fn motions(&self) -> &[CoordinateMotion] {
        &self.motions
    }

    /// q, q̇, q̈ at time `t` (s); defined for every t.
    pub fn sample(&self, t: f64) -> Sample {
        let points: Vec<Point> = self.motions.iter().map(|m| m.at(t)).collect();
        Sample {
            q: points.iter().map(|p| p.q).collect(),
            qd: points.iter().map(|p| p.qd).collect(),
            qdd: points.iter().map(|p| p.qdd).collect(),
        }
    }

    /// The coordinates whose motion leaves the range `mechanism` gives them, as
    /// (coordinate index, lowest q, highest q); empty when the trajectory stays inside.
    pub fn range_violations(&self, mechanism: &Mechanism) -> Vec<(usize, f64, f64)> {
        self.motions
            .iter()
            .zip(&mechanism.coordinates)
            .enumerate()
            .filter_map(|(i, (m, c))| {
                let (lo, hi) = m.extremes();
                (!(lo >= c.range[0] && hi <= c.range[1])).then_some((i, lo, hi))
            })
            .collect()
    }
}

pub(super) fn coordinate_names(mechanism: &Mechanism) -> Vec<String> {
    mechanism
        .coordinates
        .iter()
        .map(|c| c.name.clone())
        .collect()
}
