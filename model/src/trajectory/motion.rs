//! The motion of one coordinate: held, a sinusoid, or waypoints blended by rest-to-rest
//! quintics. Plain math with exact derivatives, defined at every time.

use std::f64::consts::{FRAC_PI_2, TAU};

/// Position, velocity and acceleration of one coordinate at one time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Point {
    /// q (rad or m).
    pub q: f64,
    /// q̇.
    pub qd: f64,
    /// q̈.
    pub qdd: f64,
}

/// How one coordinate moves.
#[derive(Debug, Clone, PartialEq)]
pub enum CoordinateMotion {
    /// Stays at this value (the coordinate's home when the trajectory does not list it).
    Hold(f64),
    /// q = offset + amplitude·sin(2π·t/period + phase).
    Sinusoid(Sinusoid),
    /// Rest-to-rest quintic blends between waypoints.
    Waypoints(Waypoints),
}

/// q = offset + amplitude·sin(2π·t/period + phase), for every t.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sinusoid {
    /// The centre (rad or m).
    pub offset: f64,
    /// The amplitude (rad or m); its sign only shifts the phase by π.
    pub amplitude: f64,
    /// The period, s (positive).
    pub period: f64,
    /// The phase at t = 0, rad.
    pub phase: f64,
}

/// Waypoints (t, q) with strictly increasing times, joined by rest-to-rest quintics:
/// between t_k and t_{k+1}, with h = t_{k+1} − t_k and τ = (t − t_k)/h,
///
/// ```text
///     q = q_k + (q_{k+1} − q_k)·s(τ),   s(τ) = 10τ³ − 15τ⁴ + 6τ⁵,
///     q̇ = (q_{k+1} − q_k)·30τ²(1 − τ)² / h,
///     q̈ = (q_{k+1} − q_k)·60τ(1 − τ)(1 − 2τ) / h²,
/// ```
///
/// so velocity and acceleration are zero at every waypoint, and each segment is monotone
/// (s′ ≥ 0): q never leaves the interval of its two waypoints. Before the first waypoint q
/// holds the first value, after the last the last one.
#[derive(Debug, Clone, PartialEq)]
pub struct Waypoints {
    points: Vec<(f64, f64)>,
}

impl Waypoints {
    /// The waypoints, when there is at least one, all are finite and the times strictly
    /// increase; `None` otherwise.
    pub fn new(points: Vec<(f64, f64)>) -> Option<Self> {
        let finite = points.iter().all(|(t, q)| t.is_finite() && q.is_finite());
        let increasing = points.windows(2).all(|w| match w {
            [a, b] => a.0 < b.0,
            _ => true,
        });
        (finite && increasing && !points.is_empty()).then_some(Waypoints { points })
    }

    /// The waypoints (t, q), times strictly increasing.
    pub fn points(&self) -> &[(f64, f64)] {
        &self.points
    }

    /// The time of the last waypoint.
    pub fn last_time(&self) -> f64 {
        self.points.last().map_or(0.0, |p| p.0)
    }

    fn at(&self, t: f64) -> Point {
        let rest = |q: f64| Point {
            q,
            qd: 0.0,
            qdd: 0.0,
        };
        let Some((&(t0, q0), &(tn, qn))) = self.points.first().zip(self.points.last()) else {
            return rest(0.0);
        };
        if !(t > t0) {
            return rest(q0);
        }
        if t >= tn {
            return rest(qn);
        }
        // The segment [t_k, t_{k+1}) holding t: t0 < t < tn, so 1 ≤ k + 1 < len.
        let next = self.points.partition_point(|&(tk, _)| tk <= t);
        let (Some(&(ta, qa)), Some(&(tb, qb))) =
            (self.points.get(next.wrapping_sub(1)), self.points.get(next))
        else {
            return rest(qn);
        };
        let h = tb - ta;
        let tau = (t - ta) / h;
        let delta = qb - qa;
        let one_minus = 1.0 - tau;
        let s = tau * tau * tau * (10.0 + tau * (-15.0 + 6.0 * tau));
        let sd = 30.0 * tau * tau * one_minus * one_minus;
        let sdd = 60.0 * tau * one_minus * (1.0 - 2.0 * tau);
        Point {
            q: qa + delta * s,
            qd: delta * sd / h,
            qdd: delta * sdd / (h * h),
        }
    }
}

impl Sinusoid {
    fn omega(&self) -> f64 {
        TAU / self.period
    }

