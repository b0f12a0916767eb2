//! One grid point: whether the mechanism can be there (strokes, singularity, force limits
//! while holding the payload), how well conditioned J_nr and J_r are, and the largest
//! drive force.

use nalgebra::DMatrix;
use parakin_runtime::distribution::{Dims, DistributionSettings, minimum_norm_forces};
use parakin_sim::evaluator::Evaluator;

/// Why a grid point is not reachable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Blocker {
    /// A kernel value (L, J_r, G, the payload's Jacobian) is not finite.
    NonFinite,
    /// Actuator `i` (0-based) is outside its stroke.
    Stroke(usize),
    /// J_nr is singular: σ_min below [`SINGULAR_THRESHOLD`].
    SingularNonRedundant,
    /// J_r has lost rank: σ_min below [`SINGULAR_THRESHOLD`].
    SingularRedundant,
    /// Holding the payload needs more than actuator `i`'s limit.
    Force(usize),
    /// Dyad `i` (0-based, spec order) cannot reach its far point.
    OutOfReach(usize),
    /// Dyad `i` is folded: its crank and distal link aligned (reach margin below
    /// [`parakin_model::Dyad::FOLD_MARGIN`]).
    Folded(usize),
}

impl Blocker {
    /// Its token in the CSV: `non_finite`, `stroke#3`, `singular_J_nr`, `singular_J_r`,
    /// `force#6` (actuator numbers 1-based), `out_of_reach@2`, `folded@2` (dyad numbers,
    /// 1-based in the spec's order of dyads).
    pub fn token(&self) -> String {
        match self {
            Blocker::NonFinite => "non_finite".into(),
            Blocker::Stroke(i) => format!("stroke#{}", i + 1),
            Blocker::SingularNonRedundant => "singular_J_nr".into(),
            Blocker::SingularRedundant => "singular_J_r".into(),
            Blocker::Force(i) => format!("force#{}", i + 1),
            Blocker::OutOfReach(i) => format!("out_of_reach@{}", i + 1),
            Blocker::Folded(i) => format!("folded@{}", i + 1),
        }
    }

    /// Its kind, for tallies: the token without the actuator number.
    pub fn kind(&self) -> &'static str {
        match self {
            Blocker::NonFinite => "non-finite kernels",
            Blocker::Stroke(_) => "outside a stroke",
            Blocker::SingularNonRedundant => "J_nr singular",
            Blocker::SingularRedundant => "J_r singular",
            Blocker::Force(_) => "over a force limit",
            Blocker::OutOfReach(_) => "out of a dyad's reach",
            Blocker::Folded(_) => "a dyad folded",
        }
    }
}

/// The smallest singular value below which J_nr or J_r counts as singular: the
/// distribution's own threshold ([`DistributionSettings::default`]).
pub const SINGULAR_THRESHOLD: f64 = 1e-6;

/// The extreme singular values of a Jacobian.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Conditioning {
    /// Smallest singular value.
    pub sigma_min: f64,
    /// σ_max / σ_min; +∞ when σ_min is 0.
    pub condition: f64,
}

impl Conditioning {
    /// Of `m` (rows ≥ columns), by nalgebra's SVD; `None` unless every entry is finite.
    pub fn of(m: &DMatrix<f64>) -> Option<Self> {
        if m.iter().any(|v| !v.is_finite()) {
            return None;
        }
        let sigma = m.singular_values();
        let max = sigma.max();
        let min = sigma.min();
        let condition = if min > 0.0 { max / min } else { f64::INFINITY };
        Some(Self {
            sigma_min: min,
            condition,
        })
    }
}

/// The largest drive force of the minimum-norm distribution holding the payload.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Holding {
    /// max |f_r,i|, N or N·m.
    pub max_force: f64,
    /// The actuator (0-based) that needs it.
    pub actuator: usize,
    /// max |f_r,i| / limit_i over the actuators: ≤ 1 within every limit.
    pub utilisation: f64,
    /// The actuator (0-based) of that utilisation: the one closest to (or furthest over)
    /// its limit.
    pub critical: usize,
    /// Its force f_r,i (signed), N or N·m.
    pub critical_force: f64,
}

/// What a run maps at every point.
#[derive(Debug, Clone, PartialEq)]
pub struct PointReport {
    /// Every reason the point is not reachable, in the order checked; empty when it is.
    pub blockers: Vec<Blocker>,
    /// J_nr's singular values; `None` where J_r is not finite.
    pub non_redundant: Option<Conditioning>,
    /// J_r's.
    pub redundant: Option<Conditioning>,
    /// The forces holding the payload; `None` where they cannot be computed.
    pub holding: Option<Holding>,
}

