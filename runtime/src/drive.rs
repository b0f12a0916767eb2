//! Drive models: the constants derived from a spec's [`Drive`], and the conversions
//! between joint-side quantities (force, position) and motor-side ones (torque, angle)
//! that a controller needs.
//!
//! Every drive is described by two numbers:
//!
//! * r, the joint-side displacement per motor radian: r = P/(2π) (m/rad) for a ball screw
//!   of lead P, r = 1/ratio (rad/rad) for a gear;
//! * K_f = r/η, the motor torque per unit of joint-side force or torque: K_f = P/(2π·η) for
//!   a ball screw (the paper's eq. 20), 1/(ratio·η) for a gear.
//!
//! **Efficiency convention.** The reference file's K_f = P/(2π·η) is kept for both power
//! directions: the reaction on the motor is always K_f·F, larger than the ideal r·F. Holding
//! a force F statically therefore takes τm = K_f·F, and the motor-current estimate
//! F̂ = τm/K_f inverts it exactly. When the motor drives the load (F·ẋ > 0) the drive loses
//! (1/η − 1)·F·ẋ ≥ 0, as a real screw does; when the load back-drives the motor (F·ẋ < 0)
//! the same formula *gains* (1/η − 1)·|F·ẋ|, so the model is not passive in that quadrant.
//! The viscous damping and the series damping dominate that gain for the reference drives;
//! the energy test uses η = 1 (`parakin_sim::plant::PlantConfig::lossless`).
//!
//! An actuator without a drive (`None` in `M::DRIVES`) is an ideal force source: its
//! "motor torque" is the force itself (r = K_f = 1) and it has no motor state.
//!
//! The controllers' servo layer and the plant simulation share these conversions.

use parakin_kernel::{Drive, Mechanism, math};

/// A drive or drive-set configuration that cannot be used.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DriveError {
    /// A drive is unusable.
    InvalidDrive {
        /// The actuator (0-based).
        actuator: usize,
        /// What is wrong.
        reason: &'static str,
    },
    /// A limit or offset is unusable.
    InvalidConfig {
        /// What is wrong.
        reason: &'static str,
    },
}

impl core::fmt::Display for DriveError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            DriveError::InvalidDrive { actuator, reason } => {
                write!(f, "drive of actuator #{}: {reason}", actuator + 1)
            }
            DriveError::InvalidConfig { reason } => write!(f, "drive configuration: {reason}"),
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for DriveError {}

/// The derived constants of one drive, validated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriveModel {
    /// The spec's drive.
    pub drive: Drive,
    /// r: joint-side displacement per motor radian, P/(2π) m/rad or 1/ratio rad/rad.
    pub output_per_motor_radian: f64,
    /// K_f = r/η: motor torque per unit joint-side force (N·m/N) or torque (N·m/N·m).
    pub torque_per_force: f64,
}

impl DriveModel {
    /// Validates `drive` (actuator index `actuator` for the error) and derives r and K_f.
    ///
    /// Required: a finite non-zero lead or ratio, efficiency in (0, 1], rotor inertia > 0
    /// (the motor equation divides by it), stiffness > 0 (pre-loading divides by it), and
    /// finite, non-negative damping and friction.
    pub fn new(actuator: usize, drive: Drive) -> Result<Self, DriveError> {
        let bad = |reason| Err(DriveError::InvalidDrive { actuator, reason });
        let r = drive.transmission.output_per_motor_radian();
        if !(r.is_finite() && r != 0.0) {
            return bad("lead or ratio must be finite and non-zero");
        }
        if !(drive.efficiency > 0.0 && drive.efficiency <= 1.0) {
            return bad("efficiency must be in (0, 1]");
        }
        if !(drive.rotor_inertia.is_finite() && drive.rotor_inertia > 0.0) {
            return bad("rotor inertia must be finite and > 0");
        }
        if !(drive.stiffness.is_finite() && drive.stiffness > 0.0) {
            return bad("drivetrain stiffness must be finite and > 0");
        }
        for v in [drive.viscous_damping, drive.coulomb_friction, drive.damping] {
            if !(v.is_finite() && v >= 0.0) {
                return bad("damping and friction must be finite and >= 0");
            }
        }
        Ok(Self {
            drive,
            output_per_motor_radian: r,
            torque_per_force: r / drive.efficiency,
        })
    }