    fn at(&self, t: f64) -> Point {
        let omega = self.omega();
        let (sin, cos) = (omega * t + self.phase).sin_cos();
        Point {
            q: self.offset + self.amplitude * sin,
            qd: self.amplitude * omega * cos,
            qdd: -self.amplitude * omega * omega * sin,
        }
    }

    /// The first time t ≥ 0 at which the sinusoid reaches its maximum (`highest`) or its
    /// minimum: where 2π·t/period + phase ≡ ±π/2 (mod 2π), the sign that of the amplitude.
    pub fn time_of_extreme(&self, highest: bool) -> f64 {
        let up = (self.amplitude >= 0.0) == highest;
        let target = if up { FRAC_PI_2 } else { -FRAC_PI_2 };
        let angle = (target - self.phase).rem_euclid(TAU);
        angle / self.omega()
    }
}

impl CoordinateMotion {
    /// q, q̇, q̈ at time `t` (s), for any t.
    pub fn at(&self, t: f64) -> Point {
        match self {
            CoordinateMotion::Hold(q) => Point {
                q: *q,
                qd: 0.0,
                qdd: 0.0,
            },
            CoordinateMotion::Sinusoid(s) => s.at(t),
            CoordinateMotion::Waypoints(w) => w.at(t),
        }
    }

    /// The lowest and the highest q over all times, exactly: offset ∓ |amplitude| for a
    /// sinusoid, the extreme waypoints for waypoints (each quintic segment is monotone).
    pub fn extremes(&self) -> (f64, f64) {
        match self {
            CoordinateMotion::Hold(q) => (*q, *q),
            CoordinateMotion::Sinusoid(s) => {
                (s.offset - s.amplitude.abs(), s.offset + s.amplitude.abs())
            }
            CoordinateMotion::Waypoints(w) => w
                .points
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &(_, q)| {
                    (lo.min(q), hi.max(q))
                }),
        }
    }

    /// The natural length of the motion: a sinusoid's period, the last waypoint's time, and
    /// none for a held coordinate.
    pub fn natural_duration(&self) -> Option<f64> {
        match self {
            CoordinateMotion::Hold(_) => None,
            CoordinateMotion::Sinusoid(s) => Some(s.period),
            CoordinateMotion::Waypoints(w) => Some(w.last_time()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quintic_segments_are_rest_to_rest() {
        let w = Waypoints::new(vec![(1.0, 0.3), (3.0, 0.5), (4.0, 0.2)]).expect("valid");
        let m = CoordinateMotion::Waypoints(w);
        for (t, q) in [(0.0, 0.3), (1.0, 0.3), (3.0, 0.5), (4.0, 0.2), (9.0, 0.2)] {
            assert_eq!(
                m.at(t),
                Point {
                    q,
                    qd: 0.0,
                    qdd: 0.0
                },
                "t = {t}"
            );
        }
        // Midway, s = 1/2, ṡ = 30/16 / h, s̈ = 0.
        let mid = m.at(2.0);
        assert!((mid.q - 0.4).abs() < 1e-15);
        assert!((mid.qd - 0.2 * 30.0 / 16.0 / 2.0).abs() < 1e-15);
        assert!(mid.qdd.abs() < 1e-15);
        assert_eq!(m.extremes(), (0.2, 0.5));
    }

    #[test]
    fn invalid_waypoints_are_refused() {
        assert!(Waypoints::new(vec![]).is_none());
        assert!(Waypoints::new(vec![(0.0, 0.0), (0.0, 1.0)]).is_none());
        assert!(Waypoints::new(vec![(1.0, 0.0), (0.5, 1.0)]).is_none());
        assert!(Waypoints::new(vec![(0.0, f64::NAN)]).is_none());
        assert!(Waypoints::new(vec![(0.0, 1.0)]).is_some());
    }

    #[test]
    fn the_sinusoid_peaks_where_it_says() {
        for (amplitude, phase) in [(0.1, 0.0), (-0.1, 0.3), (0.2, -2.0), (0.05, 7.0)] {
            let s = Sinusoid {
                offset: 0.3,
                amplitude,
                period: 4.0,
                phase,
            };
            let (lo, hi) = CoordinateMotion::Sinusoid(s).extremes();
            let t_hi = s.time_of_extreme(true);
            let t_lo = s.time_of_extreme(false);
            assert!((0.0..4.0).contains(&t_hi) && (0.0..4.0).contains(&t_lo));
            assert!((s.at(t_hi).q - hi).abs() < 1e-15, "{amplitude} {phase}");
            assert!((s.at(t_lo).q - lo).abs() < 1e-15, "{amplitude} {phase}");
        }
    }
}
