//! The force–position hybrid controller: the paper's five strategies (Sections 4–5) and a
//! sixth that controls with an identified model.
//!
//! Every strategy shares the servo layer:
//!
//! * each drive gets a model feed-forward on the motor shaft from the plan,
//!   τ_ff = K_f·F_des + Jm·L̈_d/r + Bm·L̇_d/r (+ F_c·tanh(L̇_d/(r·v_c)) where the friction is
//!   known), r the output per motor radian;
//! * position drives (#1–5): cascaded PI loops in motor units (paper Fig. 5): the position
//!   error e = (x_d − x)/r with the desired drive position x_d = L_d + F_des/k (the planned
//!   deflection of the series drivetrain), ω_cmd = L̇_d/r + K_pp·e + K_ip·∫e, then
//!   τ = τ_ff + K_pv·(ω_cmd − ω) + K_iv·∫(ω_cmd − ω);
//! * force drives (#6–7): the servo's velocity damping τ = τ_ff + K_d,drive·(L̇_d/r − ω),
//!   which damps the motor–drivetrain mode (≈ 42 Hz, ζ ≈ 0.03 on its own); no position loop.
//!
//! The strategies differ in the force drives' set-point and force loop:
//!
//! 1. `ForcePositionHybrid`: open-loop force feed-forward, F_set = F_des.
//! 2. `ActiveInternalForce`: + PID on the measured force error e_f = F_set − F_meas.
//! 3. `SynchronousCoordination`: + the set-point moves by Δτ_R, driven by the drive-force
//!    errors e_d = τ_act − τ_des of the position drives. Applied as a static correction
//!    Δτ_R = K_sync·e_d each period, the loop has gain K_sync·K_c ≈ I with a one-period
//!    delay (e_d reacts to Δτ_R in the next sample), a marginal oscillation; so the
//!    correction is integrated: Δτ_R ← Δτ_R + κ·K_sync·e_d, which converges at the rate
//!    (1 − κ) per period on a static error.
//! 4. `NnActiveInternalForce`: strategy 2 with K_p, K_i, K_d given each period by a 3–4–3
//!    network per branch (inputs F_des, F_meas, e_f scaled), trained online on ½·e_f² with
//!    ∂e_f/∂u ≈ −sign(1) (more command, more force). The PID runs in the incremental form
//!    (the classic BP-PID), so that changing gains never makes the command jump.
//! 5. `NnSynchronousCoordination`: strategy 3 with Δτ_R,j scaled by λ_j ∈ (0, λ_max) from a
//!    5–10–2 network on the scaled e_d, trained online on ½·‖e_d‖² with ∂e_d/∂Δτ_R = −K_c.
//! 6. `IdentifiedModel`: strategy 3's loops (force PID and coordination) on top of a model
//!    identified from the plant's sensors: the plan's inertial parameters and the drive
//!    model of the feed-forward (rotor inertia, viscous and Coulomb friction) are the
//!    identified ones. The controller itself runs strategy 3's law; what differs is what the
//!    caller passes in: a `Planner` whose `parameters` are the identified π and a
//!    `DriveSet` of the identified drives (see `parakin_sim::identification`).

//!
//! Every strategy runs behind the guards of [`crate::guard`]: rejected readings hold the
//! drive's feedback, the commands respect the drives' force and torque limits with
//! anti-windup in every integrator, and a diverging network falls back to the fixed gains.

use crate::drive::DriveSet;
use crate::guard::{ChannelReference, GuardConfig, GuardCounts, MeasurementScreen, Screened, bump};
use crate::measurement::Measurement;
use crate::network::Network;
use crate::plan::Plan;
use crate::rng::SplitMix64;
use parakin_kernel::{Role, math};

