//! The stage equations of the drives: the per-actuator constants flattened from the
//! [`DriveSet`] ([`StageConstants`]), the drivetrain forces F = k·(x − L) + d·(ẋ − L̇) and
//! the motor accelerations, with the smoothed Coulomb friction ([`smooth_sign`]).

use super::state::PlantState;
use parakin_runtime::{DriveModel, DriveSet};

/// The per-actuator constants of the stage equations, flattened from the [`DriveSet`] into
/// arrays (an ideal source: `driven` false, the rest unused).
#[derive(Debug, Clone, Copy)]
pub(super) struct StageConstants<const A: usize> {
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
    pub(super) fn new(drives: &DriveSet<A>, coulomb_velocity: f64) -> Self {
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
    pub(super) fn forces<const N: usize>(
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
    pub(super) fn motor_accelerations<const N: usize>(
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
pub(super) fn smooth_sign(x: f64) -> f64 {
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
