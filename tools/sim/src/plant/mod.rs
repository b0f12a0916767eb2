//! The plant: a simulation of the rigid mechanism with its drives and sensors, generic
//! over any generated [`Mechanism`].
//!
//! # Model
//!
//! State: generalised coordinates q, q̇ (N) and, per driven actuator, the motor angle θm
//! and velocity θ̇m. The rigid mechanism (inertial parameters π_plant, chosen by the caller)
//! obeys
//!
//! ```text
//!     M(q, π)·q̈ = J_r(q)ᵀ·F + τ_ext − c(q, q̇, π) − G(q, π)
//! ```
//!
//! solved with an LDLᵀ factorisation of M (a failure is [`PlantError::MassMatrix`]).
//! F (A) are the true limb forces. For actuator i with a drive (r, K_f = r/η, see
//! [`DriveModel`]): the drive position x = r·θm + x₀ (nut position, or gear
//! output angle), and the series drivetrain between it and the limb carries
//!
//! ```text
//!     F = k·(x − L(q)) + d·(ẋ − L̇(q)),     L̇ = J_r·q̇,
//!     Jm·θ̈m + Bm·θ̇m + Fc·tanh(θ̇m / v_c) = τm − K_f·F,
//! ```
//!
//! which is the paper's eq. 20 with Coulomb friction and a series stiffness k and damping d
//! added (for the gear: x = θm/ratio, F the joint-side torque T, K_f = 1/(ratio·η)). The
//! redundant drives fight through these deflections. An actuator without a drive is an
//! ideal force source, F = its input.
//!
//! The input of a control period is the motor torque command τm (N·m at the motor shaft; N
//! or N·m for an ideal source), held constant over the period (zero-order hold) and
//! saturated at τm,max = |K_f|·limit, the motor torque that holds the actuator's force limit
//! (`M::LIMITS`). The limits on commanded forces belong to the controller; the plant only
//! saturates its motors. The period is integrated in `substeps` classical RK4 steps of the
//! full state (q, q̇, θm, θ̇m), by one of two [`Integrator`]s; a non-finite state is
//! [`PlantError::Diverged`].
//!
//! # Integrators
//!
//! [`Integrator::Rk4`] evaluates every term at every stage; at 10 substeps (0.1 ms) it is the
//! reference. [`Integrator::Multirate`] separates the time scales: the drivetrains are stiff
//! (their forces k·(x − L(q)) swing at a few hundred hertz and amplify any error of L by
//! k, 2·10⁶ N/m on the reference robot's screws), while the rigid terms — J_r(q), M(q) and
//! c + G — vary with the slow motion of the mechanism. So the expensive kernel
//! `forward_dynamics_terms` runs once per control period, at its start t_n, and over the
//! period the rigid terms are extrapolated linearly from it and the previous period's
//! evaluation at t_{n−1}:
//!
//! ```text
//!     X(t) = X_n + (t − t_n)·(X_n − X_{n−1})/(t_n − t_{n−1}),   X ∈ {J_r, M, c + G}
//! ```
//!
//! (second order in the period; the first period, which has no slope yet, is integrated by
//! full RK4 at the same substeps). Each substep takes X at its midpoint for its four stages
//! and factorises that M once (the stages' errors ∓h/2·Ẋ cancel in RK4's weights, so this
//! is second order too). The fast part — L(q), exact at every stage by
//! `actuator_coordinates`, the drivetrain forces and the motors — is integrated by RK4 at
//! `substeps` steps as with the reference.
//!
//! # Sensors
//!
//! Sampled at the end of each period ([`Measurement`]), seeded and deterministic:
//!
//! * force: on a force-controlled actuator (`Role::Force`) a force sensor, F + N(0, σ_s²);
//!   on a position-controlled one the motor-current estimate τm/K_f + N(0, σ_c²), which is
//!   blind to the drive's own inertia and friction and errs by (Jm·θ̈m + Bm·θ̇m + τ_c)/K_f;
//! * position: the encoder, θm quantised to 2π/counts (rounded to the nearest count) and
//!   reported joint-side as x = r·θm,q + x₀ — the drive position, *not* L(q): the two differ
//!   by the deflection F/k. An ideal source has no encoder and reports L(q) exactly;
//! * velocity: by default the finite difference of successive encoder positions over the
//!   control period ([`VelocityEstimate::FiniteDifference`]: quantised, the mean velocity of
//!   the period, half a period late), or the true drive rate.

mod multirate;
mod params;
#[cfg(test)]
mod tests;

pub use parakin_runtime::{DriveError, DriveModel, DriveSet, Measurement, SplitMix64};
pub use params::{ParameterError, add_point_mass, scale_masses};

use core::marker::PhantomData;
use multirate::RigidNode;
use parakin_distribution::linalg::{Ldlt, NotPositiveDefinite};
use parakin_kernel::{Drive, Mechanism, Role, Transmission};

/// A failure of the plant. `Copy` and allocation-free, so the step can return it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PlantError {
    /// A drive of the configuration is unusable.
    InvalidDrive {
        /// The actuator.
        actuator: usize,
        /// What is wrong.
        reason: &'static str,
    },
    /// Another configuration value is unusable.
    InvalidConfig {
        /// What is wrong.
        reason: &'static str,
    },
    /// A non-finite input: an initial state, pre-load force or torque command.
    NonFiniteInput {
        /// Which input.
        what: &'static str,
        /// Its index.
        index: usize,
    },
    /// The control period is not finite and > 0.
    InvalidPeriod {
        /// The period, s.
        dt: f64,
    },
    /// The mass matrix is not positive definite (LDLᵀ pivot D_index = `pivot`, the value a
    /// Cholesky factorisation would take the square root of).
    MassMatrix {
        /// Plant time at the start of the failing substep, s.
        t: f64,
        /// Row of the failing pivot.
        index: usize,
        /// Its value.
        pivot: f64,
    },
    /// The state became non-finite; the plant is left at its last finite substep.
    Diverged {
        /// Plant time at the start of the failing substep, s.
        t: f64,
        /// The failing substep within the control period.
        substep: usize,
    },
}