/// The strategies: the paper's five, then the identified model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Strategy {
    /// Force–position hybrid baseline.
    ForcePositionHybrid,
    /// Active internal force regulation (paper 4.1).
    ActiveInternalForce,
    /// BP-network PID tuning of the internal force loop (paper 5.1).
    NnActiveInternalForce,
    /// Synchronous coordination with K_sync (paper 4.2).
    SynchronousCoordination,
    /// Network coordination weights λ_d (paper 5.2).
    NnSynchronousCoordination,
    /// Force loop and coordination on an identified plan and drive model (not in the
    /// paper).
    IdentifiedModel,
}

impl Strategy {
    /// The paper's five strategies, in the order of its tables.
    pub const PAPER: [Strategy; 5] = [
        Strategy::ForcePositionHybrid,
        Strategy::ActiveInternalForce,
        Strategy::NnActiveInternalForce,
        Strategy::SynchronousCoordination,
        Strategy::NnSynchronousCoordination,
    ];

    /// Every strategy: the paper's five, then [`Strategy::IdentifiedModel`].
    pub const ALL: [Strategy; 6] = [
        Strategy::ForcePositionHybrid,
        Strategy::ActiveInternalForce,
        Strategy::NnActiveInternalForce,
        Strategy::SynchronousCoordination,
        Strategy::NnSynchronousCoordination,
        Strategy::IdentifiedModel,
    ];

    /// The key used in `paper.json`.
    pub fn key(self) -> &'static str {
        match self {
            Strategy::ForcePositionHybrid => "force_position_hybrid",
            Strategy::ActiveInternalForce => "active_internal_force",
            Strategy::NnActiveInternalForce => "nn_active_internal_force",
            Strategy::SynchronousCoordination => "synchronous_coordination",
            Strategy::NnSynchronousCoordination => "nn_synchronous_coordination",
            Strategy::IdentifiedModel => "identified_model",
        }
    }

    fn force_loop(self) -> bool {
        !matches!(self, Strategy::ForcePositionHybrid)
    }

    fn coordination(self) -> bool {
        matches!(
            self,
            Strategy::SynchronousCoordination
                | Strategy::NnSynchronousCoordination
                | Strategy::IdentifiedModel
        )
    }
}

/// Every gain of every strategy, in one place; the same values in every scenario.
///
/// Tuning procedure (done once, on the nominal scenario with noise on, never against the
/// paper's numbers): the cascades are placed by bandwidth on the motor inertia
/// (K_pv = m·Jm·ω_v with margin m = 2 for the load the motor also carries, K_iv = K_pv·ω_v/5,
/// K_pp = ω_p, K_ip = ω_p²/5), with ω_v = 300 rad/s — below the 1 kHz sampling's
/// ≈ 600 rad/s limit with the half-period lag of the finite-difference velocity — and
/// ω_p = 60 rad/s; the force drives' damping gives ζ = 0.5 to the motor–drivetrain mode
/// (K_d,drive = 2·ζ·ω₀·Jm, ω₀² = K_f·k·r/Jm); the force PID's K_p = 1 doubles the force
/// loop's stiffness, K_i = 20 s⁻¹ removes friction within ≈ 0.1 s; κ = 0.2 settles the
/// coordination in ≈ 100 periods (0.1 s), well below the position loops (ω_p = 60 rad/s) through which the redistributed force reaches the measured e_d; κ = 0.2 diverged. The network gains span (0, 2×) the fixed ones.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlConfig {
    /// ω_p, position-loop bandwidth, rad/s (typ. 60).
    pub position_bandwidth: f64,
    /// ω_v, velocity-loop bandwidth, rad/s (typ. 300).
    pub velocity_bandwidth: f64,
    /// m, the margin on the motor inertia for the velocity loop (typ. 2).
    pub inertia_margin: f64,
    /// ζ of the force drives' servo damping (typ. 0.5).
    pub drive_damping_ratio: f64,
    /// K_p of the force PID (N/N, typ. 1).
    pub force_kp: f64,
    /// K_i of the force PID (1/s, typ. 20).
    pub force_ki: f64,
    /// K_d of the force PID (s, typ. 0: the servo damping does that job).
    pub force_kd: f64,
    /// κ, the coordination's integration rate per period (typ. 0.01).
    pub coordination_rate: f64,
    /// μ, the leak of the coordination integrator per period (typ. 1e-3): the current
    /// estimates err by the drives' own friction and inertia, a bias no redistribution can
    /// remove; without a leak the integrator winds up on it.
    pub coordination_leak: f64,
    /// |Δτ_R| ≤ bound (N or N·m, typ. 20).
    pub coordination_bound: f64,
    /// Whether the controller's drive model includes the Coulomb friction.
    pub known_friction: bool,
    /// v_c of the friction model's tanh, rad/s (0.1).
    pub coulomb_velocity: f64,
    /// Network learning rate η (paper: 0.01).
    pub learning_rate: f64,
    /// Network momentum α (paper: 0.9).
    pub momentum: f64,
    /// Seed of the networks' initial weights.
    pub seed: u64,
    /// Upper bounds of the network PID gains (K_p, K_i, K_d).
    pub network_gain_max: [f64; 3],
    /// Scale of the network-PID force inputs (N): F_des/scale, F_meas/scale.
    pub network_force_scale: f64,
    /// Scale of the force errors in the networks' inputs and costs (N).
    pub network_error_scale: f64,
    /// λ_max of the coordination weights.
    pub network_lambda_max: f64,
}