    /// The drive-side regressor of the motor-torque equation: the columns that multiply
    /// (J_m, B_m, F_c) in
    ///
    /// ```text
    ///     τm = K_f·F + J_m·θ̈m + B_m·θ̇m + F_c·tanh(θ̇m / v_c),
    /// ```
    ///
    /// the plant's motor equation (`parakin_sim::plant`) solved for the motor torque, with
    /// θ̇m (rad/s) and θ̈m (rad/s²) the motor velocity and acceleration and v_c (rad/s, > 0)
    /// the smoothing velocity of the Coulomb friction: `[θ̈m, θ̇m, tanh(θ̇m / v_c)]`. It
    /// does not depend on the drive's own values, only on the motion; multiplied by the
    /// drive's `[rotor_inertia, viscous_damping, coulomb_friction]` it is the torque the
    /// motor spends on itself beyond K_f·F (what the current estimate of the force is blind
    /// to). Through the transmission it enters the joint space as J_r,iᵀ/K_f times these
    /// columns.
    #[inline]
    pub fn friction_regressor(
        motor_velocity: f64,
        motor_acceleration: f64,
        smoothing_velocity: f64,
    ) -> [f64; 3] {
        [
            motor_acceleration,
            motor_velocity,
            math::tanh(motor_velocity / smoothing_velocity),
        ]
    }

    /// The drive's own values in the order of [`DriveModel::friction_regressor`]:
    /// `[rotor_inertia, viscous_damping, coulomb_friction]`.
    pub fn friction_parameters(&self) -> [f64; 3] {
        [
            self.drive.rotor_inertia,
            self.drive.viscous_damping,
            self.drive.coulomb_friction,
        ]
    }

    /// Smoothed Coulomb friction on the motor shaft, τ_c = F_c·tanh(θ̇m / v_c) (N·m).
    #[inline]
    pub fn coulomb_torque(&self, motor_velocity: f64, smoothing_velocity: f64) -> f64 {
        self.drive.coulomb_friction * math::tanh(motor_velocity / smoothing_velocity)
    }
}

/// The drives of all `A` actuators with their position offsets and saturation limits: the
/// conversions between joint-side and motor-side quantities.
///
/// Position convention: the joint-side drive position (nut position x for a ball screw,
/// gear output angle for a gear) is x = r·θm + x₀, with the offset x₀ = L(q_home) so that
/// θm = 0 at home with no deflection.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriveSet<const A: usize> {
    models: [Option<DriveModel>; A],
    r: [f64; A],
    kf: [f64; A],
    offsets: [f64; A],
    limits: [f64; A],
}

impl<const A: usize> DriveSet<A> {
    /// Drives `drives` with force limits `limits` (N or N·m, > 0, may be infinite) and
    /// position offsets x₀ `offsets` (m or rad).
    pub fn new(
        drives: &[Option<Drive>; A],
        limits: &[f64; A],
        offsets: &[f64; A],
    ) -> Result<Self, DriveError> {
        let mut models = [None; A];
        let inputs = drives.iter().zip(limits.iter().zip(offsets));
        for (i, (model, (drive, (&limit, &offset)))) in models.iter_mut().zip(inputs).enumerate() {
            if limit.is_nan() || limit <= 0.0 {
                return Err(DriveError::InvalidConfig {
                    reason: "actuator limits must be > 0",
                });
            }
            if !offset.is_finite() {
                return Err(DriveError::InvalidConfig {
                    reason: "position offsets must be finite",
                });
            }
            if let Some(d) = *drive {
                *model = Some(DriveModel::new(i, d)?);
            }
        }
        Ok(Self {
            models,
            r: models.map(|m| m.map_or(1.0, |m| m.output_per_motor_radian)),
            kf: models.map(|m| m.map_or(1.0, |m| m.torque_per_force)),
            offsets: *offsets,
            limits: *limits,
        })
    }