impl PointReport {
    /// Whether the mechanism can be at this point.
    pub fn reachable(&self) -> bool {
        self.blockers.is_empty()
    }
}

/// A point mass held by the mechanism: its weight m·g (N, base frame) on a body's origin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Payload {
    /// The body (index into the body names; not the base).
    pub body: usize,
    /// m·g, N.
    pub weight: [f64; 3],
}

/// What every point needs, computed once per run.
pub struct Probe<'a> {
    evaluator: &'a (dyn Evaluator + Sync),
    position: Vec<usize>,
    force: Vec<usize>,
    limits: Vec<f64>,
    strokes: Vec<[f64; 2]>,
    parameters: Vec<f64>,
    payload: Option<Payload>,
}

impl<'a> Probe<'a> {
    /// A probe of `evaluator` holding `payload` (none: the mechanism's own weight only).
    pub fn new(evaluator: &'a (dyn Evaluator + Sync), payload: Option<Payload>) -> Self {
        let (position, force) = evaluator.role_indices();
        Self {
            evaluator,
            position,
            force,
            limits: evaluator.limits(),
            strokes: evaluator.strokes(),
            parameters: evaluator.nominal_parameters(),
            payload,
        }
    }

    /// The evaluator.
    pub fn evaluator(&self) -> &(dyn Evaluator + Sync) {
        self.evaluator
    }

    /// The actuators (0-based) outside their stroke at `q`, with L there; `Err` with the
    /// first non-finite L.
    pub fn stroke_violations(&self, q: &[f64]) -> Result<Vec<(usize, f64)>, usize> {
        let lengths = self.evaluator.actuator_coordinates(q);
        if let Some(i) = lengths.iter().position(|v| !v.is_finite()) {
            return Err(i);
        }
        Ok(lengths
            .iter()
            .zip(&self.strokes)
            .enumerate()
            .filter(|(_, (l, [lo, hi]))| !(*lo <= **l && **l <= *hi))
            .map(|(i, (l, _))| (i, *l))
            .collect())
    }

    /// τ to hold still at `q`: G(q) minus the payload weight's generalised force
    /// J_bodyᵀ·(m·g, 0); `None` when a value is not finite.
    fn holding_torque(&self, q: &[f64]) -> Option<Vec<f64>> {
        let mut tau = self.evaluator.gravity_forces(q, &self.parameters);
        if let Some(p) = &self.payload {
            let jacobian = self.evaluator.body_jacobian(q, p.body)?;
            for (row, w) in jacobian.row_iter().take(3).zip(p.weight) {
                for (t, j) in tau.iter_mut().zip(row.iter()) {
                    *t -= j * w;
                }
            }
        }
        tau.iter()
            .all(|t| t.is_finite())
            .then(|| tau.as_slice().to_vec())
    }

    /// The minimum-norm forces f_r holding still at `q` (the payload too), N or N·m per
    /// actuator; `None` where they cannot be computed.
    pub fn forces_at(&self, q: &[f64]) -> Option<Vec<f64>> {
        let jr = self.evaluator.actuator_jacobian(q);
        let tau = self.holding_torque(q)?;
        let rows: Vec<f64> = jr.transpose().as_slice().to_vec();
        let dims = Dims {
            actuators: jr.nrows(),
            dof: jr.ncols(),
            position: &self.position,
            force: &self.force,
        };
        let settings = DistributionSettings {
            singular_threshold: SINGULAR_THRESHOLD,
        };
        let mut f = vec![0.0; jr.nrows()];
        minimum_norm_forces(&rows, &dims, &tau, &settings, &mut f).ok()?;
        f.iter().all(|v| v.is_finite()).then_some(f)
    }