impl Default for ControlConfig {
    fn default() -> Self {
        Self {
            position_bandwidth: 60.0,
            velocity_bandwidth: 300.0,
            inertia_margin: 2.0,
            drive_damping_ratio: 0.5,
            force_kp: 1.0,
            force_ki: 20.0,
            force_kd: 0.0,
            coordination_rate: 0.01,
            coordination_leak: 1e-3,
            coordination_bound: 20.0,
            known_friction: true,
            coulomb_velocity: 0.1,
            learning_rate: 0.01,
            momentum: 0.9,
            seed: 2026,
            network_gain_max: [2.0, 40.0, 2e-3],
            network_force_scale: 100.0,
            network_error_scale: 1.0,
            network_lambda_max: 2.0,
        }
    }
}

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

/// The drive constants the controller believes in.
#[derive(Debug, Clone, Copy, PartialEq)]
struct DriveBelief {
    r: f64,
    kf: f64,
    rotor_inertia: f64,
    viscous: f64,
    coulomb: f64,
    stiffness: f64,
    /// K_d,drive = 2·ζ·ω₀·Jm, ω₀² = K_f·k·r/Jm: the servo damping of a force drive
    /// (0 for an ideal source).
    servo_damping: f64,
    /// min(1, (ω_v/ω₀)²): the factor on the force PID's output. The force loop closes
    /// through the motor–drivetrain mode ω₀; above the velocity bandwidth ω_v (which the
    /// 1 kHz sampling still supports) the period's delay makes the loop unstable at ω₀, so
    /// its gain is held at what it is for ω₀ = ω_v (1 for the reference robot's ball
    /// screws, ω₀ ≈ 265 rad/s; 0.03 for the 4-RRR's gear of 2·10⁴ N·m/rad, ω₀ ≈ 1700 rad/s,
    /// whose force loop ran to the torque limits with the unscaled gains; 0 for an ideal
    /// source).
    force_gain_scale: f64,
    /// The inertia the velocity loop acts on (K_pv = m·J·ω_v): the rotor inertia of a
    /// drive; for an ideal source (no drive) the mechanism's inertia seen along the
    /// actuator, given by [`HybridController::with_ideal_source_inertia`] (0 without it:
    /// no position feedback).
    loop_inertia: f64,
    /// Whether the actuator has a drive.
    driven: bool,
}

/// The controller's state of one actuator.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Axis {
    /// What the controller believes of its drive.
    drive: DriveBelief,
    /// The position and velocity PI integrals.
    position_integral: f64,
    velocity_integral: f64,
    /// The feedback part of the last safe command (held while the sensors are rejected).
    held_feedback: f64,
    /// The last safe command: the drive's torque command.
    last_command: f64,
}

