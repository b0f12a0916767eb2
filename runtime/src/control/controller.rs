//! The force–position hybrid controller: the servo layer, the force branches, the
//! coordination and the watchdog, run each period by the strategy's [`Law`].

use super::config::ControlConfig;
use super::coordination::{Coordinator, dot};
use super::force::Branch;
use super::gains::{AxisGains, Gains};
use super::servo::{Axis, DriveBelief, DriveInput, limit};
use super::strategy::{Coordination, ForceLoop, Law, Strategy};
use super::watchdog::{SAFE_DECAY_PERIODS, Watchdog};
use crate::drive::DriveSet;
use crate::guard::{ChannelReference, GuardConfig, GuardCounts, MeasurementScreen, bump};
use crate::measurement::Measurement;
use crate::plan::Plan;
use crate::rng::SplitMix64;
use parakin_kernel::Role;

/// One trait for all strategies: each period, from the plan and the sensors, the motor
/// torque commands. `update` allocates nothing.
pub trait Controller<const N: usize, const A: usize, const R: usize> {
    /// The strategy.
    fn strategy(&self) -> Strategy;
    /// Motor torque commands for this period.
    fn update(&mut self, plan: &Plan<N, A, R>, measurement: &Measurement<A>, dt: f64) -> [f64; A];
    /// The largest absolute network weight (0 without networks).
    fn max_abs_weight(&self) -> f64;
    /// The events the guards handled so far ([`crate::guard`]).
    fn guard_counts(&self) -> GuardCounts;
}

/// Roles that do not fit the controller: it needs exactly N position actuators (J_nr is
/// square) and R force actuators.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RolesError {
    /// Position actuators among the roles.
    pub position: usize,
    /// Force actuators among the roles.
    pub force: usize,
    /// The N the controller was built for.
    pub dof: usize,
    /// The R the controller was built for.
    pub redundant: usize,
}

impl core::fmt::Display for RolesError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(
            f,
            "the roles give {} position and {} force actuators; a controller of {} \
             coordinates and {} redundant actuators needs exactly that many of each",
            self.position, self.force, self.dof, self.redundant
        )
    }
}

#[cfg(feature = "std")]
impl std::error::Error for RolesError {}

/// The force–position hybrid controller of N coordinates, A actuators, R redundant.
#[derive(Debug, Clone)]
pub struct HybridController<const N: usize, const A: usize, const R: usize> {
    strategy: Strategy,
    config: ControlConfig,
    axes: [Axis; A],
    /// The position-controlled actuators (each < A), in actuator order.
    position_index: [usize; N],
    /// The force branches, in actuator order.
    branches: [Branch; R],
    /// The bound of each branch's coordination correction.
    coordination_bounds: [f64; R],
    coordinator: Coordinator<N, R>,
    watchdog: Watchdog<A>,
    guards: GuardConfig<A>,
    screen: MeasurementScreen<A>,
    counts: GuardCounts,
}

impl<const N: usize, const A: usize, const R: usize> HybridController<N, A, R> {
    /// A controller of `strategy` for drives `drives` with roles `roles` and the paper's
    /// rule's gains of `config` ([`Gains::paper`]; ideal sources without position gains
    /// until [`HybridController::with_ideal_source_inertia`]): N of the roles
    /// [`Role::Position`], R [`Role::Force`] (a generated mechanism's `ROLES` are), or
    /// [`RolesError`].
    pub fn new(
        strategy: Strategy,
        config: ControlConfig,
        drives: &DriveSet<A>,
        roles: &[Role; A],
    ) -> Result<Self, RolesError> {
        let gains = Gains::paper(&config, drives, &[0.0; A]);
        Self::with_gains(strategy, config, &gains, drives, roles)
    }

    /// A controller of `strategy` with the per-actuator `gains` (the paper's,
    /// [`Gains::paper`], or synthesised, [`ControlConfig::synthesise`]) and `config`'s
    /// other settings.
    pub fn with_gains(
        strategy: Strategy,
        config: ControlConfig,
        gains: &Gains<A>,
        drives: &DriveSet<A>,
        roles: &[Role; A],
    ) -> Result<Self, RolesError> {
        let force = roles.iter().filter(|r| **r == Role::Force).count();
        if force != R || A - force != N {
            return Err(RolesError {
                position: A - force,
                force,
                dof: N,
                redundant: R,
            });
        }
        let mut axes = [Axis::new(DriveBelief::of(drives, A, false), AxisGains::ZERO); A];
        for (i, (axis, g)) in axes.iter_mut().zip(&gains.axes).enumerate() {
            *axis = Axis::new(DriveBelief::of(drives, i, config.known_friction), *g);
        }
        // The N position and the R force actuators, in actuator order (checked above: every
        // slot is filled, none is left over).
        let mut position_index = [0; N];
        let mut force_index = [0; R];
        let (mut positions, mut forces) = (position_index.iter_mut(), force_index.iter_mut());
        for (i, role) in roles.iter().enumerate() {
            let slot = if *role == Role::Force {
                forces.next()
            } else {
                positions.next()
            };
            if let Some(slot) = slot {
                *slot = i;
            }
        }
        let mut rng = SplitMix64::new(config.seed);
        let branches =
            force_index.map(|i| Branch::new(i, &mut rng, config.learning_rate, config.momentum));
        let coordinator = Coordinator::new(&mut rng, config.learning_rate, config.momentum);
        let coordination_bounds =
            force_index.map(|i| axes.get(i).map_or(0.0, |a| a.gains.coordination_bound));
        Ok(Self {
            strategy,
            config,
            axes,
            position_index,
            branches,
            coordination_bounds,
            coordinator,
            watchdog: Watchdog::new(),
            guards: GuardConfig::for_drives(drives),
            screen: MeasurementScreen::new(),
            counts: GuardCounts::default(),
        })
    }

