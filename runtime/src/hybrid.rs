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
use crate::guard::{ChannelReference, GuardConfig, GuardCounts, MeasurementScreen, bump};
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

/// The force–position hybrid controller of N coordinates, A actuators, R redundant.
#[derive(Debug, Clone)]
pub struct HybridController<const N: usize, const A: usize, const R: usize> {
    strategy: Strategy,
    config: ControlConfig,
    drives: [DriveBelief; A],
    position_index: [usize; N],
    force_index: [usize; R],
    position_integral: [f64; A],
    velocity_integral: [f64; A],
    force_output: [f64; R],
    previous_force_error: [f64; R],
    older_force_error: [f64; R],
    correction: [f64; R],
    pid_networks: [Network<3, 4, 3>; R],
    pid_gradients: [[f64; 3]; R],
    coordination_network: Network<N, 10, R>,
    lambda: [f64; R],
    coordination_pending: Option<[f64; R]>,
    guards: GuardConfig<A>,
    screen: MeasurementScreen<A>,
    counts: GuardCounts,
    /// The feedback part of each drive's last safe command (held while its sensors are
    /// rejected).
    held_feedback: [f64; A],
    /// The last safe command of each drive.
    last_command: [f64; A],
    /// Whether each PID network, and the coordination network, fell back to fixed gains.
    pid_fallback: [bool; R],
    coordination_fallback: bool,
    /// Exponential mean squares of the networks' errors (divergence guard).
    pid_error_ms: [f64; R],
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

impl<const N: usize, const A: usize, const R: usize> HybridController<N, A, R> {
    /// A controller of `strategy` for drives `drives` with roles `roles`.
    pub fn new(
        strategy: Strategy,
        config: ControlConfig,
        drives: &DriveSet<A>,
        roles: &[Role; A],
    ) -> Self {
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
        let force_controlled = roles.map(|r| r == Role::Force);
        let mut position_index = [0; N];
        let mut force_index = [0; R];
        let (mut p, mut f) = (0, 0);
        for (i, &is_force) in force_controlled.iter().enumerate() {
            if is_force && f < R {
                force_index[f] = i;
                f += 1;
            } else if !is_force && p < N {
                position_index[p] = i;
                p += 1;
            }
        }
        let mut rng = SplitMix64::new(config.seed);
        let pid_networks =
            core::array::from_fn(|_| Network::new(&mut rng, config.learning_rate, config.momentum));
        let coordination_network = Network::new(&mut rng, config.learning_rate, config.momentum);
        Self {
            strategy,
            config,
            drives: beliefs,
            position_index,
            force_index,
            position_integral: [0.0; A],
            velocity_integral: [0.0; A],
            force_output: [0.0; R],
            previous_force_error: [0.0; R],
            older_force_error: [0.0; R],
            correction: [0.0; R],
            pid_networks,
            pid_gradients: [[0.0; 3]; R],
            coordination_network,
            lambda: [1.0; R],
            coordination_pending: None,
            guards: GuardConfig::for_drives(drives),
            screen: MeasurementScreen::new(),
            counts: GuardCounts::default(),
            held_feedback: [0.0; A],
            last_command: [0.0; A],
            pid_fallback: [false; R],
            coordination_fallback: false,
            pid_error_ms: [0.0; R],
            coordination_error_ms: 0.0,
        }
    }

