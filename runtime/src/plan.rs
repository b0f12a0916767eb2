//! The plan of one control period ([`Planner::plan`] → [`Plan`]): what every controller
//! needs from the generated kernels, evaluated at the *desired* state (q, q̇, q̈) of the
//! trajectory with the controller's own (nominal) inertial parameters — the kernel cycle
//! ([`crate::kernel_cycle`]), the actuator rates and accelerations, and the desired forces
//! clipped to the limits. The plan is
//! a feed-forward, independent of the noisy measurements; [`PlanGuard`] refuses a
//! near-singular one.
//!
//! The [`Planner`] itself (the distribution, parameters and weights it plans with) is
//! defined below the kernel cycle, which runs with it, and re-exported here.

use crate::cycle::{KernelCycle, kernel_cycle};
use crate::drive::DriveSet;
use crate::guard::{GuardCounts, bump};
use crate::measurement::Measurement;
pub use crate::planner::Planner;
use crate::state::State;
use parakin_distribution::{DistributionError, clip_to_limits};
use parakin_kernel::Mechanism;

/// The plan of one control period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plan<const N: usize, const A: usize, const R: usize> {
    /// Desired q, q̇, q̈.
    pub state: State<N>,
    /// Desired actuator coordinates L(q) (m or rad).
    pub position: [f64; A],
    /// Desired actuator rates L̇ = J_r·q̇.
    pub rate: [f64; A],
    /// Desired actuator accelerations L̈ = J_r·q̈ + J̇_r·q̇.
    pub acceleration: [f64; A],
    /// τ_req = M·q̈ + c + G.
    pub tau_req: [f64; N],
    /// f_nr = J_nr⁻ᵀ·τ_req (position actuators alone).
    pub non_redundant: [f64; N],
    /// The desired forces: the minimum-norm distribution f_r clipped to the limits (the
    /// paper's force protection).
    pub forces: [f64; A],
    /// K_c (N×R).
    pub kc: [[f64; R]; N],
    /// K_sync (R×N).
    pub ksync: [[f64; N]; R],
}

impl<M: Mechanism<N, A, P>, const N: usize, const A: usize, const P: usize, const R: usize>
    Planner<M, N, A, P, R>
{
    /// The plan at `state`: the kernel cycle ([`kernel_cycle`]: L, J_r, J̇_r·q̇, M, c, G,
    /// τ_req, f_nr, f_r, K_c, K_sync), the actuator rates J_r·q̇ and accelerations
    /// J_r·q̈ + J̇_r·q̇, and the clipping of f_r to the limits.
    pub fn plan(&self, state: &State<N>) -> Result<Plan<N, A, R>, DistributionError> {
        let mut cycle = KernelCycle::zeros();
        kernel_cycle(self, state, &mut cycle)?;
        let rate = cycle.jr.map(|row| dot(&row, &state.qd));
        // L̈ = J_r·q̈ + J̇_r·q̇, row by row onto the bias J̇_r·q̇.
        let mut acceleration = cycle.jdot_qd;
        for (a, row) in acceleration.iter_mut().zip(&cycle.jr) {
            *a += dot(row, &state.qdd);
        }
        let mut forces = cycle.f_r;
        clip_to_limits(&mut forces, &M::LIMITS);
        Ok(Plan {
            state: *state,
            position: cycle.l,
            rate,
            acceleration,
            tau_req: cycle.tau_req,
            non_redundant: cycle.f_nr,
            forces,
            kc: cycle.kc,
            ksync: cycle.ksync,
        })
    }
}

