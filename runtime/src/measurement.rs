//! What a controller reads from the machine each period.

/// What the sensors report at one sampling instant, per actuator in actuator numbering.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurement<const A: usize> {
    /// Time of the sample, s.
    pub time: f64,
    /// Encoder drive positions x (m or rad), joint side: the drive position x = r·θm + x₀,
    /// which differs from the actuator coordinate L(q) by the drivetrain's deflection F/k.
    pub position: [f64; A],
    /// Encoder-derived drive velocities (m/s or rad/s), joint side.
    pub velocity: [f64; A],
    /// Force sensor (`Role::Force`) or motor-current estimate τm/K_f (`Role::Position`),
    /// N or N·m.
    pub force: [f64; A],
}