    /// The same controller with `inertia[i]` (kg or kg·m²) as the inertia the position
    /// cascade of each actuator *without a drive* (an ideal force source) acts on; drives
    /// keep their rotor inertia. An ideal source has no motor whose inertia sets the
    /// velocity loop's gain, so without this its position loop has none: pass the
    /// mechanism's inertia seen along each actuator, m_i = 1/(J_r·M⁻¹·J_rᵀ)_ii at the
    /// working pose (what `parakin_sim::experiment::ideal_source_inertia` computes).
    /// Non-finite or negative values are ignored.
    pub fn with_ideal_source_inertia(mut self, inertia: &[f64; A]) -> Self {
        for (d, &m) in self.drives.iter_mut().zip(inertia) {
            if !d.driven && m.is_finite() && m >= 0.0 {
                d.loop_inertia = m;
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
            Some(j) => self.pid_fallback.get(j).copied().unwrap_or(false),
            None => self.coordination_fallback,
        }
    }

    /// The divergence guard of a network after a learning step: non-finite or too large
    /// weights, or an error whose mean square has grown beyond the bound. On divergence the
    /// weights are clamped and the caller falls back to the fixed gains.
    fn diverged<const I: usize, const H: usize, const O: usize>(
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

    /// Drive i's command `torque` (of which `feedforward` is the model's part) into
    /// `torques`, saturated at the torque limit; a non-finite command is replaced by the last
    /// safe one. True when the command was changed (the caller undoes its integrators).
    fn commit(&mut self, i: usize, torque: f64, feedforward: f64, torques: &mut [f64; A]) -> bool {
        if !torque.is_finite() {
            bump(&mut self.counts.non_finite_command);
            torques[i] = self.last_command[i];
            return true;
        }
        let (limited, saturated) = limit(torque, self.guards.torque_limit[i]);
        if saturated {
            bump(&mut self.counts.command_saturated);
        }
        torques[i] = limited;
        self.last_command[i] = limited;
        let feedback = limited - feedforward;
        if feedback.is_finite() {
            self.held_feedback[i] = feedback;
        }
        saturated
    }

    /// The model feed-forward torque of drive i for force `force` along the plan.
    fn feedforward(&self, i: usize, plan: &Plan<N, A, R>, force: f64) -> f64 {
        let d = &self.drives[i];
        let omega = plan.rate[i] / d.r;
        let alpha = plan.acceleration[i] / d.r;
        d.kf * force
            + d.rotor_inertia * alpha
            + d.viscous * omega
            + d.coulomb * math::tanh(omega / self.config.coulomb_velocity)
    }

    /// The coordination: update Δτ_R from the position drives' errors e_d = τ_act − τ_des.
    fn coordinate(&mut self, plan: &Plan<N, A, R>, measurement: &Measurement<A>) {
        // The current estimate τm/K_f errs by the drive's own inertia and friction; remove
        // what the controller's drive model knows of them before comparing.
        let e: [f64; N] = core::array::from_fn(|k| {
            let i = self.position_index[k];
            let d = &self.drives[i];
            let omega = measurement.velocity[i] / d.r;
            let own = d.rotor_inertia * plan.acceleration[i] / d.r
                + d.viscous * omega
                + d.coulomb * math::tanh(omega / self.config.coulomb_velocity);
            measurement.force[i] - own / d.kf - plan.forces[i]
        });
        let ksync_e: [f64; R] =
            core::array::from_fn(|j| (0..N).map(|k| plan.ksync[j][k] * e[k]).sum());
        if self.strategy == Strategy::NnSynchronousCoordination && !self.coordination_fallback {
            let scale = self.config.network_error_scale;
            let e2: f64 = e.iter().map(|v| v * v).sum();
            self.coordination_error_ms += ERROR_MEAN_RATE * (e2 - self.coordination_error_ms);
            // Learn from the previous step's effect: E = ½‖e_d‖², ∂e_d/∂Δτ_R = −K_c, and the
            // previous step changed Δτ_R,j by κ·λ_j·(K_sync·e)_j.
            if let Some(previous) = self.coordination_pending.take() {
                let grad: [f64; R] = core::array::from_fn(|j| {
                    let de_dlambda: f64 = (0..N)
                        .map(|k| e[k] / scale * -plan.kc[k][j] * previous[j] / scale)
                        .sum();
                    de_dlambda * self.config.coordination_rate * self.config.network_lambda_max
                });
                self.coordination_network.learn(&grad);
            }
            if Self::diverged(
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
                let x: [f64; N] = core::array::from_fn(|k| e[k] / scale);
                let y = self.coordination_network.forward(&x);
                self.lambda = y.map(|v| v * self.config.network_lambda_max);
                self.coordination_pending = Some(ksync_e);
            }
        }
        let bound = self.config.coordination_bound;
        for j in 0..R {
            let updated = (1.0 - self.config.coordination_leak) * self.correction[j]
                + self.config.coordination_rate * self.lambda[j] * ksync_e[j];
            let (limited, clamped) = limit(updated, bound);
            if clamped {
                bump(&mut self.counts.integrator_clamped);
            }
            // A non-finite update (a bad plan) leaves the correction where it was.
            if limited.is_finite() {
                self.correction[j] = limited;
            } else {
                bump(&mut self.counts.integrator_clamped);
            }
        }
    }

    /// The force loop's output (N) on branch j at set-point `set`, in the incremental form
    /// u(k) = u(k−1) + K_p·(e − e₁) + K_i·dt·e + K_d·(e − 2e₁ + e₂)/dt (e₁, e₂ the errors of
    /// the last two periods): the same as the positional PID for constant gains, and
    /// without jumps of K_i·∫e when the network changes K_i.
    fn force_loop(&mut self, j: usize, set: f64, measured: f64, dt: f64) -> f64 {
        let e = set - measured;
        let (e1, e2) = (self.previous_force_error[j], self.older_force_error[j]);
        let terms = [e - e1, e * dt, (e - 2.0 * e1 + e2) / dt];
        let mut networked =
            self.strategy == Strategy::NnActiveInternalForce && !self.pid_fallback[j];
        if networked {
            let s = self.config.network_error_scale;
            // Learn from the last increment: E = ½·(e/s)², ∂e/∂u ≈ −1 (more command, more
            // force), ∂u/∂K = the terms the gains multiplied; the outputs are K/K_max.
            let g = self.pid_gradients[j];
            let grad: [f64; 3] =
                core::array::from_fn(|k| -(e / s) * g[k] * self.config.network_gain_max[k] / s);
            self.pid_networks[j].learn(&grad);
            self.pid_error_ms[j] += ERROR_MEAN_RATE * (e * e - self.pid_error_ms[j]);
            if Self::diverged(
                &mut self.pid_networks[j],
                self.pid_error_ms[j],
                &self.guards,
                &mut self.counts,
            ) {
                self.pid_fallback[j] = true;
                networked = false;
            }
        }
        let (kp, ki, kd) = if networked {
            let s = self.config.network_error_scale;
            let f = self.config.network_force_scale;
            let y = self.pid_networks[j].forward(&[set / f, measured / f, e / s]);
            let m = self.config.network_gain_max;
            (y[0] * m[0], y[1] * m[1], y[2] * m[2])
        } else {
            (
                self.config.force_kp,
                self.config.force_ki,
                self.config.force_kd,
            )
        };
        let scale = self
            .force_index
            .get(j)
            .and_then(|&i| self.drives.get(i))
            .map_or(1.0, |d| d.force_gain_scale);
        self.force_output[j] += scale * (kp * terms[0] + ki * terms[1] + kd * terms[2]);
        self.pid_gradients[j] = terms;
        self.older_force_error[j] = e1;
        self.previous_force_error[j] = e;
        self.force_output[j]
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
        let reference = ChannelReference {
            position: core::array::from_fn(|i| {
                plan.position[i] + plan.forces[i] / self.drives[i].stiffness
            }),
            velocity: plan.rate,
            force: plan.forces,
        };
        let screened = self
            .screen
            .screen(measurement, &reference, &self.guards, &mut self.counts);
        if self.strategy.coordination() {
            if screened.all_valid() {
                self.coordinate(plan, measurement);
            } else {
                // Hold Δτ_R; do not learn across the rejected sample.
                self.coordination_pending = None;
            }
        }
        let force_limit = self.guards.force_limit;
        let torque_limit = self.guards.torque_limit;
        let mut torques = [0.0; A];
        let position_index = self.position_index;
        for (k, &i) in position_index.iter().enumerate() {
            // The coordination moves the whole split: the redundant drives carry Δτ_R more,
            // the position drives −K_c·Δτ_R, in their feed-forward and in the drivetrain
            // deflection their position loops hold (x_d = L_d + F/k) — otherwise the
            // position loops would insist on the old split.
            let shift: f64 = (0..R).map(|j| plan.kc[k][j] * self.correction[j]).sum();
            let (force, saturated) = limit(plan.forces[i] - shift, force_limit[i]);
            if saturated {
                bump(&mut self.counts.command_saturated);
            }
            let d = self.drives[i];
            if !screened.valid[i] {
                let feedforward = self.feedforward(i, plan, force);
                self.commit(
                    i,
                    feedforward + self.held_feedback[i],
                    feedforward,
                    &mut torques,
                );
                continue;
            }
            let (position_before, velocity_before) =
                (self.position_integral[i], self.velocity_integral[i]);
            let x_d = plan.position[i] + force / d.stiffness;
            let e = (x_d - measurement.position[i]) / d.r;
            let kpp = c.position_bandwidth;
            let kip = kpp * kpp / 5.0;
            let kpv = c.inertia_margin * d.loop_inertia * c.velocity_bandwidth;
            let kiv = kpv * c.velocity_bandwidth / 5.0;
            // Anti-windup bounds: neither integral alone may ask for more than the drive's
            // torque limit.
            let (p, p_clamped) = limit(
                self.position_integral[i] + e * dt,
                torque_limit[i] / (kpv * kip),
            );
            self.position_integral[i] = p;
            let omega_cmd = plan.rate[i] / d.r + kpp * e + kip * self.position_integral[i];
            let e_omega = omega_cmd - measurement.velocity[i] / d.r;
            let (v, v_clamped) = limit(
                self.velocity_integral[i] + e_omega * dt,
                torque_limit[i] / kiv,
            );
            self.velocity_integral[i] = v;
            if p_clamped || v_clamped {
                bump(&mut self.counts.integrator_clamped);
            }
            let feedforward = self.feedforward(i, plan, force);
            let torque = feedforward + kpv * e_omega + kiv * self.velocity_integral[i];
            if self.commit(i, torque, feedforward, &mut torques) {
                // Conditional integration: a saturated (or failed) period does not wind up.
                self.position_integral[i] = position_before;
                self.velocity_integral[i] = velocity_before;
                bump(&mut self.counts.integrator_clamped);
            }
        }
        for j in 0..R {
            let i = self.force_index[j];
            let d = self.drives[i];
            let set = plan.forces[i] + self.correction[j];
            let mut force = set;
            if !screened.valid[i] {
                if self.strategy.force_loop() {
                    force += self.force_output[j];
                }
                let (force, saturated) = limit(force, force_limit[i]);
                if saturated {
                    bump(&mut self.counts.command_saturated);
                }
                let feedforward = self.feedforward(i, plan, force);
                self.commit(
                    i,
                    feedforward + self.held_feedback[i],
                    feedforward,
                    &mut torques,
                );
                continue;
            }
            let before = (
                self.force_output[j],
                self.previous_force_error[j],
                self.older_force_error[j],
                self.pid_gradients[j],
            );
            if self.strategy.force_loop() {
                force += self.force_loop(j, set, measurement.force[i], dt);
            }
            let (limited, saturated) = limit(force, force_limit[i]);
            if saturated {
                bump(&mut self.counts.command_saturated);
                if self.strategy.force_loop() {
                    // Back-calculation: the PID's output keeps the set-point at the limit.
                    self.force_output[j] = limited - set;
                    bump(&mut self.counts.integrator_clamped);
                }
            }
            let feedforward = self.feedforward(i, plan, limited);
            let torque = feedforward
                + d.servo_damping * (plan.rate[i] / d.r - measurement.velocity[i] / d.r);
            if self.commit(i, torque, feedforward, &mut torques) && self.strategy.force_loop() {
                (
                    self.force_output[j],
                    self.previous_force_error[j],
                    self.older_force_error[j],
                    self.pid_gradients[j],
                ) = before;
                bump(&mut self.counts.integrator_clamped);
            }
        }
        torques
    }

    fn guard_counts(&self) -> GuardCounts {
        self.counts
    }

    fn max_abs_weight(&self) -> f64 {
        match self.strategy {
            Strategy::NnActiveInternalForce => self
                .pid_networks
                .iter()
                .fold(0.0, |m, n| m.max(n.max_abs_weight())),
            Strategy::NnSynchronousCoordination => self.coordination_network.max_abs_weight(),
            _ => 0.0,
        }
    }
}