/// The state of one force branch: a force-controlled actuator and its force loop.
#[derive(Debug, Clone, Copy)]
struct Branch {
    /// The actuator (< A: [`HybridController::new`] takes it from the roles' positions).
    actuator: usize,
    /// The drive's [`DriveBelief::force_gain_scale`].
    gain_scale: f64,
    /// The force PID's output (N), and its errors of the last two periods.
    output: f64,
    previous_error: f64,
    older_error: f64,
    /// The network of the PID's gains, and the terms the gains multiplied last period.
    network: Network<3, 4, 3>,
    gradient: [f64; 3],
    /// Whether the network fell back to the fixed gains.
    fallback: bool,
    /// The exponential mean square of the network's error (divergence guard).
    error_ms: f64,
}

/// What the loops of one drive read in a period: the plan's values, the sensors' and the
/// limits.
#[derive(Debug, Clone, Copy)]
struct DriveInput {
    position: f64,
    rate: f64,
    acceleration: f64,
    force: f64,
    measured_position: f64,
    measured_velocity: f64,
    measured_force: f64,
    valid: bool,
    force_limit: f64,
    torque_limit: f64,
}

impl DriveInput {
    /// Drive `i`'s values (`None` for i ≥ A).
    #[inline(always)]
    fn of<const N: usize, const A: usize, const R: usize>(
        plan: &Plan<N, A, R>,
        measurement: &Measurement<A>,
        screened: &Screened<A>,
        guards: &GuardConfig<A>,
        i: usize,
    ) -> Option<Self> {
        Some(Self {
            position: *plan.position.get(i)?,
            rate: *plan.rate.get(i)?,
            acceleration: *plan.acceleration.get(i)?,
            force: *plan.forces.get(i)?,
            measured_position: *measurement.position.get(i)?,
            measured_velocity: *measurement.velocity.get(i)?,
            measured_force: *measurement.force.get(i)?,
            valid: *screened.valid.get(i)?,
            force_limit: *guards.force_limit.get(i)?,
            torque_limit: *guards.torque_limit.get(i)?,
        })
    }
}

impl DriveBelief {
    /// The model feed-forward torque for force `force` along the plan.
    #[inline(always)]
    fn feedforward(&self, input: &DriveInput, force: f64, coulomb_velocity: f64) -> f64 {
        let omega = input.rate / self.r;
        let alpha = input.acceleration / self.r;
        self.kf * force
            + self.rotor_inertia * alpha
            + self.viscous * omega
            + self.coulomb * math::tanh(omega / coulomb_velocity)
    }
}

impl Axis {
    /// The command `torque` (of which `feedforward` is the model's part), saturated at
    /// `torque_limit`, as the drive's command; a non-finite command leaves the last safe
    /// one. True when the command was changed (the caller undoes its integrators).
    #[inline(always)]
    fn commit(
        &mut self,
        torque: f64,
        feedforward: f64,
        torque_limit: f64,
        counts: &mut GuardCounts,
    ) -> bool {
        if !torque.is_finite() {
            bump(&mut counts.non_finite_command);
            return true;
        }
        let (limited, saturated) = limit(torque, torque_limit);
        if saturated {
            bump(&mut counts.command_saturated);
        }
        self.last_command = limited;
        let feedback = limited - feedforward;
        if feedback.is_finite() {
            self.held_feedback = feedback;
        }
        saturated
    }
}

