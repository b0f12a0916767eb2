//! The linearised plant one drive's loops act on, on the motor shaft.
//!
//! A drive with rotor inertia J₁, viscous friction B₁, transmission r (output per motor
//! radian) and K_f = r/η drives the mechanism through its series drivetrain of joint-side
//! stiffness k and damping d. On the motor shaft the drivetrain is the torsional spring
//! K = K_f·k·r with damping c = K_f·d·r, and the mechanism's inertia seen along the
//! actuator, m = 1/(J_r·M⁻¹·J_rᵀ)_ii (kg or kg·m², at home), is the load inertia
//! J₂ = r·K_f·m. The two-mass model (Ellis, *Control System Design Guide*, ch. 16):
//!
//! ```text
//!     J₁·θ̈₁ + B₁·θ̇₁ + c·(θ̇₁ − θ̇₂) + K·(θ₁ − θ₂) = τ
//!     J₂·θ̈₂ + c·(θ̇₂ − θ̇₁) + K·(θ₂ − θ₁) = 0
//!     θ₁/τ = (J₂s² + cs + K) / (s·D(s)),   D(s) = (J₁s + B₁)(J₂s² + cs + K) + J₂s(cs + K)
//! ```
//!
//! with the drivetrain mode ω₀ = √(K·(1/J₁ + 1/J₂)) and, with the load held still by the
//! other drives (the locked load), θ₁/τ = 1/(J₁s² + (B₁ + c)s + K), ω₀,locked = √(K/J₁).
//! The true load lies between the free and the locked one, so the loops are checked on
//! both. An actuator without a drive (an ideal force source) is the rigid load itself:
//! θ/τ = 1/(m·s²), in joint units.

use super::complex::Complex;
use parakin_kernel::math;

/// The plant of one actuator's loops, in motor units (joint units for an ideal source).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DrivePlant {
    /// J₁, the rotor inertia (kg·m²); for an ideal source the load inertia m.
    pub rotor_inertia: f64,
    /// B₁, viscous friction on the motor shaft (N·m·s/rad).
    pub viscous: f64,
    /// J₂ = r·K_f·m, the mechanism's inertia reflected onto the motor (kg·m²; 0 for an
    /// ideal source, whose load is [`DrivePlant::rotor_inertia`]).
    pub load_inertia: f64,
    /// K = K_f·k·r, the drivetrain's stiffness on the motor shaft (N·m/rad; ∞ for an ideal
    /// source).
    pub stiffness: f64,
    /// c = K_f·d·r, the drivetrain's damping on the motor shaft (N·m·s/rad).
    pub damping: f64,
}

/// Which load the response is taken with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Load {
    /// The mechanism moves with the drive (inertia J₂).
    Free,
    /// The mechanism is held still by the other drives.
    Locked,
}

impl DrivePlant {
    /// Whether the actuator has a drivetrain (else an ideal source on a rigid load).
    pub fn driven(&self) -> bool {
        self.stiffness.is_finite()
    }

    /// J₁ + J₂: the inertia the velocity loop accelerates below the drivetrain mode.
    pub fn total_inertia(&self) -> f64 {
        self.rotor_inertia + self.load_inertia
    }

    /// ω₀ = √(K·(1/J₁ + 1/J₂)), the two-mass drivetrain mode (rad/s; ∞ for an ideal source
    /// or a massless load).
    pub fn drivetrain_mode(&self) -> f64 {
        if !self.driven() {
            return f64::INFINITY;
        }
        math::sqrt(self.stiffness * (1.0 / self.rotor_inertia + 1.0 / self.load_inertia))
    }

    /// ω₀,locked = √(K/J₁), the mode with the load held still (rad/s).
    pub fn locked_mode(&self) -> f64 {
        math::sqrt(self.stiffness / self.rotor_inertia)
    }

    /// θ₁/τ at s with the load `load`, as a product of factors whose phases are continuous
    /// from low frequency (the poles at s = 0 are factors of their own): see the module's
    /// equations.
    pub fn motor_angle_per_torque(&self, s: Complex, load: Load) -> [Complex; 3] {
        let (j1, b1, j2, k, c) = (
            self.rotor_inertia,
            self.viscous,
            self.load_inertia,
            self.stiffness,
            self.damping,
        );
        if !self.driven() {
            // 1/(s·(J₁s + B₁)).
            return [
                Complex::ONE / s,
                Complex::ONE / s.polynomial(&[b1, j1]),
                Complex::ONE,
            ];
        }
        match load {
            Load::Locked => [
                Complex::ONE / s.polynomial(&[k, b1 + c, j1]),
                Complex::ONE,
                Complex::ONE,
            ],
            Load::Free => {
                let spring = s.polynomial(&[k, c, j2]);
                let d = s.polynomial(&[b1, j1]) * spring + s.scale(j2) * s.polynomial(&[k, c]);
                [spring, Complex::ONE / s, Complex::ONE / d]
            }
        }
    }

    /// F/θ₁ on the joint side with the load locked: F = (k + d·s)·r·θ₁ = (K + c·s)·θ₁/K_f,
    /// times K_f (the force loop commands torque K_f·u for a force u): (K + c·s).
    pub fn locked_force_per_angle(&self, s: Complex) -> Complex {
        s.polynomial(&[self.stiffness, self.damping])
    }
}