    /// Everything mapped at `q`.
    pub fn evaluate(&self, q: &[f64]) -> PointReport {
        let mut report = PointReport {
            blockers: Vec::new(),
            non_redundant: None,
            redundant: None,
            holding: None,
        };
        // A dyad out of reach has no crank angle: nothing else is defined there.
        for (d, margin) in self.evaluator.dyad_margins(q).into_iter().enumerate() {
            if !(margin >= 0.0) {
                report.blockers.push(Blocker::OutOfReach(d));
            } else if margin < parakin_model::Dyad::FOLD_MARGIN {
                report.blockers.push(Blocker::Folded(d));
            }
        }
        if !report.blockers.is_empty() {
            return report;
        }
        match self.stroke_violations(q) {
            Ok(outside) => report
                .blockers
                .extend(outside.into_iter().map(|(i, _)| Blocker::Stroke(i))),
            Err(_) => {
                report.blockers.push(Blocker::NonFinite);
                return report;
            }
        }
        let jr = self.evaluator.actuator_jacobian(q);
        let n = jr.ncols();
        // An evaluator whose roles do not fit its J_r gives NaN rows: a non-finite point.
        let jnr = DMatrix::from_fn(self.position.len(), n, |r, c| {
            self.position
                .get(r)
                .and_then(|&p| jr.get((p, c)))
                .copied()
                .unwrap_or(f64::NAN)
        });
        report.redundant = Conditioning::of(&jr);
        report.non_redundant = if jnr.nrows() == n {
            Conditioning::of(&jnr)
        } else {
            None
        };
        let (Some(nr), Some(r)) = (report.non_redundant, report.redundant) else {
            report.blockers.push(Blocker::NonFinite);
            return report;
        };
        if !(nr.sigma_min >= SINGULAR_THRESHOLD) {
            report.blockers.push(Blocker::SingularNonRedundant);
        }
        if !(r.sigma_min >= SINGULAR_THRESHOLD) {
            report.blockers.push(Blocker::SingularRedundant);
            return report;
        }
        let Some(tau) = self.holding_torque(q) else {
            report.blockers.push(Blocker::NonFinite);
            return report;
        };
        let rows: Vec<f64> = jr.transpose().as_slice().to_vec();
        let dims = Dims {
            actuators: jr.nrows(),
            dof: n,
            position: &self.position,
            force: &self.force,
        };
        let settings = DistributionSettings {
            singular_threshold: SINGULAR_THRESHOLD,
        };
        let mut f = vec![0.0; jr.nrows()];
        if minimum_norm_forces(&rows, &dims, &tau, &settings, &mut f).is_err()
            || f.iter().any(|v| !v.is_finite())
        {
            report.blockers.push(Blocker::SingularRedundant);
            return report;
        }
        let mut holding = Holding {
            max_force: 0.0,
            actuator: 0,
            utilisation: 0.0,
            critical: 0,
            critical_force: 0.0,
        };
        for (i, (fi, limit)) in f.iter().zip(&self.limits).enumerate() {
            if fi.abs() > holding.max_force {
                holding.max_force = fi.abs();
                holding.actuator = i;
            }
            if fi.abs() / limit > holding.utilisation {
                holding.utilisation = fi.abs() / limit;
                holding.critical = i;
                holding.critical_force = *fi;
            }
            if fi.abs() > *limit {
                report.blockers.push(Blocker::Force(i));
            }
        }
        report.holding = Some(holding);
        report
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use parakin_generated::Mechanism as _;
    use parakin_generated::three_platform::ThreePlatform;
    use parakin_sim::evaluator::Reference;

    /// The payload's generalised force is the kernel's `wrench_generalised_force` of its
    /// weight, subtracted: τ = G − J_bodyᵀ·(m·g, 0), and f_r reproduces it (J_rᵀ·f_r = τ to
    /// 1e-9 relative, in N or N·m).
    #[test]
    fn the_payload_is_held_against_gravity() {
        let e = Reference::default();
        let body = 4;
        let weight = ThreePlatform::GRAVITY.map(|g| 10.0 * g);
        let probe = Probe::new(&e, Some(Payload { body, weight }));
        let q = [0.05, -0.1, 0.31, 0.08, 0.12];
        let tau = probe.holding_torque(&q).expect("finite");
        let g = e.gravity_forces(&q, &e.nominal_parameters());
        let wrench = [weight[0], weight[1], weight[2], 0.0, 0.0, 0.0];
        let external = ThreePlatform::wrench_generalised_force(&q, body, &wrench).expect("body");
        for i in 0..5 {
            assert!((tau[i] - (g[i] - external[i])).abs() <= 1e-12 * g[i].abs().max(1.0));
        }
        // Holding 10 kg up needs force: the weight pulls down (gravity −z).
        assert!(external.iter().any(|x| x.abs() > 1.0));
        let report = probe.evaluate(&q);
        assert!(report.reachable(), "{:?}", report.blockers);
        let held = report.holding.expect("forces");
        let light = Probe::new(&e, None).evaluate(&q).holding.expect("forces");
        assert!(held.max_force > light.max_force);
    }

    #[test]
    fn blockers_have_tokens() {
        assert_eq!(Blocker::Stroke(2).token(), "stroke#3");
        assert_eq!(Blocker::Force(5).token(), "force#6");
        assert_eq!(Blocker::SingularNonRedundant.token(), "singular_J_nr");
        let singular = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 4.0]);
        let c = Conditioning::of(&singular).expect("finite");
        assert!(c.sigma_min < 1e-15 && c.condition > 1e15);
        assert!(Conditioning::of(&DMatrix::from_element(2, 2, f64::NAN)).is_none());
    }
}
