//! What defines a plant besides its mechanism and initial state ([`PlantConfig`]): the
//! sensors ([`SensorConfig`], [`VelocityEstimate`]), the integrator ([`Integrator`],
//! [`RigidUpdate`]), the drives, limits and parameters.

use parakin_kernel::{Drive, Transmission};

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
    /// Inertial parameters π_plant (see [`scale_masses`](super::scale_masses),
    /// [`add_point_mass`](super::add_point_mass)).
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