impl std::fmt::Display for PlantError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PlantError::InvalidDrive { actuator, reason } => {
                write!(f, "drive of actuator #{}: {reason}", actuator + 1)
            }
            PlantError::InvalidConfig { reason } => write!(f, "plant configuration: {reason}"),
            PlantError::NonFiniteInput { what, index } => {
                write!(f, "non-finite {what} at index {index}")
            }
            PlantError::InvalidPeriod { dt } => write!(f, "control period {dt} s is not > 0"),
            PlantError::MassMatrix { t, index, pivot } => write!(
                f,
                "mass matrix not positive definite at t = {t} s (pivot {index} = {pivot:e})"
            ),
            PlantError::Diverged { t, substep } => {
                write!(f, "plant diverged at t = {t} s (substep {substep})")
            }
        }
    }
}

impl std::error::Error for PlantError {}

impl From<DriveError> for PlantError {
    fn from(e: DriveError) -> Self {
        match e {
            DriveError::InvalidDrive { actuator, reason } => {
                PlantError::InvalidDrive { actuator, reason }
            }
            DriveError::InvalidConfig { reason } => PlantError::InvalidConfig { reason },
        }
    }
}

/// How the encoder velocity is derived.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VelocityEstimate {
    /// (x_k − x_{k−1}) / dt_control of the (quantised) encoder positions: the mean velocity
    /// over the last period, resolution (2π/counts)·r/dt. The sample taken at start-up
    /// (no previous position) reports the true rate.
    FiniteDifference,
    /// The true drive rate r·θ̇m (L̇ for an ideal source) at the sampling instant, unquantised.
    True,
}

/// How often the rigid-body terms M(q), c(q, q̇) and G(q) — the expensive kernels — are
/// evaluated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RigidUpdate {
    /// At every RK4 stage: classical RK4 of the whole state (the default).
    EveryStage,
    /// Once per substep at its start, M's LDLᵀ factor and c + G then held over the
    /// four stages; L, J_r and the drives stay per stage. About 3× cheaper; first order in
    /// the slowly varying rigid terms (they lag by about half a substep).
    EverySubstep,
}

/// How a control period is integrated (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Integrator {
    /// Classical RK4 of the whole state at every substep, the rigid terms as
    /// [`RigidUpdate`] says: the reference at 10 substeps.
    Rk4,
    /// RK4 of the whole state with L(q) and the drives exact at every stage and the rigid
    /// terms (J_r, M, c + G) evaluated once per period and extrapolated linearly from the
    /// previous period's.
    Multirate,
}

impl Integrator {
    /// Every integrator, in a fixed order.
    pub const ALL: [Integrator; 2] = [Integrator::Rk4, Integrator::Multirate];

    /// The command-line name: `rk4` or `multirate`.
    pub fn key(self) -> &'static str {
        match self {
            Integrator::Rk4 => "rk4",
            Integrator::Multirate => "multirate",
        }
    }

    /// The integrator of a command-line name.
    pub fn from_key(key: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|i| i.key() == key)
    }
}

/// Sensor configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorConfig<const A: usize> {
    /// Seed of the noise generator.
    pub seed: u64,
    /// Gaussian noise on the force measurements; off: exact values.
    pub noise: bool,
    /// Encoder quantisation; off: exact drive positions.
    pub quantisation: bool,
    /// σ of the force sensor (N or N·m), used on `Role::Force` actuators.
    pub force_sensor_sigma: [f64; A],
    /// σ of the motor-current force estimate (N or N·m), used on `Role::Position` actuators.
    pub current_estimate_sigma: [f64; A],
    /// Encoder counts per motor turn.
    pub encoder_counts_per_turn: f64,
    /// How the velocity is derived.
    pub velocity: VelocityEstimate,
}

impl<const A: usize> SensorConfig<A> {
    /// The reference file's sensors: force sensors σ = 0.02 (N); current estimates
    /// σ = 0.2 N on linear drives and 0.02 N·m on gears (0.2 on an ideal source); 17-bit
    /// encoders; finite-difference velocity; noise and quantisation on.
    pub fn reference(drives: &[Option<Drive>; A], seed: u64) -> Self {
        Self {
            seed,
            noise: true,
            quantisation: true,
            force_sensor_sigma: [0.02; A],
            current_estimate_sigma: drives.map(|drive| match drive {
                Some(Drive {
                    transmission: Transmission::Gear { .. },
                    ..
                }) => 0.02,
                _ => 0.2,
            }),
            encoder_counts_per_turn: (1u64 << 17) as f64,
            velocity: VelocityEstimate::FiniteDifference,
        }
    }

    /// The same sensors without noise and quantisation, with the true velocity: the
    /// measurements are then the exact values (the current estimate still errs by the
    /// drive's friction and inertia — that is the model, not noise).
    pub fn ideal(self) -> Self {
        Self {
            noise: false,
            quantisation: false,
            velocity: VelocityEstimate::True,
            ..self
        }
    }
}

/// Everything that defines a plant besides its mechanism and initial state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantConfig<const A: usize, const P: usize> {
    /// Inertial parameters π_plant (see [`scale_masses`], [`add_point_mass`]).
    pub parameters: [f64; P],
    /// Drives (`None`: ideal force source).
    pub drives: [Option<Drive>; A],
    /// Force limits (N or N·m) whose motor-torque equivalent saturates the input.
    pub limits: [f64; A],
    /// RK4 steps per control period (≥ 1).
    pub substeps: usize,
    /// How a period is integrated.
    pub integrator: Integrator,
    /// Smoothing velocity v_c of the Coulomb friction tanh, rad/s (> 0).
    pub coulomb_velocity: f64,
    /// Plant time at the initial state, s.
    pub start_time: f64,
    /// How often M, c and G are evaluated ([`Integrator::Rk4`] only).
    pub rigid_update: RigidUpdate,
    /// Sensors.
    pub sensors: SensorConfig<A>,
}