impl Branch {
    /// The force loop's output (N) at set-point `set` and measured force `measured`, in
    /// the incremental form u(k) = u(k−1) + K_p·(e − e₁) + K_i·dt·e + K_d·(e − 2e₁ + e₂)/dt
    /// (e₁, e₂ the errors of the last two periods): the same as the positional PID for
    /// constant gains, and without jumps of K_i·∫e when the network changes K_i. With
    /// `networked`, the gains come from the branch's network until it falls back.
    fn force_loop<const A: usize>(
        &mut self,
        networked: bool,
        config: &ControlConfig,
        guards: &GuardConfig<A>,
        counts: &mut GuardCounts,
        (set, measured): (f64, f64),
        dt: f64,
    ) -> f64 {
        let e = set - measured;
        let (e1, e2) = (self.previous_error, self.older_error);
        let terms = [e - e1, e * dt, (e - 2.0 * e1 + e2) / dt];
        let mut networked = networked && !self.fallback;
        if networked {
            let s = config.network_error_scale;
            // Learn from the last increment: E = ½·(e/s)², ∂e/∂u ≈ −1 (more command, more
            // force), ∂u/∂K = the terms the gains multiplied; the outputs are K/K_max.
            let mut grad = self.gradient;
            for (g, m) in grad.iter_mut().zip(&config.network_gain_max) {
                *g = -(e / s) * *g * m / s;
            }
            self.network.learn(&grad);
            self.error_ms += ERROR_MEAN_RATE * (e * e - self.error_ms);
            if diverged(&mut self.network, self.error_ms, guards, counts) {
                self.fallback = true;
                networked = false;
            }
        }
        let (kp, ki, kd) = if networked {
            let s = config.network_error_scale;
            let f = config.network_force_scale;
            let [yp, yi, yd] = self.network.forward(&[set / f, measured / f, e / s]);
            let [mp, mi, md] = config.network_gain_max;
            (yp * mp, yi * mi, yd * md)
        } else {
            (config.force_kp, config.force_ki, config.force_kd)
        };
        let [dp, di, dd] = terms;
        self.output += self.gain_scale * (kp * dp + ki * di + kd * dd);
        self.gradient = terms;
        self.older_error = e1;
        self.previous_error = e;
        self.output
    }
}

/// The divergence guard of a network after a learning step: non-finite or too large
/// weights, or an error whose mean square has grown beyond the bound. On divergence the
/// weights are clamped and the caller falls back to the fixed gains.
fn diverged<const I: usize, const H: usize, const O: usize, const A: usize>(
    network: &mut Network<I, H, O>,
    error_ms: f64,
    guards: &GuardConfig<A>,
    counts: &mut GuardCounts,
) -> bool {
    let bound = guards.weight_bound;
    let growing = !(math::sqrt(error_ms) <= guards.divergence_error);
    if network.is_bounded(bound) && !growing {
        return false;
    }
    network.clamp_weights(bound);
    bump(&mut counts.network_fallback);
    true
}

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
    /// Δτ_R, the coordination's correction of the redundant forces.
    correction: [f64; R],
    coordination_network: Network<N, 10, R>,
    lambda: [f64; R],
    coordination_pending: Option<[f64; R]>,
    guards: GuardConfig<A>,
    screen: MeasurementScreen<A>,
    counts: GuardCounts,
    /// Whether the coordination network fell back to fixed gains.
    coordination_fallback: bool,
    /// Exponential mean square of the coordination network's error (divergence guard).
    coordination_error_ms: f64,
}

/// The weight of the newest sample in the networks' exponential mean square error.
const ERROR_MEAN_RATE: f64 = 0.01;

