//! The gains of every loop of every actuator: the paper's rule, or synthesised from the
//! spec ([`crate::tuning`]).

use super::config::ControlConfig;
use crate::drive::DriveSet;
use parakin_kernel::math;

/// The gains of one actuator's loops (motor units: torque in N·m, angles in rad; for an
/// ideal source the joint's own units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisGains {
    /// K_pp, position loop (1/s): ω_cmd = L̇_d/r + K_pp·e + K_ip·∫e.
    pub position_kp: f64,
    /// K_ip, position loop integral (1/s²).
    pub position_ki: f64,
    /// K_pv, velocity loop (N·m·s/rad): τ = τ_ff + K_pv·e_ω + K_iv·∫e_ω.
    pub velocity_kp: f64,
    /// K_iv, velocity loop integral (N·m/rad).
    pub velocity_ki: f64,
    /// ω_lp, the corner of the first-order low-pass on the velocity loop's measured
    /// velocity (rad/s; ∞: none, as in the paper's rule).
    pub velocity_filter: f64,
    /// K_d,drive, a force drive's servo damping (N·m·s/rad): τ = τ_ff + K_d·(L̇_d/r − ω).
    pub servo_damping: f64,
    /// K_p, K_i (1/s), K_d (s) of the force PID (N of set-point per N of error).
    pub force_pid: [f64; 3],
    /// The factor on the force PID's increments (the paper's rule holds a stiff drive's
    /// loop at min(1, (ω_v/ω₀)²); 1 for synthesised gains, 0 for an ideal source).
    pub force_gain_scale: f64,
    /// Upper bounds of the network PID's gains (K_p, K_i, K_d).
    pub network_gain_max: [f64; 3],
    /// Scale of the network PID's force inputs (N).
    pub network_force_scale: f64,
    /// Scale of the force errors in the networks' inputs and costs (N).
    pub network_error_scale: f64,
    /// |Δτ_R| ≤ this bound on a redundant drive's coordination correction (N or N·m).
    pub coordination_bound: f64,
}

impl ControlConfig {
    /// The paper's rule's per-actuator gains for `drives` (ideal sources with the
    /// mechanism's inertia `loop_inertia` along them; zeros for none).
    pub fn paper_gains<const A: usize>(
        &self,
        drives: &DriveSet<A>,
        loop_inertia: &[f64; A],
    ) -> Gains<A> {
        Gains::paper(self, drives, loop_inertia)
    }
}

impl AxisGains {
    /// No loop at all.
    pub const ZERO: AxisGains = AxisGains {
        position_kp: 0.0,
        position_ki: 0.0,
        velocity_kp: 0.0,
        velocity_ki: 0.0,
        velocity_filter: f64::INFINITY,
        servo_damping: 0.0,
        force_pid: [0.0; 3],
        force_gain_scale: 0.0,
        network_gain_max: [0.0; 3],
        network_force_scale: 1.0,
        network_error_scale: 1.0,
        coordination_bound: 0.0,
    };
}

/// The gains of all `A` actuators.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gains<const A: usize> {
    /// Per actuator.
    pub axes: [AxisGains; A],
}

impl AxisGains {
    /// The paper's rule's velocity loop on the inertia `inertia` it accelerates:
    /// (K_pv, K_iv) = (m·J·ω_v, K_pv·ω_v/5).
    pub fn paper_velocity(config: &ControlConfig, inertia: f64) -> (f64, f64) {
        let kpv = config.inertia_margin * inertia * config.velocity_bandwidth;
        (kpv, kpv * config.velocity_bandwidth / 5.0)
    }
}

impl<const A: usize> Gains<A> {
    /// The paper's rule (the gains tuned once on the reference robot, [`ControlConfig`]'s
    /// documentation): K_pv = m·J·ω_v with J the rotor inertia (or `loop_inertia[i]` for an
    /// ideal source: the mechanism's inertia along the actuator, 0 without it),
    /// K_iv = K_pv·ω_v/5, K_pp = ω_p, K_ip = ω_p²/5, K_d,drive = 2·ζ·ω₀·J_m with
    /// ω₀² = K_f·k·r/J_m, and the force PID scaled by min(1, (ω_v/ω₀)²).
    pub fn paper(config: &ControlConfig, drives: &DriveSet<A>, loop_inertia: &[f64; A]) -> Self {
        let mut axes = [AxisGains::ZERO; A];
        for (i, (g, &ideal_inertia)) in axes.iter_mut().zip(loop_inertia).enumerate() {
            let c = config;
            let (inertia, damping, scale) = match drives.model(i) {
                Some(m) => {
                    let (r, kf, jm) = (
                        m.output_per_motor_radian,
                        m.torque_per_force,
                        m.drive.rotor_inertia,
                    );
                    let omega0 = math::sqrt(kf * m.drive.stiffness * r / jm);
                    let damping = 2.0 * c.drive_damping_ratio * omega0 * jm;
                    let ratio = c.velocity_bandwidth / omega0;
                    let scale = if ratio.is_finite() && ratio < 1.0 {
                        ratio * ratio
                    } else {
                        1.0
                    };
                    (jm, if damping.is_finite() { damping } else { 0.0 }, scale)
                }
                // An ideal source applies its command exactly (ω₀ = ∞): a force loop around
                // it would only feed the sensor's noise back.
                None => (ideal_inertia, 0.0, 0.0),
            };
            let kpp = c.position_bandwidth;
            let (kpv, kiv) = AxisGains::paper_velocity(c, inertia);
            *g = AxisGains {
                position_kp: kpp,
                position_ki: kpp * kpp / 5.0,
                velocity_kp: kpv,
                velocity_ki: kiv,
                velocity_filter: f64::INFINITY,
                servo_damping: damping,
                force_pid: [c.force_kp, c.force_ki, c.force_kd],
                force_gain_scale: scale,
                network_gain_max: c.network_gain_max,
                network_force_scale: c.network_force_scale,
                network_error_scale: c.network_error_scale,
                coordination_bound: c.coordination_bound,
            };
        }
        Self { axes }
    }
}