impl<const A: usize, const P: usize> PlantConfig<A, P> {
    /// The same configuration with lossless drives: Bm = 0, Coulomb 0, series damping 0,
    /// η = 1 (for energy tests; stiffness and inertia kept).
    pub fn lossless(mut self) -> Self {
        for d in self.drives.iter_mut().flatten() {
            d.viscous_damping = 0.0;
            d.coulomb_friction = 0.0;
            d.damping = 0.0;
            d.efficiency = 1.0;
        }
        self
    }

    /// The same configuration with [`SensorConfig::ideal`] sensors.
    pub fn ideal_sensors(mut self) -> Self {
        self.sensors = self.sensors.ideal();
        self
    }
}

/// The full plant state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantState<const N: usize, const A: usize> {
    /// Generalised coordinates q.
    pub q: [f64; N],
    /// Generalised velocities q̇.
    pub qd: [f64; N],
    /// Motor angles θm, rad (0 for an ideal source).
    pub motor_angle: [f64; A],
    /// Motor velocities θ̇m, rad/s (0 for an ideal source).
    pub motor_velocity: [f64; A],
}

impl<const N: usize, const A: usize> PlantState<N, A> {
    /// self + h·d, componentwise.
    #[inline]
    fn add_scaled(&self, h: f64, d: &Self) -> Self {
        Self {
            q: add_scaled(&self.q, h, &d.q),
            qd: add_scaled(&self.qd, h, &d.qd),
            motor_angle: add_scaled(&self.motor_angle, h, &d.motor_angle),
            motor_velocity: add_scaled(&self.motor_velocity, h, &d.motor_velocity),
        }
    }

    /// The classical RK4 step from `self` with the stage derivatives k1…k4 and
    /// `h_sixth` = h/6: self + h/6·(k1 + 2·(k2 + k3) + k4), componentwise.
    #[inline]
    fn rk4_step(&self, h_sixth: f64, k: [&Self; 4]) -> Self {
        let [k1, k2, k3, k4] = k;
        Self {
            q: rk4_step(&self.q, h_sixth, [&k1.q, &k2.q, &k3.q, &k4.q]),
            qd: rk4_step(&self.qd, h_sixth, [&k1.qd, &k2.qd, &k3.qd, &k4.qd]),
            motor_angle: rk4_step(
                &self.motor_angle,
                h_sixth,
                [
                    &k1.motor_angle,
                    &k2.motor_angle,
                    &k3.motor_angle,
                    &k4.motor_angle,
                ],
            ),
            motor_velocity: rk4_step(
                &self.motor_velocity,
                h_sixth,
                [
                    &k1.motor_velocity,
                    &k2.motor_velocity,
                    &k3.motor_velocity,
                    &k4.motor_velocity,
                ],
            ),
        }
    }

    /// Whether every component is finite.
    pub fn is_finite(&self) -> bool {
        self.q.iter().all(|v| v.is_finite())
            && self.qd.iter().all(|v| v.is_finite())
            && self.motor_angle.iter().all(|v| v.is_finite())
            && self.motor_velocity.iter().all(|v| v.is_finite())
    }
}

/// The plant's energy, J.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Energy {
    /// Kinetic energy of the rigid mechanism, ½·q̇ᵀM q̇.
    pub rigid_kinetic: f64,
    /// Gravitational potential energy V(q).
    pub gravity_potential: f64,
    /// Kinetic energy of the rotors, Σ ½·Jm·θ̇m².
    pub motor_kinetic: f64,
    /// Elastic energy of the drivetrains, Σ ½·k·(x − L)².
    pub drivetrain_potential: f64,
}

impl Energy {
    /// The sum of the four parts.
    pub fn total(&self) -> f64 {
        self.rigid_kinetic + self.gravity_potential + self.motor_kinetic + self.drivetrain_potential
    }
}

/// The plant of mechanism `M` (N coordinates, A actuators, P inertial parameters).
///
/// Stepping allocates nothing: all state is fixed-size arrays.
#[derive(Debug)]
pub struct Plant<M, const N: usize, const A: usize, const P: usize> {
    params: [f64; P],
    drives: DriveSet<A>,
    stage: StageConstants<A>,
    substeps: usize,
    integrator: Integrator,
    rigid_update: RigidUpdate,
    /// The multirate integrator's rigid terms at the start of the last period (`None`
    /// until evaluated).
    last_rigid_node: Option<RigidNode<N, A>>,
    sensors: SensorConfig<A>,
    rng: SplitMix64,
    state: PlantState<N, A>,
    time: f64,
    applied: [f64; A],
    external: [f64; N],
    limb_forces: [f64; A],
    coordinates: [f64; A],
    coordinate_rates: [f64; A],
    measurement: Measurement<A>,
    _mechanism: PhantomData<fn() -> M>,
}

// By hand: a derive would require `M: Clone`.
impl<M, const N: usize, const A: usize, const P: usize> Clone for Plant<M, N, A, P> {
    fn clone(&self) -> Self {
        Self {
            _mechanism: PhantomData,
            ..*self
        }
    }
}

