//! The servo layer every strategy shares: each drive's model feed-forward, the position
//! drives' cascade and the saturation of every command.
//!
//! * Feed-forward on the motor shaft from the plan, τ_ff = K_f·F + J_m·L̈_d/r + B_m·L̇_d/r
//!   (+ F_c·tanh(L̇_d/(r·v_c)) where the friction is known), r the output per motor radian.
//! * Position drives: cascaded PI loops in motor units (paper Fig. 5) on the position
//!   error e = (x_d − x)/r with the desired drive position x_d = L_d + F/k (the planned
//!   deflection of the series drivetrain): ω_cmd = L̇_d/r + K_pp·e + K_ip·∫e, then
//!   τ = τ_ff + K_pv·(ω_cmd − ω) + K_iv·∫(ω_cmd − ω), with conditional integration
//!   (a saturated period does not wind up) and each integral bounded so that it alone
//!   asks for at most the torque limit.

use super::gains::AxisGains;
use crate::drive::DriveSet;
use crate::guard::{GuardConfig, GuardCounts, Screened, bump};
use crate::measurement::Measurement;
use crate::plan::Plan;
use parakin_kernel::math;

/// x limited to ±bound, and whether it was limited; a NaN bound limits nothing (never
/// panics, unlike `f64::clamp`).
pub(super) fn limit(x: f64, bound: f64) -> (f64, bool) {
    if x > bound {
        (bound, true)
    } else if x < -bound {
        (-bound, true)
    } else {
        (x, false)
    }
}

/// The drive constants the controller believes in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct DriveBelief {
    pub r: f64,
    pub kf: f64,
    pub rotor_inertia: f64,
    pub viscous: f64,
    pub coulomb: f64,
    pub stiffness: f64,
    /// Whether the actuator has a drive (else an ideal force source: r = K_f = 1).
    pub driven: bool,
}

impl DriveBelief {
    /// Actuator `i`'s drive of `drives`; the Coulomb friction only if `known_friction`.
    pub fn of<const A: usize>(drives: &DriveSet<A>, i: usize, known_friction: bool) -> Self {
        match drives.model(i) {
            Some(m) => Self {
                r: m.output_per_motor_radian,
                kf: m.torque_per_force,
                rotor_inertia: m.drive.rotor_inertia,
                viscous: m.drive.viscous_damping,
                coulomb: if known_friction {
                    m.drive.coulomb_friction
                } else {
                    0.0
                },
                stiffness: m.drive.stiffness,
                driven: true,
            },
            None => Self {
                r: 1.0,
                kf: 1.0,
                rotor_inertia: 0.0,
                viscous: 0.0,
                coulomb: 0.0,
                stiffness: f64::INFINITY,
                driven: false,
            },
        }
    }

    /// The model feed-forward torque for force `force` along the plan.
    #[inline(always)]
    pub fn feedforward(&self, input: &DriveInput, force: f64, coulomb_velocity: f64) -> f64 {
        let omega = input.rate / self.r;
        let alpha = input.acceleration / self.r;
        self.kf * force
            + self.rotor_inertia * alpha
            + self.viscous * omega
            + self.coulomb * math::tanh(omega / coulomb_velocity)
    }

    /// The torque the drive spends on itself beyond K_f·F at the measured velocity and the
    /// planned acceleration, as the controller's model knows it (what a current estimate
    /// of the force is blind to), with the Coulomb friction's shape `s` at that velocity
    /// ([`DriveBelief::coulomb_shape`]).
    #[inline(always)]
    pub fn own_torque(&self, input: &DriveInput, s: f64) -> f64 {
        let omega = input.measured_velocity / self.r;
        self.rotor_inertia * input.acceleration / self.r + self.viscous * omega + self.coulomb * s
    }

    /// s = tanh(ω/v_c), the Coulomb friction's shape at the measured velocity ω: in the
    /// drive's own torque, and the regressor of the friction estimates.
    #[inline(always)]
    pub fn coulomb_shape(&self, input: &DriveInput, coulomb_velocity: f64) -> f64 {
        math::tanh(input.measured_velocity / self.r / coulomb_velocity)
    }
}

/// What the loops of one drive read in a period: the plan's values, the sensors' and the
/// limits.
#[derive(Debug, Clone, Copy)]
pub(super) struct DriveInput {
    pub position: f64,
    pub rate: f64,
    pub acceleration: f64,
    pub force: f64,
    pub measured_position: f64,
    pub measured_velocity: f64,
    pub measured_force: f64,
    pub valid: bool,
    pub force_limit: f64,
    pub torque_limit: f64,
}