/// x limited to ±bound, and whether it was limited; a NaN bound limits nothing (never
/// panics, unlike `f64::clamp`).
fn limit(x: f64, bound: f64) -> (f64, bool) {
    if x > bound {
        (bound, true)
    } else if x < -bound {
        (-bound, true)
    } else {
        (x, false)
    }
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

impl<const N: usize, const A: usize, const R: usize> HybridController<N, A, R> {
    /// A controller of `strategy` for drives `drives` with roles `roles`: N of them
    /// [`Role::Position`], R [`Role::Force`] (a generated mechanism's `ROLES` are), or
    /// [`RolesError`].
    pub fn new(
        strategy: Strategy,
        config: ControlConfig,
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
        let mut beliefs = [DriveBelief {
            r: 1.0,
            kf: 1.0,
            rotor_inertia: 0.0,
            viscous: 0.0,
            coulomb: 0.0,
            stiffness: f64::INFINITY,
            servo_damping: 0.0,
            // An ideal source applies its command exactly (ω₀ = ∞): a force loop around it
            // would only feed the sensor's noise back, with a loop gain of K_p over a
            // one-period delay (marginal at K_p = 1).
            force_gain_scale: 0.0,
            loop_inertia: 0.0,
            driven: false,
        }; A];
        for (i, b) in beliefs.iter_mut().enumerate() {
            if let Some(m) = drives.model(i) {
                *b = DriveBelief {
                    r: m.output_per_motor_radian,
                    kf: m.torque_per_force,
                    rotor_inertia: m.drive.rotor_inertia,
                    viscous: m.drive.viscous_damping,
                    coulomb: if config.known_friction {
                        m.drive.coulomb_friction
                    } else {
                        0.0
                    },
                    stiffness: m.drive.stiffness,
                    servo_damping: 0.0,
                    force_gain_scale: 1.0,
                    loop_inertia: m.drive.rotor_inertia,
                    driven: true,
                };
                let omega0 = math::sqrt(b.kf * b.stiffness * b.r / b.rotor_inertia);
                let damping = 2.0 * config.drive_damping_ratio * omega0 * b.rotor_inertia;
                b.servo_damping = if damping.is_finite() { damping } else { 0.0 };
                let ratio = config.velocity_bandwidth / omega0;
                if ratio.is_finite() && ratio < 1.0 {
                    b.force_gain_scale = ratio * ratio;
                }
            }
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
        let branches = force_index.map(|i| Branch {
            actuator: i,
            gain_scale: beliefs.get(i).map_or(1.0, |b| b.force_gain_scale),
            output: 0.0,
            previous_error: 0.0,
            older_error: 0.0,
            network: Network::new(&mut rng, config.learning_rate, config.momentum),
            gradient: [0.0; 3],
            fallback: false,
            error_ms: 0.0,
        });
        let coordination_network = Network::new(&mut rng, config.learning_rate, config.momentum);
        Ok(Self {
            strategy,
            config,
            axes: beliefs.map(|drive| Axis {
                drive,
                position_integral: 0.0,
                velocity_integral: 0.0,
                held_feedback: 0.0,
                last_command: 0.0,
            }),
            position_index,
            branches,
            correction: [0.0; R],
            coordination_network,
            lambda: [1.0; R],
            coordination_pending: None,
            guards: GuardConfig::for_drives(drives),
            screen: MeasurementScreen::new(),
            counts: GuardCounts::default(),
            coordination_fallback: false,
            coordination_error_ms: 0.0,
        })
    }

    /// The same controller with `inertia[i]` (kg or kg·m²) as the inertia the position
    /// cascade of each actuator *without a drive* (an ideal force source) acts on; drives
    /// keep their rotor inertia. An ideal source has no motor whose inertia sets the
    /// velocity loop's gain, so without this its position loop has none: pass the
    /// mechanism's inertia seen along each actuator, m_i = 1/(J_r·M⁻¹·J_rᵀ)_ii at the
    /// working pose (what `parakin_sim::experiment::ideal_source_inertia` computes).
    /// Non-finite or negative values are ignored.
    pub fn with_ideal_source_inertia(mut self, inertia: &[f64; A]) -> Self {
        for (axis, &m) in self.axes.iter_mut().zip(inertia) {
            if !axis.drive.driven && m.is_finite() && m >= 0.0 {
                axis.drive.loop_inertia = m;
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
            None => self.coordination_fallback,
        }
    }

    /// The coordination: update Δτ_R from the position drives' errors e_d = τ_act − τ_des.
    fn coordinate(
        &mut self,
        plan: &Plan<N, A, R>,
        measurement: &Measurement<A>,
        screened: &Screened<A>,
    ) {
        // The current estimate τm/K_f errs by the drive's own inertia and friction; remove
        // what the controller's drive model knows of them before comparing.
        let mut e = [0.0; N];
        for (ek, &i) in e.iter_mut().zip(&self.position_index) {
            let input = DriveInput::of(plan, measurement, screened, &self.guards, i);
            let (Some(input), Some(axis)) = (input, self.axes.get(i)) else {
                continue;
            };
            let d = &axis.drive;
            let omega = input.measured_velocity / d.r;
            let own = d.rotor_inertia * input.acceleration / d.r
                + d.viscous * omega
                + d.coulomb * math::tanh(omega / self.config.coulomb_velocity);
            *ek = input.measured_force - own / d.kf - input.force;
        }
        let ksync_e: [f64; R] = plan.ksync.map(|row| dot(&row, &e));
        if self.strategy == Strategy::NnSynchronousCoordination && !self.coordination_fallback {
            let scale = self.config.network_error_scale;
            let e2: f64 = e.iter().map(|v| v * v).sum();
            self.coordination_error_ms += ERROR_MEAN_RATE * (e2 - self.coordination_error_ms);
            // Learn from the previous step's effect: E = ½‖e_d‖², ∂e_d/∂Δτ_R = −K_c, and the
            // previous step changed Δτ_R,j by κ·λ_j·(K_sync·e)_j. The sums over k run
            // row by row of K_c, from −0.0 as `Iterator::sum` does.
            if let Some(previous) = self.coordination_pending.take() {
                let mut de_dlambda = [-0.0; R];
                for (&ek, kc_row) in e.iter().zip(&plan.kc) {
                    for ((sum, &kc), &p) in de_dlambda.iter_mut().zip(kc_row).zip(&previous) {
                        *sum += ek / scale * -kc * p / scale;
                    }
                }
                let grad = de_dlambda
                    .map(|d| d * self.config.coordination_rate * self.config.network_lambda_max);
                self.coordination_network.learn(&grad);
            }
            if diverged(
                &mut self.coordination_network,
                self.coordination_error_ms,
                &self.guards,
                &mut self.counts,
            ) {
                // The fixed gains from now on: strategy 3's λ = 1.
                self.coordination_fallback = true;
                self.lambda = [1.0; R];
                self.coordination_pending = None;
            } else {
                let x = e.map(|ek| ek / scale);
                let y = self.coordination_network.forward(&x);
                self.lambda = y.map(|v| v * self.config.network_lambda_max);
                self.coordination_pending = Some(ksync_e);
            }
        }
        let bound = self.config.coordination_bound;
        let steps = self.lambda.iter().zip(&ksync_e);
        for (correction, (&lambda, &ke)) in self.correction.iter_mut().zip(steps) {
            let updated = (1.0 - self.config.coordination_leak) * *correction
                + self.config.coordination_rate * lambda * ke;
            let (limited, clamped) = limit(updated, bound);
            if clamped {
                bump(&mut self.counts.integrator_clamped);
            }
            // A non-finite update (a bad plan) leaves the correction where it was.
            if limited.is_finite() {
                *correction = limited;
            } else {
                bump(&mut self.counts.integrator_clamped);
            }
        }
    }
}

fn dot<const N: usize>(a: &[f64; N], b: &[f64; N]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

impl<const N: usize, const A: usize, const R: usize> Controller<N, A, R>
    for HybridController<N, A, R>
{
    fn strategy(&self) -> Strategy {
        self.strategy
    }

    fn update(&mut self, plan: &Plan<N, A, R>, measurement: &Measurement<A>, dt: f64) -> [f64; A] {
        let c = self.config;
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
        if self.strategy.coordination() {
            if screened.all_valid() {
                self.coordinate(plan, measurement, &screened);
            } else {
                // Hold Δτ_R; do not learn across the rejected sample.
                self.coordination_pending = None;
            }
        }
        for (&i, kc_row) in self.position_index.iter().zip(&plan.kc) {
            // The coordination moves the whole split: the redundant drives carry Δτ_R more,
            // the position drives −K_c·Δτ_R, in their feed-forward and in the drivetrain
            // deflection their position loops hold (x_d = L_d + F/k) — otherwise the
            // position loops would insist on the old split.
            let shift = dot(kc_row, &self.correction);
            let input = DriveInput::of(plan, measurement, &screened, &self.guards, i);
            let (Some(input), Some(axis)) = (input, self.axes.get_mut(i)) else {
                continue;
            };
            let (force, saturated) = limit(input.force - shift, input.force_limit);
            if saturated {
                bump(&mut self.counts.command_saturated);
            }
            let d = axis.drive;
            let feedforward = d.feedforward(&input, force, c.coulomb_velocity);
            if !input.valid {
                let held = feedforward + axis.held_feedback;
                axis.commit(held, feedforward, input.torque_limit, &mut self.counts);
                continue;
            }
            let (position_before, velocity_before) =
                (axis.position_integral, axis.velocity_integral);
            let x_d = input.position + force / d.stiffness;
            let e = (x_d - input.measured_position) / d.r;
            let kpp = c.position_bandwidth;
            let kip = kpp * kpp / 5.0;
            let kpv = c.inertia_margin * d.loop_inertia * c.velocity_bandwidth;
            let kiv = kpv * c.velocity_bandwidth / 5.0;
            // Anti-windup bounds: neither integral alone may ask for more than the drive's
            // torque limit.
            let (p, p_clamped) = limit(
                axis.position_integral + e * dt,
                input.torque_limit / (kpv * kip),
            );
            axis.position_integral = p;
            let omega_cmd = input.rate / d.r + kpp * e + kip * axis.position_integral;
            let e_omega = omega_cmd - input.measured_velocity / d.r;
            let (v, v_clamped) = limit(
                axis.velocity_integral + e_omega * dt,
                input.torque_limit / kiv,
            );
            axis.velocity_integral = v;
            if p_clamped || v_clamped {
                bump(&mut self.counts.integrator_clamped);
            }
            let torque = feedforward + kpv * e_omega + kiv * axis.velocity_integral;
            if axis.commit(torque, feedforward, input.torque_limit, &mut self.counts) {
                // Conditional integration: a saturated (or failed) period does not wind up.
                axis.position_integral = position_before;
                axis.velocity_integral = velocity_before;
                bump(&mut self.counts.integrator_clamped);
            }
        }
        let force_loop = self.strategy.force_loop();
        let networked = self.strategy == Strategy::NnActiveInternalForce;
        for (branch, &correction) in self.branches.iter_mut().zip(&self.correction) {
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
                let held = feedforward + axis.held_feedback;
                axis.commit(held, feedforward, input.torque_limit, &mut self.counts);
                continue;
            }
            let before = (
                branch.output,
                branch.previous_error,
                branch.older_error,
                branch.gradient,
            );
            if force_loop {
                let sample = (set, input.measured_force);
                force +=
                    branch.force_loop(networked, &c, &self.guards, &mut self.counts, sample, dt);
            }
            let (limited, saturated) = limit(force, input.force_limit);
            if saturated {
                bump(&mut self.counts.command_saturated);
                if force_loop {
                    // Back-calculation: the PID's output keeps the set-point at the limit.
                    branch.output = limited - set;
                    bump(&mut self.counts.integrator_clamped);
                }
            }
            let feedforward = d.feedforward(&input, limited, c.coulomb_velocity);
            let torque =
                feedforward + d.servo_damping * (input.rate / d.r - input.measured_velocity / d.r);
            if axis.commit(torque, feedforward, input.torque_limit, &mut self.counts) && force_loop
            {
                (
                    branch.output,
                    branch.previous_error,
                    branch.older_error,
                    branch.gradient,
                ) = before;
                bump(&mut self.counts.integrator_clamped);
            }
        }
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
                .fold(0.0, |m, b| m.max(b.network.max_abs_weight())),
            Strategy::NnSynchronousCoordination => self.coordination_network.max_abs_weight(),
            _ => 0.0,
        }
    }
}