impl<M: Mechanism<N, A, P>, const N: usize, const A: usize, const P: usize> Plant<M, N, A, P> {
    /// The default configuration: π_plant = `M::NOMINAL_PARAMETERS`, `M::DRIVES`,
    /// `M::LIMITS`, RK4 at 10 substeps with M, c, G at every stage (the reference),
    /// v_c = 0.1 rad/s, start time 0, reference sensors with seed 0.
    pub fn default_config() -> PlantConfig<A, P> {
        PlantConfig {
            parameters: M::NOMINAL_PARAMETERS,
            drives: M::DRIVES,
            limits: M::LIMITS,
            substeps: 10,
            integrator: Integrator::Rk4,
            coulomb_velocity: 0.1,
            start_time: 0.0,
            rigid_update: RigidUpdate::EveryStage,
            sensors: SensorConfig::reference(&M::DRIVES, 0),
        }
    }

    /// A plant with [`Plant::default_config`] at (q, q̇), drives pre-loaded to `forces`;
    /// see [`Plant::with_config`].
    pub fn new_at(q: &[f64; N], qd: &[f64; N], forces: &[f64; A]) -> Result<Self, PlantError> {
        Self::with_config(Self::default_config(), q, qd, forces)
    }

    /// A plant at (q, q̇) with its drives pre-loaded to the limb forces `forces`.
    ///
    /// Each motor is placed so that its drivetrain carries exactly that force: x − L(q) =
    /// F/k and ẋ = L̇ = J_r·q̇, i.e. θm = (L + F/k − x₀)/r, θ̇m = L̇/r. The held command is
    /// τm = K_f·F (the static holding torque, saturated; [`Plant::applied_torques`] until
    /// the first step), and the first [`Measurement`] is sampled at once.
    pub fn with_config(
        config: PlantConfig<A, P>,
        q: &[f64; N],
        qd: &[f64; N],
        forces: &[f64; A],
    ) -> Result<Self, PlantError> {
        check_finite("q", q)?;
        check_finite("qd", qd)?;
        check_finite("pre-load force", forces)?;
        check_finite("inertial parameter", &config.parameters)?;
        if config.substeps == 0 {
            return Err(PlantError::InvalidConfig {
                reason: "substeps must be >= 1",
            });
        }
        if !(config.coulomb_velocity.is_finite() && config.coulomb_velocity > 0.0) {
            return Err(PlantError::InvalidConfig {
                reason: "coulomb_velocity must be > 0",
            });
        }
        if !config.start_time.is_finite() {
            return Err(PlantError::InvalidConfig {
                reason: "start_time must be finite",
            });
        }
        let s = &config.sensors;
        if !(s.encoder_counts_per_turn.is_finite() && s.encoder_counts_per_turn > 0.0) {
            return Err(PlantError::InvalidConfig {
                reason: "encoder counts must be > 0",
            });
        }
        if !s
            .force_sensor_sigma
            .iter()
            .chain(&s.current_estimate_sigma)
            .all(|v| *v >= 0.0)
        {
            return Err(PlantError::InvalidConfig {
                reason: "noise sigmas must be >= 0",
            });
        }
        let mut offsets = [0.0; A];
        M::actuator_coordinates(&M::HOME, &mut offsets);
        let drives = DriveSet::new(&config.drives, &config.limits, &offsets)?;

        let (l, ld) = coordinates_and_rates::<M, N, A, P>(q, qd);
        let mut state = PlantState {
            q: *q,
            qd: *qd,
            motor_angle: [0.0; A],
            motor_velocity: [0.0; A],
        };
        let motors = state.motor_angle.iter_mut().zip(&mut state.motor_velocity);
        let preloads = drives.models().iter().zip(forces).zip(&offsets);
        for ((angle, velocity), (((model, force), offset), (l, ld))) in
            motors.zip(preloads.zip(l.iter().zip(&ld)))
        {
            if let Some(m) = model {
                let r = m.output_per_motor_radian;
                *angle = (l + force / m.drive.stiffness - offset) / r;
                *velocity = ld / r;
            }
        }
        // `step` relies on a finite state at the start of every substep.
        if !state.is_finite() {
            return Err(PlantError::InvalidConfig {
                reason: "the pre-loaded motor state is not finite",
            });
        }
        let applied = drives.saturate(&drives.torques_for_forces(forces));
        let mut plant = Self {
            params: config.parameters,
            drives,
            stage: StageConstants::new(&drives, config.coulomb_velocity),
            substeps: config.substeps,
            integrator: config.integrator,
            rigid_update: config.rigid_update,
            last_rigid_node: None,
            sensors: config.sensors,
            rng: SplitMix64::new(config.sensors.seed),
            state,
            time: config.start_time,
            applied,
            external: [0.0; N],
            limb_forces: [0.0; A],
            coordinates: l,
            coordinate_rates: ld,
            measurement: Measurement {
                time: config.start_time,
                position: [0.0; A],
                velocity: [0.0; A],
                force: [0.0; A],
            },
            _mechanism: PhantomData,
        };
        plant.limb_forces = plant.drivetrain_forces(&plant.state, &applied, &l, &ld);
        plant.sample(None);
        Ok(plant)
    }

    /// Integrates one control period `dt_control` (s) with the motor torque commands
    /// `motor_torques` (N·m at the motor shafts; N or N·m for an ideal source) held
    /// constant and saturated at ±[`DriveSet::torque_limits`], in `substeps` RK4 steps,
    /// and returns the sample taken at its end.
    ///
    /// Errors: a non-finite command or period (nothing changes), a non-finite state
    /// ([`PlantError::Diverged`]) or an indefinite mass matrix — the plant is then left at
    /// its last finite substep.
    pub fn step(
        &mut self,
        motor_torques: &[f64; A],
        dt_control: f64,
    ) -> Result<Measurement<A>, PlantError> {
        if !(dt_control.is_finite() && dt_control > 0.0) {
            return Err(PlantError::InvalidPeriod { dt: dt_control });
        }
        check_finite("motor torque", motor_torques)?;
        let tau = self.drives.saturate(motor_torques);
        self.applied = tau;
        let t0 = self.time;
        match self.integrator {
            Integrator::Rk4 => self.integrate_rk4(&tau, dt_control)?,
            Integrator::Multirate => self.integrate_multirate(&tau, dt_control)?,
        }
        self.time = t0 + dt_control;
        let (l, ld) = coordinates_and_rates::<M, N, A, P>(&self.state.q, &self.state.qd);
        self.coordinates = l;
        self.coordinate_rates = ld;
        self.limb_forces = self.drivetrain_forces(&self.state, &tau, &l, &ld);
        self.sample(Some(dt_control));
        Ok(self.measurement)
    }