    /// The spec's drives and limits of mechanism `M`, offsets x₀ = L(`M::HOME`).
    pub fn of<M: Mechanism<N, A, P>, const N: usize, const P: usize>() -> Result<Self, DriveError> {
        let mut offsets = [0.0; A];
        M::actuator_coordinates(&M::HOME, &mut offsets);
        Self::new(&M::DRIVES, &M::LIMITS, &offsets)
    }

    /// The same drives, with `drives` replacing the spec's (limits and offsets kept).
    pub fn with_drives(&self, drives: &[Option<Drive>; A]) -> Result<Self, DriveError> {
        Self::new(drives, &self.limits, &self.offsets)
    }

    /// The model of actuator `i`'s drive; `None` for an ideal force source (or `i >= A`).
    pub fn model(&self, i: usize) -> Option<&DriveModel> {
        self.models.get(i).and_then(Option::as_ref)
    }

    /// All drive models (`None`: ideal force source).
    pub fn models(&self) -> &[Option<DriveModel>; A] {
        &self.models
    }

    /// r per actuator (1 for an ideal force source).
    pub fn output_per_motor_radian(&self) -> &[f64; A] {
        &self.r
    }

    /// K_f per actuator (1 for an ideal force source).
    pub fn torque_per_force(&self) -> &[f64; A] {
        &self.kf
    }

    /// Position offsets x₀ (m or rad).
    pub fn offsets(&self) -> &[f64; A] {
        &self.offsets
    }

    /// Force limits (N or N·m).
    pub fn limits(&self) -> &[f64; A] {
        &self.limits
    }

    /// Motor torque limits τm,max = |K_f|·limit: P/(2π·η)·limit for a ball screw,
    /// limit/(ratio·η) for a gear, the force limit itself for an ideal source.
    pub fn torque_limits(&self) -> [f64; A] {
        zip_map(&self.kf, &self.limits, |kf, limit| kf.abs() * limit)
    }

    /// Motor torques that hold joint-side forces `forces` statically: τm = K_f·F.
    pub fn torques_for_forces(&self, forces: &[f64; A]) -> [f64; A] {
        zip_map(&self.kf, forces, |kf, f| kf * f)
    }

    /// Joint-side forces that motor torques `torques` hold statically: F = τm/K_f.
    pub fn forces_for_torques(&self, torques: &[f64; A]) -> [f64; A] {
        zip_map(torques, &self.kf, |t, kf| t / kf)
    }

    /// Motor angles for joint-side drive positions: θm = (x − x₀)/r.
    pub fn motor_angles_for_positions(&self, positions: &[f64; A]) -> [f64; A] {
        let shifted = zip_map(positions, &self.offsets, |x, x0| x - x0);
        zip_map(&shifted, &self.r, |d, r| d / r)
    }

    /// Joint-side drive positions for motor angles: x = r·θm + x₀.
    pub fn positions_for_motor_angles(&self, angles: &[f64; A]) -> [f64; A] {
        let scaled = zip_map(&self.r, angles, |r, angle| r * angle);
        zip_map(&scaled, &self.offsets, |x, x0| x + x0)
    }

    /// Motor velocities for joint-side drive rates: θ̇m = ẋ/r.
    pub fn motor_velocities_for_rates(&self, rates: &[f64; A]) -> [f64; A] {
        zip_map(rates, &self.r, |rate, r| rate / r)
    }

    /// Joint-side drive rates for motor velocities: ẋ = r·θ̇m.
    pub fn rates_for_motor_velocities(&self, velocities: &[f64; A]) -> [f64; A] {
        zip_map(&self.r, velocities, |r, v| r * v)
    }

    /// `torques` clipped to ±[`DriveSet::torque_limits`].
    pub fn saturate(&self, torques: &[f64; A]) -> [f64; A] {
        // m > 0 (never NaN): limits > 0 and K_f ≠ 0 are checked in `new`, so `clamp`
        // cannot panic.
        zip_map(torques, &self.torque_limits(), |t, m| t.clamp(-m, m))
    }
}

/// `f(a_i, b_i)` for every i.
#[inline(always)]
fn zip_map<const A: usize>(a: &[f64; A], b: &[f64; A], f: impl Fn(f64, f64) -> f64) -> [f64; A] {
    let mut out = *a;
    for (x, &y) in out.iter_mut().zip(b) {
        *x = f(*x, y);
    }
    out
}