impl DriveInput {
    /// Drive `i`'s values (`None` for i ≥ A).
    #[inline(always)]
    pub fn of<const N: usize, const A: usize, const R: usize>(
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

/// The controller's state of one actuator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Axis {
    /// What the controller believes of its drive.
    pub drive: DriveBelief,
    /// Its loops' gains.
    pub gains: AxisGains,
    /// The position and velocity PI integrals.
    pub position_integral: f64,
    pub velocity_integral: f64,
    /// The low-passed measured motor velocity (rad/s), where the gains filter it.
    pub filtered_velocity: f64,
    /// The feedback part of the last safe command (held while the sensors are rejected).
    pub held_feedback: f64,
    /// The last safe command: the drive's torque command.
    pub last_command: f64,
}

impl Axis {
    /// A drive at rest with `gains`.
    pub fn new(drive: DriveBelief, gains: AxisGains) -> Self {
        Self {
            drive,
            gains,
            position_integral: 0.0,
            velocity_integral: 0.0,
            filtered_velocity: 0.0,
            held_feedback: 0.0,
            last_command: 0.0,
        }
    }

    /// The command `torque` (of which `feedforward` is the model's part), saturated at
    /// `torque_limit`, as the drive's command; a non-finite command leaves the last safe
    /// one. True when the command was changed (the caller undoes its integrators).
    #[inline(always)]
    pub fn commit(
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

    /// Holds the last safe feedback on top of `feedforward` (the sensors were rejected).
    #[inline(always)]
    pub fn hold(&mut self, feedforward: f64, torque_limit: f64, counts: &mut GuardCounts) {
        let held = feedforward + self.held_feedback;
        self.commit(held, feedforward, torque_limit, counts);
    }

    /// One period of the position cascade towards force `force` (the drivetrain
    /// deflection it holds, x_d = L_d + F/k) with `feedforward` on top; returns the
    /// position error e (motor radians) and whether the command was saturated (or
    /// refused).
    #[inline(always)]
    pub fn position_cascade(
        &mut self,
        input: &DriveInput,
        force: f64,
        feedforward: f64,
        dt: f64,
        counts: &mut GuardCounts,
    ) -> (f64, bool) {
        let d = self.drive;
        let g = self.gains;
        let (position_before, velocity_before) = (self.position_integral, self.velocity_integral);
        let x_d = input.position + force / d.stiffness;
        let e = (x_d - input.measured_position) / d.r;
        let (kpp, kip, kpv, kiv) = (g.position_kp, g.position_ki, g.velocity_kp, g.velocity_ki);
        // Anti-windup bounds: neither integral alone may ask for more than the drive's
        // torque limit.
        let (p, p_clamped) = limit(
            self.position_integral + e * dt,
            input.torque_limit / (kpv * kip),
        );
        self.position_integral = p;
        let omega_cmd = input.rate / d.r + kpp * e + kip * self.position_integral;
        let e_omega = omega_cmd - self.loop_velocity(input.measured_velocity / d.r, dt);
        let (v, v_clamped) = limit(
            self.velocity_integral + e_omega * dt,
            input.torque_limit / kiv,
        );
        self.velocity_integral = v;
        if p_clamped || v_clamped {
            bump(&mut counts.integrator_clamped);
        }
        let torque = feedforward + kpv * e_omega + kiv * self.velocity_integral;
        let refused = self.commit(torque, feedforward, input.torque_limit, counts);
        if refused {
            // Conditional integration: a saturated (or failed) period does not wind up.
            self.position_integral = position_before;
            self.velocity_integral = velocity_before;
            bump(&mut counts.integrator_clamped);
        }
        (e, refused)
    }

    /// The velocity the loop feeds back: the measured motor velocity `omega`, or where the
    /// gains ask for it, its first-order low-pass v_k = v_{k−1} + α·(ω_k − v_{k−1}),
    /// α = 1 − e^{−ω_lp·dt} (started at the first sample).
    #[inline(always)]
    fn loop_velocity(&mut self, omega: f64, dt: f64) -> f64 {
        let corner = self.gains.velocity_filter;
        if !corner.is_finite() {
            return omega;
        }
        let alpha = 1.0 - math::exp(-corner * dt);
        let filtered = self.filtered_velocity + alpha * (omega - self.filtered_velocity);
        if filtered.is_finite() {
            self.filtered_velocity = filtered;
        }
        self.filtered_velocity
    }

    /// The position error (motor radians) whose proportional path alone asks for the whole
    /// torque limit, τ_max/(K_pv·K_pp) (∞ without a position loop).
    pub fn saturating_error(&self, torque_limit: f64) -> f64 {
        let k = self.gains.velocity_kp * self.gains.position_kp;
        if k > 0.0 {
            torque_limit / k
        } else {
            f64::INFINITY
        }
    }
}