    /// One period of classical RK4 at `substeps` steps ([`Integrator::Rk4`]).
    fn integrate_rk4(&mut self, tau: &[f64; A], dt_control: f64) -> Result<(), PlantError> {
        let tau = *tau;
        let h = dt_control / self.substeps as f64;
        let t0 = self.time;
        for k in 0..self.substeps {
            let t = t0 + k as f64 * h;
            // Finite: checked at construction and at the end of every substep.
            let s = self.state;
            let held;
            let frozen = match self.rigid_update {
                RigidUpdate::EveryStage => None,
                RigidUpdate::EverySubstep => {
                    held = self.rigid_terms(&s, t)?;
                    Some(&held)
                }
            };
            let k1 = self.derivative(&s, &tau, t, k, frozen)?;
            let k2 = self.derivative(&s.add_scaled(0.5 * h, &k1), &tau, t, k, frozen)?;
            let k3 = self.derivative(&s.add_scaled(0.5 * h, &k2), &tau, t, k, frozen)?;
            let k4 = self.derivative(&s.add_scaled(h, &k3), &tau, t, k, frozen)?;
            let next = s.rk4_step(h / 6.0, [&k1, &k2, &k3, &k4]);
            if !next.is_finite() {
                return Err(PlantError::Diverged { t, substep: k });
            }
            self.state = next;
            self.time = t + h;
        }
        Ok(())
    }

    /// One period of the multirate integrator ([`Integrator::Multirate`]): the rigid terms
    /// at the period's start and their slope from the previous period's, then RK4 at
    /// `substeps` steps with the terms extrapolated to each substep's midpoint (M factorised
    /// there once) and L(q) at every stage. The first period (no slope yet) is full RK4.
    fn integrate_multirate(&mut self, tau: &[f64; A], dt_control: f64) -> Result<(), PlantError> {
        let h = dt_control / self.substeps as f64;
        let t0 = self.time;
        let node = self.rigid_node(&self.state, t0);
        let previous = self.last_rigid_node.replace(node);
        let Some(slope) = previous.and_then(|previous| node.slope_from(&previous)) else {
            return self.integrate_rk4(tau, dt_control);
        };
        for k in 0..self.substeps {
            let t = t0 + k as f64 * h;
            let s = self.state;
            // With X linear in t the stages' errors (−h/2, 0, 0, +h/2)·Ẋ cancel in RK4's
            // weights: the midpoint's terms for all four stages stay second order.
            let midpoint = node.extrapolated(&slope, t + 0.5 * h - t0);
            let rigid = RigidTerms {
                factor: Ldlt::factor(midpoint.mass)
                    .map_err(|failure| rigid_failure(&s, t, k, failure))?,
                bias: midpoint.bias,
            };
            let jac = &midpoint.jacobian;
            let stage = |s: &PlantState<N, A>| {
                let mut l = [0.0; A];
                M::actuator_coordinates(&s.q, &mut l);
                self.derivative_from(s, tau, &l, jac, &rigid)
            };
            let k1 = stage(&s);
            let k2 = stage(&s.add_scaled(0.5 * h, &k1));
            let k3 = stage(&s.add_scaled(0.5 * h, &k2));
            let k4 = stage(&s.add_scaled(h, &k3));
            let next = s.rk4_step(h / 6.0, [&k1, &k2, &k3, &k4]);
            if !next.is_finite() {
                return Err(PlantError::Diverged { t, substep: k });
            }
            self.state = next;
            self.time = t + h;
        }
        Ok(())
    }

    /// J_r, M and c + G at `s` (time `t`): one `forward_dynamics_terms`.
    fn rigid_node(&self, s: &PlantState<N, A>, t: f64) -> RigidNode<N, A> {
        let mut l = [0.0; A];
        let mut node = RigidNode::zero(t);
        M::forward_dynamics_terms(
            &s.q,
            &s.qd,
            &self.params,
            &mut l,
            &mut node.jacobian,
            &mut node.mass,
            &mut node.bias,
        );
        node
    }

    /// The state derivative (q̇, q̈, θ̇m, θ̈m) at `s` under commands `tau`.
    #[inline]
    // i < A, j < N: jac is [[f64; N]; A], the rest [f64; A] or [f64; N]. (Indexed, not
    // zipped: the zipped L̇ and right-hand side made the plant step ≈7 % slower.)
    #[allow(clippy::indexing_slicing)]
    fn derivative(
        &self,
        s: &PlantState<N, A>,
        tau: &[f64; A],
        t: f64,
        substep: usize,
        frozen: Option<&RigidTerms<N>>,
    ) -> Result<PlantState<N, A>, PlantError> {
        // A non-finite stage state is not checked for here: it makes the factorisation fail
        // (reported as divergence, not as an indefinite M) or the substep's result
        // non-finite, which `step` checks.
        let mut l = [0.0; A];
        let mut jac = [[0.0; N]; A];
        let fresh;
        let rigid = match frozen {
            Some(r) => {
                M::actuator_coordinates(&s.q, &mut l);
                M::actuator_jacobian(&s.q, &mut jac);
                r
            }
            None => {
                // One call for L, J_r, M and c + G: they share most of their work.
                let mut mass = [[0.0; N]; N];
                let mut bias = [0.0; N];
                M::forward_dynamics_terms(
                    &s.q,
                    &s.qd,
                    &self.params,
                    &mut l,
                    &mut jac,
                    &mut mass,
                    &mut bias,
                );
                fresh = RigidTerms {
                    factor: Ldlt::factor(mass)
                        .map_err(|failure| rigid_failure(s, t, substep, failure))?,
                    bias,
                };
                &fresh
            }
        };
        Ok(self.derivative_from(s, tau, &l, &jac, rigid))
    }

