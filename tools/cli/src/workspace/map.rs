//! A slice mapped: every grid point of a pair of coordinates evaluated in parallel, in a
//! fixed order whatever the number of threads.

use super::point::{PointReport, Probe};
use super::slice::{Pair, configuration, grid};
use rayon::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};

/// One slice's grid and what was found at each point.
#[derive(Debug, Clone, PartialEq)]
pub struct SliceMap {
    /// The two coordinates.
    pub pair: Pair,
    /// The first coordinate's grid values (x).
    pub xs: Vec<f64>,
    /// The second coordinate's grid values (y).
    pub ys: Vec<f64>,
    /// `points[j·nx + i]` at (`xs[i]`, `ys[j]`): x fastest.
    pub points: Vec<PointReport>,
}

/// Per-slice figures over its reachable points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SliceSummary {
    /// Reachable points over all points.
    pub reachable_fraction: f64,
    /// Smallest σ_min of J_nr over the reachable points (`None` with none).
    pub min_sigma_non_redundant: Option<f64>,
    /// Largest condition number of J_nr over the reachable points.
    pub max_condition_non_redundant: Option<f64>,
    /// Largest max |f_r,i| over the reachable points.
    pub max_force: Option<f64>,
}

impl SliceMap {
    /// Evaluates `probe` at every point of the `n`×`n` grid of `pair` over `ranges`, the
    /// other coordinates at `home`, on the current rayon pool; `done` counts the points
    /// finished (for a progress bar). An error where the pair is not two coordinates of
    /// `ranges` and `home`.
    pub fn compute(
        probe: &Probe<'_>,
        pair: Pair,
        ranges: &[[f64; 2]],
        home: &[f64],
        n: usize,
        done: &AtomicUsize,
    ) -> Result<Self, String> {
        let outside = || {
            format!(
                "slice q{} × q{}: the mechanism has {} coordinate ranges and {} home values",
                pair.first + 1,
                pair.second + 1,
                ranges.len(),
                home.len()
            )
        };
        let (Some(&x_range), Some(&y_range)) = (ranges.get(pair.first), ranges.get(pair.second))
        else {
            return Err(outside());
        };
        let xs = grid(x_range, n);
        let ys = grid(y_range, n);
        // x fastest, as `points` is laid out.
        let grid_points: Vec<(f64, f64)> = ys
            .iter()
            .flat_map(|&y| xs.iter().map(move |&x| (x, y)))
            .collect();
        // Each point is computed on its own from its own inputs, and collect() keeps the
        // index order: the result does not depend on the number of threads.
        let points = grid_points
            .into_par_iter()
            .map(|(x, y)| {
                let q = configuration(home, pair, x, y).ok_or_else(outside)?;
                let report = probe.evaluate(&q);
                done.fetch_add(1, Ordering::Relaxed);
                Ok(report)
            })
            .collect::<Result<_, String>>()?;
        Ok(Self {
            pair,
            xs,
            ys,
            points,
        })
    }

    /// The grid values (x, y) of every point, in the order of `points`.
    pub fn coordinates(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.ys
            .iter()
            .flat_map(|&y| self.xs.iter().map(move |&x| (x, y)))
    }

    /// The slice's summary.
    pub fn summary(&self) -> SliceSummary {
        let reachable: Vec<&PointReport> = self.points.iter().filter(|p| p.reachable()).collect();
        let fold = |values: Vec<f64>, pick: fn(f64, f64) -> f64| values.into_iter().reduce(pick);
        SliceSummary {
            reachable_fraction: reachable.len() as f64 / self.points.len().max(1) as f64,
            min_sigma_non_redundant: fold(
                reachable
                    .iter()
                    .filter_map(|p| p.non_redundant.map(|c| c.sigma_min))
                    .collect(),
                f64::min,
            ),
            max_condition_non_redundant: fold(
                reachable
                    .iter()
                    .filter_map(|p| p.non_redundant.map(|c| c.condition))
                    .collect(),
                f64::max,
            ),
            max_force: fold(
                reachable
                    .iter()
                    .filter_map(|p| p.holding.map(|h| h.max_force))
                    .collect(),
                f64::max,
            ),
        }
    }

    /// How many points each kind of blocker stops, in order of first appearance.
    pub fn blocker_tally(&self) -> Vec<(&'static str, usize)> {
        let mut tally: Vec<(&'static str, usize)> = Vec::new();
        for p in &self.points {
            let mut kinds: Vec<&'static str> = p.blockers.iter().map(|b| b.kind()).collect();
            kinds.dedup();
            for kind in kinds {
                match tally.iter_mut().find(|(k, _)| *k == kind) {
                    Some((_, count)) => *count += 1,
                    None => tally.push((kind, 1)),
                }
            }
        }
        tally
    }
}