    /// The same controller with `inertia[i]` (kg or kg·m²) as the inertia the paper's rule
    /// sets the position cascade of each actuator *without a drive* (an ideal force
    /// source) with: K_pv = m·inertia·ω_v, K_iv = K_pv·ω_v/5. An ideal source has no motor
    /// whose inertia sets the velocity loop's gain, so without this its position loop has
    /// none: pass the mechanism's inertia seen along each actuator, m_i =
    /// 1/(J_r·M⁻¹·J_rᵀ)_ii at the working pose ([`crate::tuning::reflected_inertia`]).
    /// Non-finite or negative values are ignored. (Synthesised gains already hold it.)
    pub fn with_ideal_source_inertia(mut self, inertia: &[f64; A]) -> Self {
        let c = self.config;
        for (axis, &m) in self.axes.iter_mut().zip(inertia) {
            if !axis.drive.driven && m.is_finite() && m >= 0.0 {
                (axis.gains.velocity_kp, axis.gains.velocity_ki) = AxisGains::paper_velocity(&c, m);
            }
        }
        self
    }

    /// The same controller with guard settings `guards` (the default:
    /// [`GuardConfig::for_drives`] of the drives given to [`HybridController::new`]).
    pub fn with_guards(mut self, guards: GuardConfig<A>) -> Self {
        self.guards = guards;
        self
    }

    /// The guard settings.
    pub fn guards(&self) -> &GuardConfig<A> {
        &self.guards
    }

    /// The gains the controller runs with.
    pub fn gains(&self) -> Gains<A> {
        Gains {
            axes: self.axes.map(|a| a.gains),
        }
    }

    /// Whether the watchdog has tripped and the safe law runs.
    pub fn watchdog_tripped(&self) -> bool {
        self.watchdog.tripped
    }

    /// The largest accepted change of a measurement channel against the plan's, in σ of
    /// its noise ([`MeasurementScreen::peak_innovation`]).
    pub fn peak_innovation(&self) -> f64 {
        self.screen.peak_innovation()
    }

    /// Whether branch j's PID network (`Some(j)`) or the coordination network (`None`)
    /// has fallen back to the fixed gains.
    pub fn network_fell_back(&self, branch: Option<usize>) -> bool {
        match branch {
            Some(j) => self.branches.get(j).is_some_and(|b| b.fallback),
            None => self.coordinator.fallback,
        }
    }

    /// The law that runs this period: the strategy's, or the safe one once the watchdog
    /// tripped.
    fn law(&self) -> Law {
        if self.watchdog.tripped {
            Law::SAFE
        } else {
            self.strategy.law()
        }
    }
}