    /// The state derivative at `s` given L(q), J_r and the rigid terms there: the drivetrain
    /// forces F and the motor accelerations from L and L̇ = J_r·q̇, and q̈ from
    /// M·q̈ = J_rᵀ·F + τ_ext − (c + G).
    #[inline(always)]
    // j < N: `rhs` and the Jacobian's rows are [f64; N], so are `bias` and `external`.
    #[allow(clippy::indexing_slicing)]
    fn derivative_from(
        &self,
        s: &PlantState<N, A>,
        tau: &[f64; A],
        l: &[f64; A],
        jac: &[[f64; N]; A],
        rigid: &RigidTerms<N>,
    ) -> PlantState<N, A> {
        let ld = rates(jac, &s.qd);
        let f = self.stage.forces(s, tau, l, &ld);
        let motor_acc = self.stage.motor_accelerations(s, tau, &f);
        let mut rhs: [f64; N] = core::array::from_fn(|j| self.external[j] - rigid.bias[j]);
        for (row, fi) in jac.iter().zip(&f) {
            for j in 0..N {
                rhs[j] += row[j] * fi;
            }
        }
        rigid.factor.solve_in_place(&mut rhs);
        PlantState {
            q: s.qd,
            qd: rhs,
            motor_angle: s.motor_velocity,
            motor_velocity: motor_acc,
        }
    }

    /// The LDLᵀ factor of M(q) and c(q, q̇) + G(q) at `s`.
    fn rigid_terms(&self, s: &PlantState<N, A>, t: f64) -> Result<RigidTerms<N>, PlantError> {
        let mut l = [0.0; A];
        let mut jac = [[0.0; N]; A];
        let mut mass = [[0.0; N]; N];
        let mut bias = [0.0; N];
        M::forward_dynamics_terms(
            &s.q,
            &s.qd,
            &self.params,
            &mut l,
            &mut jac,
            &mut mass,
            &mut bias,
        );
        rigid_terms_from(mass, bias, t)
    }

    /// Limb forces F at `s` given L and L̇: k·(x − L) + d·(ẋ − L̇) for a drive, the
    /// command for an ideal source.
    #[inline]
    fn drivetrain_forces(
        &self,
        s: &PlantState<N, A>,
        tau: &[f64; A],
        l: &[f64; A],
        ld: &[f64; A],
    ) -> [f64; A] {
        self.stage.forces(s, tau, l, ld)
    }

    /// Takes the sensor sample of the current state; `dt` is the period since the last
    /// sample (`None` at start-up).
    // i < A: every array read here is [_; A] (the state's, the sensors', the drives' and
    // `M::ROLES`), so are the measurement's.
    #[allow(clippy::indexing_slicing)]
    fn sample(&mut self, dt: Option<f64>) {
        let sensors = self.sensors;
        let resolution = 2.0 * core::f64::consts::PI / sensors.encoder_counts_per_turn;
        let previous = self.measurement.position;
        let offsets = *self.drives.offsets();
        let kf = *self.drives.torque_per_force();
        let mut m = Measurement {
            time: self.time,
            ..self.measurement
        };
        for i in 0..A {
            let (position, rate) = match self.drives.model(i) {
                Some(d) => {
                    let r = d.output_per_motor_radian;
                    let mut angle = self.state.motor_angle[i];
                    if sensors.quantisation {
                        angle = (angle / resolution).round() * resolution;
                    }
                    (r * angle + offsets[i], r * self.state.motor_velocity[i])
                }
                None => (self.coordinates[i], self.coordinate_rates[i]),
            };
            m.position[i] = position;
            m.velocity[i] = match (sensors.velocity, dt) {
                (VelocityEstimate::FiniteDifference, Some(dt)) => (position - previous[i]) / dt,
                _ => rate,
            };
            let noise = if sensors.noise {
                self.rng.gaussian()
            } else {
                0.0
            };
            m.force[i] = match M::ROLES[i] {
                Role::Force => self.limb_forces[i] + sensors.force_sensor_sigma[i] * noise,
                Role::Position => {
                    self.applied[i] / kf[i] + sensors.current_estimate_sigma[i] * noise
                }
            };
        }
        self.measurement = m;
    }

    /// The sensors' configuration.
    pub fn sensors(&self) -> &SensorConfig<A> {
        &self.sensors
    }

    /// The latest sample (the one [`Plant::step`] returned, or the start-up one).
    pub fn measurement(&self) -> &Measurement<A> {
        &self.measurement
    }

    /// The true state.
    pub fn state(&self) -> &PlantState<N, A> {
        &self.state
    }

    /// The true q.
    pub fn q(&self) -> &[f64; N] {
        &self.state.q
    }

    /// The true q̇.
    pub fn qd(&self) -> &[f64; N] {
        &self.state.qd
    }

    /// Plant time, s.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The true limb (drive) forces F at the current state, N or N·m: what each actuator
    /// applies to the mechanism, k·(x − L) + d·(ẋ − L̇) for a drive.
    pub fn limb_forces(&self) -> &[f64; A] {
        &self.limb_forces
    }

    /// The true actuator coordinates L(q) at the current state.
    pub fn actuator_coordinates(&self) -> &[f64; A] {
        &self.coordinates
    }