impl<M: Mechanism<N, A, P>, const N: usize, const A: usize, const P: usize, const R: usize>
    Planner<M, N, A, P, R>
{
    /// The plan at `state` behind `guard` ([`PlanGuard`]): refused when J_nr or J_r has its
    /// smallest singular value under `guard.threshold` (an approaching singularity) or when
    /// the state or the kernels are not finite; then the last safe plan is held, at rest.
    /// Errors only when no plan has been safe yet, or on a configuration error (a bad
    /// weight, a wrong partition), which no holding fixes.
    pub fn plan_guarded(
        &self,
        state: &State<N>,
        guard: &mut PlanGuard<N, A, R>,
    ) -> Result<Plan<N, A, R>, DistributionError> {
        let mut planner = Self {
            distributor: self.distributor,
            parameters: self.parameters,
            we: self.we,
            wu: self.wu,
            mechanism: core::marker::PhantomData,
        };
        let settings = &mut planner.distributor.settings;
        if guard.threshold > settings.singular_threshold {
            settings.singular_threshold = guard.threshold;
        }
        let finite = state
            .q
            .iter()
            .chain(&state.qd)
            .chain(&state.qdd)
            .all(|x| x.is_finite());
        let outcome = if finite {
            planner.plan(state)
        } else {
            Err(DistributionError::NonFinite {
                what: "state",
                index: 0,
            })
        };
        let error = match outcome {
            Ok(plan) if plan_is_finite(&plan) => {
                guard.last_safe = Some(plan);
                guard.holding = false;
                return Ok(plan);
            }
            Ok(_) => DistributionError::NonFinite {
                what: "plan",
                index: 0,
            },
            Err(e) => e,
        };
        match error {
            DistributionError::SingularNonRedundant { .. }
            | DistributionError::SingularRedundant { .. } => bump(&mut guard.counts.singular_plan),
            DistributionError::NonFinite { .. } | DistributionError::Numerical(_) => {
                bump(&mut guard.counts.non_finite_command)
            }
            _ => return Err(error),
        }
        guard.holding = true;
        guard.last_error = Some(error);
        match guard.last_safe {
            Some(safe) => Ok(safe.at_rest()),
            None => Err(error),
        }
    }
}

fn plan_is_finite<const N: usize, const A: usize, const R: usize>(plan: &Plan<N, A, R>) -> bool {
    let vectors = plan
        .position
        .iter()
        .chain(&plan.rate)
        .chain(&plan.acceleration)
        .chain(&plan.tau_req)
        .chain(&plan.non_redundant)
        .chain(&plan.forces);
    vectors
        .chain(plan.kc.iter().flatten())
        .chain(plan.ksync.iter().flatten())
        .all(|x| x.is_finite())
}

/// The singularity guard of a planner ([`Planner::plan_guarded`]): the threshold, the last
/// safe plan and the counts of refused plans.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanGuard<const N: usize, const A: usize, const R: usize> {
    /// σ_min of J_nr (and of J_r) under which a plan counts as too close to a singularity
    /// and is refused. Default 1e-3 (the reference robot's swing keeps σ_min(J_nr) ≥ 0.3
    /// and σ_min(J_r) ≥ 0.4); never below the distribution's own threshold.
    pub threshold: f64,
    last_safe: Option<Plan<N, A, R>>,
    holding: bool,
    last_error: Option<DistributionError>,
    counts: GuardCounts,
}

impl<const N: usize, const A: usize, const R: usize> Default for PlanGuard<N, A, R> {
    fn default() -> Self {
        Self::new(1e-3)
    }
}

impl<const N: usize, const A: usize, const R: usize> PlanGuard<N, A, R> {
    /// A guard refusing plans with σ_min under `threshold`.
    pub const fn new(threshold: f64) -> Self {
        Self {
            threshold,
            last_safe: None,
            holding: false,
            last_error: None,
            counts: GuardCounts::ZERO,
        }
    }

    /// Whether the last call refused its plan and returned the held one.
    pub fn holding(&self) -> bool {
        self.holding
    }

    /// Why the most recent refused plan was refused.
    pub fn last_error(&self) -> Option<DistributionError> {
        self.last_error
    }

    /// The counts (`singular_plan`, and `non_finite_command` for non-finite states).
    pub fn counts(&self) -> GuardCounts {
        self.counts
    }
}

impl<const N: usize, const A: usize, const R: usize> Plan<N, A, R> {
    /// The same plan brought to rest: positions, forces and matrices kept, rates and
    /// accelerations zero (what a refused plan degrades to).
    pub fn at_rest(&self) -> Self {
        Self {
            state: State::at_rest(self.state.q),
            rate: [0.0; A],
            acceleration: [0.0; A],
            ..*self
        }
    }

    /// The measurement that a plant following this plan exactly would report at `time`:
    /// drive positions x = L_d + F_des/k (the planned drivetrain deflection; L_d for an
    /// ideal force source), rates L̇_d and forces F_des. The controllers' errors are then
    /// zero: what remains of their command is the model feed-forward.
    pub fn ideal_measurement(&self, drives: &DriveSet<A>, time: f64) -> Measurement<A> {
        let mut position = self.position;
        for ((x, &force), model) in position.iter_mut().zip(&self.forces).zip(drives.models()) {
            if let Some(m) = model {
                *x += force / m.drive.stiffness;
            }
        }
        Measurement {
            time,
            position,
            velocity: self.rate,
            force: self.forces,
        }
    }
}

fn dot<const N: usize>(a: &[f64; N], b: &[f64; N]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}