impl<const N: usize, const A: usize, const R: usize> Controller<N, A, R>
    for HybridController<N, A, R>
{
    fn strategy(&self) -> Strategy {
        self.strategy
    }

    fn update(&mut self, plan: &Plan<N, A, R>, measurement: &Measurement<A>, dt: f64) -> [f64; A] {
        let c = self.config;
        let law = self.law();
        let keep = 1.0 - 1.0 / SAFE_DECAY_PERIODS;
        let mut position = plan.position;
        for (x, (&force, axis)) in position.iter_mut().zip(plan.forces.iter().zip(&self.axes)) {
            *x += force / axis.drive.stiffness;
        }
        let reference = ChannelReference {
            position,
            velocity: plan.rate,
            force: plan.forces,
        };
        let screened = self
            .screen
            .screen(measurement, &reference, &self.guards, &mut self.counts);
        if law.coordination != Coordination::Off {
            if screened.all_valid() {
                self.coordinator.update(
                    law.coordination == Coordination::Network,
                    &c,
                    (&self.position_index, &self.axes),
                    &self.coordination_bounds,
                    (plan, measurement, &screened),
                    &self.guards,
                    &mut self.counts,
                );
            } else {
                // Hold Δτ_R; do not learn across the rejected sample.
                self.coordinator.skip();
            }
        } else if self.watchdog.tripped {
            self.coordinator.relax(keep);
        }
        for (&i, kc_row) in self.position_index.iter().zip(&plan.kc) {
            // The coordination moves the whole split: the redundant drives carry Δτ_R more,
            // the position drives −K_c·Δτ_R, in their feed-forward and in the drivetrain
            // deflection their position loops hold (x_d = L_d + F/k) — otherwise the
            // position loops would insist on the old split.
            let shift = dot(kc_row, &self.coordinator.correction);
            let input = DriveInput::of(plan, measurement, &screened, &self.guards, i);
            let (Some(input), Some(axis)) = (input, self.axes.get_mut(i)) else {
                continue;
            };
            let (force, saturated) = limit(input.force - shift, input.force_limit);
            if saturated {
                bump(&mut self.counts.command_saturated);
            }
            let feedforward = axis.drive.feedforward(&input, force, c.coulomb_velocity);
            if !input.valid {
                axis.hold(feedforward, input.torque_limit, &mut self.counts);
                continue;
            }
            let (e, refused) =
                axis.position_cascade(&input, force, feedforward, dt, &mut self.counts);
            let bound = axis.saturating_error(input.torque_limit);
            self.watchdog.observe(i, e, bound, refused, &self.guards);
        }
        let force_loop = law.force_loop != ForceLoop::Open;
        let networked = law.force_loop == ForceLoop::Network;
        for (branch, &correction) in self.branches.iter_mut().zip(&self.coordinator.correction) {
            let input = DriveInput::of(plan, measurement, &screened, &self.guards, branch.actuator);
            let (Some(input), Some(axis)) = (input, self.axes.get_mut(branch.actuator)) else {
                continue;
            };
            let d = axis.drive;
            let set = input.force + correction;
            let mut force = set;
            if !input.valid {
                if force_loop {
                    force += branch.output;
                }
                let (force, saturated) = limit(force, input.force_limit);
                if saturated {
                    bump(&mut self.counts.command_saturated);
                }
                let feedforward = d.feedforward(&input, force, c.coulomb_velocity);
                axis.hold(feedforward, input.torque_limit, &mut self.counts);
                continue;
            }
            let before = branch.save();
            // s = tanh(ω/v_c) where the branch learns its drive's friction.
            let shape = (force_loop && !c.known_friction && c.force_friction_adaptation != 0.0)
                .then(|| d.coulomb_shape(&input, c.coulomb_velocity));
            if let Some(s) = shape {
                // The force error of the last command, whose feed-forward held ĉ·s.
                let error = set - input.measured_force;
                force += branch
                    .friction
                    .cancel(error, s, c.force_friction_adaptation);
            }
            if force_loop {
                let sample = (set, input.measured_force);
                force += branch.force_loop(
                    c.force_pid_form,
                    networked,
                    &axis.gains,
                    &self.guards,
                    &mut self.counts,
                    sample,
                    dt,
                );
            } else if self.watchdog.tripped {
                branch.relax(keep);
                force += branch.output;
            }
            let (limited, saturated) = limit(force, input.force_limit);
            if saturated {
                bump(&mut self.counts.command_saturated);
                if force_loop {
                    // Back-calculation: the PID's output keeps the set-point at the limit.
                    branch.set_output(limited - set);
                    bump(&mut self.counts.integrator_clamped);
                }
            }
            let feedforward = d.feedforward(&input, limited, c.coulomb_velocity);
            let torque = feedforward
                + axis.gains.servo_damping * (input.rate / d.r - input.measured_velocity / d.r);
            let refused = axis.commit(torque, feedforward, input.torque_limit, &mut self.counts);
            if refused && force_loop {
                branch.restore(before);
                bump(&mut self.counts.integrator_clamped);
            } else if let Some(s) = shape {
                branch.transfer_friction(s, c.force_friction_transfer);
            }
            self.watchdog
                .observe(branch.actuator, 0.0, f64::INFINITY, refused, &self.guards);
        }
        self.watchdog.check(&self.guards, &mut self.counts);
        // Every drive's command is its last safe one (0 for a drive without a slot).
        self.axes.map(|axis| axis.last_command)
    }

    fn guard_counts(&self) -> GuardCounts {
        self.counts
    }

    fn max_abs_weight(&self) -> f64 {
        match self.strategy {
            Strategy::NnActiveInternalForce => self
                .branches
                .iter()
                .fold(0.0, |m, b| m.max(b.max_abs_weight())),
            Strategy::NnSynchronousCoordination => self.coordinator.max_abs_weight(),
            _ => 0.0,
        }
    }
}