    /// The true actuator rates L̇ = J_r·q̇ at the current state.
    pub fn actuator_rates(&self) -> &[f64; A] {
        &self.coordinate_rates
    }

    /// The true drive positions x = r·θm + x₀ (L(q) for an ideal source).
    pub fn drive_positions(&self) -> [f64; A] {
        let mut x = self.coordinates;
        let drives = self.drives.models().iter().zip(self.drives.offsets());
        for ((x, angle), (model, offset)) in x.iter_mut().zip(&self.state.motor_angle).zip(drives) {
            if let Some(m) = model {
                *x = m.output_per_motor_radian * angle + offset;
            }
        }
        x
    }

    /// The commands of the last period after saturation (the holding torques before the
    /// first step).
    pub fn applied_torques(&self) -> &[f64; A] {
        &self.applied
    }

    /// The plant's inertial parameters π_plant.
    pub fn parameters(&self) -> &[f64; P] {
        &self.params
    }

    /// The plant's drives, with the conversions between forces and motor torques.
    pub fn drives(&self) -> &DriveSet<A> {
        &self.drives
    }

    /// RK4 steps per control period.
    pub fn substeps(&self) -> usize {
        self.substeps
    }

    /// How a period is integrated.
    pub fn integrator(&self) -> Integrator {
        self.integrator
    }

    /// Sets the external generalised forces τ_ext (N), held until changed.
    pub fn set_external_forces(&mut self, tau_ext: &[f64; N]) -> Result<(), PlantError> {
        check_finite("external force", tau_ext)?;
        self.external = *tau_ext;
        Ok(())
    }

    /// The external generalised forces τ_ext.
    pub fn external_forces(&self) -> &[f64; N] {
        &self.external
    }

    /// The plant's energy at the current state.
    pub fn energy(&self) -> Energy {
        let s = &self.state;
        let x = self.drive_positions();
        let mut motor_kinetic = 0.0;
        let mut drivetrain_potential = 0.0;
        let positions = x.iter().zip(&self.coordinates);
        for ((model, w), (x, l)) in self
            .drives
            .models()
            .iter()
            .zip(&s.motor_velocity)
            .zip(positions)
        {
            if let Some(m) = model {
                motor_kinetic += 0.5 * m.drive.rotor_inertia * w.powi(2);
                drivetrain_potential += 0.5 * m.drive.stiffness * (x - l).powi(2);
            }
        }
        Energy {
            rigid_kinetic: M::kinetic_energy(&s.q, &s.qd, &self.params),
            gravity_potential: M::potential_energy(&s.q, &self.params),
            motor_kinetic,
            drivetrain_potential,
        }
    }
}

/// L(q) and L̇ = J_r(q)·q̇.
fn coordinates_and_rates<M: Mechanism<N, A, P>, const N: usize, const A: usize, const P: usize>(
    q: &[f64; N],
    qd: &[f64; N],
) -> ([f64; A], [f64; A]) {
    let mut l = [0.0; A];
    let mut jac = [[0.0; N]; A];
    M::actuator_coordinates(q, &mut l);
    M::actuator_jacobian(q, &mut jac);
    (l, rates(&jac, qd))
}

/// L̇ = J_r·q̇.
#[inline]
// i < A: jac is [[f64; N]; A]. (Indexed, not zipped: in the plant step's derivative the
// zipped form was measurably slower.)
#[allow(clippy::indexing_slicing)]
fn rates<const N: usize, const A: usize>(jac: &[[f64; N]; A], qd: &[f64; N]) -> [f64; A] {
    core::array::from_fn(|i| dot(&jac[i], qd))
}

