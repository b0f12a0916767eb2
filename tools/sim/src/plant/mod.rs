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

mod config;
mod drivetrain;
mod error;
mod multirate;
mod params;
mod state;
#[cfg(test)]
mod tests;

pub use config::{Integrator, PlantConfig, RigidUpdate, SensorConfig, VelocityEstimate};
pub use error::PlantError;
pub use parakin_runtime::{DriveError, DriveModel, DriveSet, Measurement, SplitMix64};
pub use params::{ParameterError, add_point_mass, scale_masses};
pub use state::{Energy, PlantState};

use core::marker::PhantomData;
use drivetrain::StageConstants;
#[cfg(test)]
use drivetrain::smooth_sign;
use multirate::RigidNode;
use parakin_distribution::linalg::{Ldlt, NotPositiveDefinite};
use parakin_kernel::{Mechanism, Role};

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
        plant.limb_forces = plant.stage.forces(&plant.state, &applied, &l, &ld);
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
        self.limb_forces = self.stage.forces(&self.state, &tau, &l, &ld);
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
            let next = s.rk4(h, |x| self.derivative(x, &tau, t, k, frozen))?;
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
            let next = s.rk4(h, |x| {
                let mut l = [0.0; A];
                M::actuator_coordinates(&x.q, &mut l);
                Ok::<_, PlantError>(self.derivative_from(x, tau, &l, jac, &rigid))
            })?;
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
        let node = self.rigid_node(s, t);
        rigid_terms_from(node.mass, node.bias, t)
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
