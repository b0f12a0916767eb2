//! Frequency responses of one drive's sampled loops, each as a product of factors whose
//! phases are continuous from low frequency (what [`super::margins`](fn@super::margins) unwraps).
//!
//! The loops are those of [`crate::control`], run every period T:
//!
//! * the zero-order hold and a computation delay of `delay` periods on every command,
//!   H(jω) = e^{−jωT(½ + delay)}·sinc(ωT/2) (the sampled loop's gain below the Nyquist
//!   frequency, aliasing neglected);
//! * the finite-difference velocity of the encoder, (1 − z⁻¹)/T;
//! * a PI integral of the controller, I_k = I_{k−1} + T·e_k: T/(1 − z⁻¹); the incremental
//!   PID of the force loop, [K_p·(1 − z⁻¹) + K_i·T + K_d·(1 − z⁻¹)²/T] / (1 − z⁻¹);
//!
//! with z = e^{jωT}. Loops (negative feedback, broken at the controller's output):
//!
//! * velocity: L_v = C_v(z)·F(z)·(1 − z⁻¹)/T·H·θ₁/τ, F the velocity feedback's low-pass
//!   α/(1 − (1 − α)·z⁻¹), α = 1 − e^{−ω_lp·T} (F = 1 without one);
//! * position: L_p = C_p(z)·T_v/(F(z)·(1 − z⁻¹)/T), T_v = L_v/(1 + L_v) (the closed
//!   velocity loop from the velocity command to the filtered measured velocity);
//! * a force drive's servo damping: L_d = K_d·(1 − z⁻¹)/T·H·θ₁/τ (load locked);
//! * its force loop: L_f = s_f·C_f(z)·(K + cs)·H·θ₁/τ/(1 + L_d) (load locked; unit gain at
//!   low frequency, so its crossover is ≈ K_i·s_f for a pure integral).

use super::complex::Complex;
use super::plant::{DrivePlant, Load};
use parakin_kernel::math;

/// The number of factors of every loop's response (unused ones are 1).
pub const FACTORS: usize = 8;

/// The sampling of the loops: the period and the computation delay.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sampling {
    /// T, s.
    pub period: f64,
    /// The computation delay, in periods (1: the command computed from a sample is
    /// applied one period later, as on a drive that computes during the period).
    pub delay: f64,
}

impl Sampling {
    /// z = e^{jωT}.
    fn z(&self, omega: f64) -> Complex {
        Complex::unit(omega * self.period)
    }

    /// The hold and the delay, e^{−jωT(½ + delay)}·sinc(ωT/2).
    pub fn hold(&self, omega: f64) -> Complex {
        let x = 0.5 * omega * self.period;
        let sinc = if x == 0.0 { 1.0 } else { math::sin(x) / x };
        Complex::unit(-omega * self.period * (0.5 + self.delay)).scale(sinc)
    }

    /// The finite-difference velocity, (1 − z⁻¹)/T.
    pub fn difference(&self, omega: f64) -> Complex {
        (Complex::ONE - Complex::ONE / self.z(omega)).scale(1.0 / self.period)
    }

    /// The first-order low-pass α/(1 − (1 − α)·z⁻¹), α = 1 − e^{−ω_lp·T} (1 for an
    /// infinite corner).
    pub fn low_pass(&self, corner: f64, omega: f64) -> Complex {
        if !corner.is_finite() {
            return Complex::ONE;
        }
        let alpha = 1.0 - math::exp(-corner * self.period);
        let back = Complex::ONE / self.z(omega);
        Complex::real(alpha) / (Complex::ONE - back.scale(1.0 - alpha))
    }

    /// The incremental PID as [numerator, 1/(1 − z⁻¹)].
    pub fn pid(&self, gains: [f64; 3], omega: f64) -> [Complex; 2] {
        let [kp, ki, kd] = gains;
        let t = self.period;
        let back = Complex::ONE - Complex::ONE / self.z(omega);
        let numerator = back.scale(kp) + Complex::real(ki * t) + (back * back).scale(kd / t);
        [numerator, Complex::ONE / back]
    }
}

/// A response: `FACTORS` factors, the first ones used.
pub type Factors = [Complex; FACTORS];

fn factors<const K: usize>(parts: [Complex; K]) -> Factors {
    let mut out = [Complex::ONE; FACTORS];
    for (o, p) in out.iter_mut().zip(parts) {
        *o = p;
    }
    out
}

fn product(f: &Factors) -> Complex {
    f.iter().fold(Complex::ONE, |acc, &x| acc * x)
}

/// The gains of one PI cascade, in motor units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CascadeGains {
    /// K_pp (1/s).
    pub position_kp: f64,
    /// K_ip (1/s²).
    pub position_ki: f64,
    /// K_pv (N·m·s/rad).
    pub velocity_kp: f64,
    /// K_iv (N·m/rad).
    pub velocity_ki: f64,
    /// ω_lp of the velocity feedback's low-pass (rad/s; ∞: none).
    pub velocity_filter: f64,
}

/// L_v at ω with the load `load`.
pub fn velocity_loop(
    plant: &DrivePlant,
    gains: &CascadeGains,
    load: Load,
    sampling: &Sampling,
    omega: f64,
) -> Factors {
    let s = Complex::new(0.0, omega);
    let [c_num, c_int] = sampling.pid([gains.velocity_kp, gains.velocity_ki, 0.0], omega);
    let [p1, p2, p3] = plant.motor_angle_per_torque(s, load);
    factors([
        c_num,
        c_int,
        sampling.difference(omega),
        sampling.low_pass(gains.velocity_filter, omega),
        sampling.hold(omega),
        p1,
        p2,
        p3,
    ])
}

/// L_p at ω (load free).
pub fn position_loop(
    plant: &DrivePlant,
    gains: &CascadeGains,
    sampling: &Sampling,
    omega: f64,
) -> Factors {
    let inner = product(&velocity_loop(plant, gains, Load::Free, sampling, omega));
    let closed = inner / (Complex::ONE + inner);
    let [c_num, c_int] = sampling.pid([gains.position_kp, gains.position_ki, 0.0], omega);
    factors([
        c_num,
        c_int,
        closed,
        Complex::ONE / sampling.difference(omega),
        Complex::ONE / sampling.low_pass(gains.velocity_filter, omega),
    ])
}

/// L_d at ω for the servo damping `damping` (load locked).
pub fn damping_loop(plant: &DrivePlant, damping: f64, sampling: &Sampling, omega: f64) -> Factors {
    let s = Complex::new(0.0, omega);
    let [p1, p2, p3] = plant.motor_angle_per_torque(s, Load::Locked);
    factors([
        Complex::real(damping),
        sampling.difference(omega),
        sampling.hold(omega),
        p1,
        p2,
        p3,
    ])
}

/// L_f at ω for the force PID `gains` scaled by `scale`, with the servo damping `damping`
/// closed (load locked).
pub fn force_loop(
    plant: &DrivePlant,
    gains: [f64; 3],
    scale: f64,
    damping: f64,
    sampling: &Sampling,
    omega: f64,
) -> Factors {
    let s = Complex::new(0.0, omega);
    let inner = product(&damping_loop(plant, damping, sampling, omega));
    let [c_num, c_int] = sampling.pid(gains.map(|g| g * scale), omega);
    let [p1, _, _] = plant.motor_angle_per_torque(s, Load::Locked);
    factors([
        c_num,
        c_int,
        plant.locked_force_per_angle(s),
        sampling.hold(omega),
        p1,
        Complex::ONE / (Complex::ONE + inner),
    ])
}