#[inline]
fn dot<const N: usize>(a: &[f64; N], b: &[f64; N]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// x + h·d, componentwise.
#[inline]
fn add_scaled<const K: usize>(x: &[f64; K], h: f64, d: &[f64; K]) -> [f64; K] {
    let mut out = *x;
    for (o, d) in out.iter_mut().zip(d) {
        *o += h * d;
    }
    out
}

/// x + h/6·(k1 + 2·(k2 + k3) + k4), componentwise (`h_sixth` = h/6).
#[inline]
fn rk4_step<const K: usize>(x: &[f64; K], h_sixth: f64, k: [&[f64; K]; 4]) -> [f64; K] {
    let [k1, k2, k3, k4] = k;
    let mut out = *x;
    for ((o, (a, b)), (c, d)) in out.iter_mut().zip(k1.iter().zip(k2)).zip(k3.iter().zip(k4)) {
        *o += h_sixth * (a + 2.0 * (b + c) + d);
    }
    out
}

fn check_finite<const K: usize>(what: &'static str, v: &[f64; K]) -> Result<(), PlantError> {
    match v.iter().position(|x| !x.is_finite()) {
        Some(index) => Err(PlantError::NonFiniteInput { what, index }),
        None => Ok(()),
    }
}

/// M(q)'s LDLᵀ factor and the bias c + G, at one state.
#[derive(Debug, Clone, Copy)]
struct RigidTerms<const N: usize> {
    /// The LDLᵀ factorisation of M.
    factor: Ldlt<[[f64; N]; N]>,
    /// c(q, q̇) + G(q).
    bias: [f64; N],
}

/// The per-actuator constants of the stage equations, flattened from the [`DriveSet`] into
/// arrays (an ideal source: `driven` false, the rest unused).
#[derive(Debug, Clone, Copy)]
struct StageConstants<const A: usize> {
    driven: [bool; A],
    /// r
    output_per_motor_radian: [f64; A],
    /// x₀
    offset: [f64; A],
    /// k
    stiffness: [f64; A],
    /// d
    damping: [f64; A],
    /// Bm
    viscous: [f64; A],
    /// Fc
    coulomb: [f64; A],
    /// K_f
    torque_per_force: [f64; A],
    /// 1/Jm
    inverse_rotor_inertia: [f64; A],
    /// 1/v_c
    inverse_coulomb_velocity: f64,
}

impl<const A: usize> StageConstants<A> {
    fn new(drives: &DriveSet<A>, coulomb_velocity: f64) -> Self {
        let models = drives.models();
        // A drive's constant, or `ideal` for an ideal source.
        let each =
            |ideal: f64, of: fn(&DriveModel) -> f64| models.map(|m| m.as_ref().map_or(ideal, of));
        Self {
            driven: models.map(|m| m.is_some()),
            output_per_motor_radian: each(1.0, |m| m.output_per_motor_radian),
            offset: *drives.offsets(),
            stiffness: each(0.0, |m| m.drive.stiffness),
            damping: each(0.0, |m| m.drive.damping),
            viscous: each(0.0, |m| m.drive.viscous_damping),
            coulomb: each(0.0, |m| m.drive.coulomb_friction),
            torque_per_force: each(1.0, |m| m.torque_per_force),
            inverse_rotor_inertia: each(0.0, |m| 1.0 / m.drive.rotor_inertia),
            inverse_coulomb_velocity: 1.0 / coulomb_velocity,
        }
    }

    /// Limb forces F at `s` given L and L̇: k·(x − L) + d·(ẋ − L̇) for a drive, the
    /// command for an ideal source.
    #[inline]
    // i < A: every array here is [_; A].
    #[allow(clippy::indexing_slicing)]
    fn forces<const N: usize>(
        &self,
        s: &PlantState<N, A>,
        tau: &[f64; A],
        l: &[f64; A],
        ld: &[f64; A],
    ) -> [f64; A] {
        core::array::from_fn(|i| {
            if self.driven[i] {
                let r = self.output_per_motor_radian[i];
                let x = r * s.motor_angle[i] + self.offset[i];
                let xd = r * s.motor_velocity[i];
                self.stiffness[i] * (x - l[i]) + self.damping[i] * (xd - ld[i])
            } else {
                tau[i]
            }
        })
    }

    /// The motor accelerations at `s` under the commands `tau` and limb forces `f`, from
    /// Jm·θ̈m = τm − Bm·θ̇m − τ_c(θ̇m) − K_f·F (0 for an ideal source).
    #[inline]
    // i < A: every array here is [_; A].
    #[allow(clippy::indexing_slicing)]
    fn motor_accelerations<const N: usize>(
        &self,
        s: &PlantState<N, A>,
        tau: &[f64; A],
        f: &[f64; A],
    ) -> [f64; A] {
        core::array::from_fn(|i| {
            if self.driven[i] {
                let w = s.motor_velocity[i];
                (tau[i]
                    - self.viscous[i] * w
                    - self.coulomb[i] * smooth_sign(w * self.inverse_coulomb_velocity)
                    - self.torque_per_force[i] * f[i])
                    * self.inverse_rotor_inertia[i]
            } else {
                0.0
            }
        })
    }
}

/// tanh x to within 2 ulp of `f64::tanh` (measured worst relative difference 4·10⁻¹⁶), and
/// cheaper: Cephes' rational form x + x³·P(x²)/Q(x²) up to |x| = 0.625, beyond it
/// (1 − e)/(1 + e) with e = exp(−2|x|) ≤ 0.29 (no cancellation), and exactly ±1 from
/// |x| = 19.0625 on, where that quotient rounds to 1 (the drives' motor velocities sit far
/// beyond the smoothing velocity, so this skips the exponential in most calls).
#[inline]
fn smooth_sign(x: f64) -> f64 {
    /// 19.0625 ≥ 55·ln2/2 ≈ 19.0615: from here e = exp(−2|x|) ≤ 2⁻⁵⁵.
    const SATURATED: f64 = 19.0625;
    const P: [f64; 3] = [
        -0.964_399_179_425_052_3,
        -99.287_723_100_191_85,
        -1_614.687_684_417_084_5,
    ];
    const Q: [f64; 3] = [
        112.811_678_491_632_93,
        2_235.488_390_601_004_5,
        4_844.063_053_251_255,
    ];
    let a = x.abs();
    if a >= SATURATED {
        // e ≤ 2⁻⁵⁵: 1 − e and 1 + e both round to 1, so the quotient below is exactly 1.
        1.0_f64.copysign(x)
    } else if a > 0.625 {
        let e = (-2.0 * a).exp();
        ((1.0 - e) / (1.0 + e)).copysign(x)
    } else {
        let s = x * x;
        let p = (P[0] * s + P[1]) * s + P[2];
        let q = ((s + Q[0]) * s + Q[1]) * s + Q[2];
        x + x * s * (p / q)
    }
}

/// A failed factorisation of M at the stage state `s` of `substep` (plant time `t` at its
/// start): [`PlantError::Diverged`] if `s` is not finite (M is then NaN), else
/// [`PlantError::MassMatrix`] with the failing pivot.
#[cold]
fn rigid_failure<const N: usize, const A: usize>(
    s: &PlantState<N, A>,
    t: f64,
    substep: usize,
    NotPositiveDefinite { index, pivot }: NotPositiveDefinite,
) -> PlantError {
    if s.is_finite() {
        PlantError::MassMatrix { t, index, pivot }
    } else {
        PlantError::Diverged { t, substep }
    }
}

/// The LDLᵀ factor of `mass` and the bias c + G (a failure is [`PlantError::MassMatrix`]
/// at time `t`).
#[inline]
fn rigid_terms_from<const N: usize>(
    mass: [[f64; N]; N],
    bias: [f64; N],
    t: f64,
) -> Result<RigidTerms<N>, PlantError> {
    let factor = Ldlt::factor(mass).map_err(|NotPositiveDefinite { index, pivot }| {
        PlantError::MassMatrix { t, index, pivot }
    })?;
    Ok(RigidTerms { factor, bias })
}
