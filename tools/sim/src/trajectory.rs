//! Reference trajectories: q(t), q̇(t), q̈(t) sampled at any time.
//!
//! [`SwingTrajectory`] is the paper's experiment (Sections 3.3 and 6, fixed in
//! `reference-mechanism.md`): the middle platform swings sideways along Y_D at constant
//! height with both platforms horizontal and lower platform I still.
//!
//! [`DescribedTrajectory`] is a trajectory description of `parakin_model::trajectory` (a
//! TOML file, or the default trajectory of any spec) at the compile-time size of a generated
//! mechanism; interpreted specs sample the description itself
//! (`TrajectoryDescription::sample`, run-time sized).

use core::f64::consts::PI;

pub use parakin_runtime::State;

#[cfg(feature = "host")]
use parakin_model::trajectory::TrajectoryDescription;

/// A trajectory in the N generalised coordinates, defined at every time.
pub trait Trajectory<const N: usize> {
    /// The state at time `t` (s).
    fn sample(&self, t: f64) -> State<N>;
}

/// The reference robot's swing: the middle platform's origin moves along
/// y(t) = A·sin(2πt/T) at constant height z₁ (x = 0), with both platforms horizontal.
///
/// In the reference robot's coordinates q = (β, φ, s, ψ, θ) (O_B = s·Ry(β)·Rx(φ)·e_z,
/// R_B = Ry(β)·Rx(φ + ψ), R_A = R_B·Ry(θ)) that is, with α = atan2(y, z₁) the lean of the
/// UPR limb and r = √(y² + z₁²) its length,
///
/// ```text
///     q = (0, −α, r, α, 0).
/// ```
///
/// The derivatives are exact (ω = 2π/T, z₁ constant):
///
/// ```text
///     y  = A·sin(ωt)          ẏ = A·ω·cos(ωt)          ÿ = −ω²·y
///     α̇  = z₁·ẏ / r²
///     α̈  = z₁·(ÿ·r² − 2·y·ẏ²) / r⁴
///     ṙ  = y·ẏ / r
///     r̈  = (ẏ² + y·ÿ − ṙ²) / r  = z₁²·ẏ² / r³ + y·ÿ / r
/// ```
///
/// so q̇ = (0, −α̇, ṙ, α̇, 0) and q̈ = (0, −α̈, r̈, α̈, 0). `height` must be positive (the
/// platform above the base): then α ∈ (−π/2, π/2) and q is smooth (a negative height would
/// put atan2's branch cut at y = 0). At t = 0: y = 0, q = (0, 0, z₁, 0, 0) — the reference
/// robot's home for the default z₁ = 0.300 m — and q̈ = (0, 0, ẏ²/z₁, 0, 0), the limb's
/// centripetal stretch. The trajectory is defined for every t (the
/// experiment starts at t = −1 s) and is periodic with period T.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SwingTrajectory {
    /// Amplitude A of the sideways motion y(t), in m (default 0.050).
    pub amplitude: f64,
    /// Period T of one cycle, in s (default 16).
    pub period: f64,
    /// Constant height z₁ of the middle platform's origin above lower platform II, in m
    /// (default 0.300).
    pub height: f64,
}

impl SwingTrajectory {
    /// The number of coordinates of the reference robot that this trajectory moves.
    pub const DOF: usize = 5;

    /// The platform's sideways position y(t) (m) and its first two derivatives.
    pub fn lateral(&self, t: f64) -> (f64, f64, f64) {
        let omega = 2.0 * PI / self.period;
        let (sin, cos) = (omega * t).sin_cos();
        let y = self.amplitude * sin;
        (y, self.amplitude * omega * cos, -omega * omega * y)
    }
}

impl Default for SwingTrajectory {
    fn default() -> Self {
        Self {
            amplitude: 0.050,
            period: 16.0,
            height: 0.300,
        }
    }
}

impl Trajectory<5> for SwingTrajectory {
    fn sample(&self, t: f64) -> State<5> {
        let (y, yd, ydd) = self.lateral(t);
        let z1 = self.height;
        let r2 = y * y + z1 * z1;
        let r = r2.sqrt();
        let alpha = y.atan2(z1);
        let alpha_d = z1 * yd / r2;
        let alpha_dd = z1 * (ydd * r2 - 2.0 * y * yd * yd) / (r2 * r2);
        let r_d = y * yd / r;
        let r_dd = (yd * yd + y * ydd - r_d * r_d) / r;
        State {
            q: [0.0, -alpha, r, alpha, 0.0],
            qd: [0.0, -alpha_d, r_d, alpha_d, 0.0],
            qdd: [0.0, -alpha_dd, r_dd, alpha_dd, 0.0],
        }
    }
}

/// A trajectory description for a mechanism of `N` coordinates: the description's exact
/// q, q̇, q̈ as a [`State<N>`].
#[cfg(feature = "host")]
#[derive(Debug, Clone, PartialEq)]
pub struct DescribedTrajectory<const N: usize> {
    description: TrajectoryDescription,
}

/// A description whose number of coordinates is not the mechanism's.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DofMismatch {
    /// The coordinates of the description.
    pub described: usize,
    /// The coordinates of the mechanism.
    pub expected: usize,
}

impl core::fmt::Display for DofMismatch {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(
            f,
            "the trajectory moves {} coordinates, the mechanism has {}",
            self.described, self.expected
        )
    }
}

impl std::error::Error for DofMismatch {}

#[cfg(feature = "host")]
impl<const N: usize> DescribedTrajectory<N> {
    /// The description, when it has `N` coordinates.
    pub fn new(description: TrajectoryDescription) -> Result<Self, DofMismatch> {
        if description.dof() == N {
            Ok(Self { description })
        } else {
            Err(DofMismatch {
                described: description.dof(),
                expected: N,
            })
        }
    }

    /// The description.
    pub fn description(&self) -> &TrajectoryDescription {
        &self.description
    }
}

#[cfg(feature = "host")]
impl<const N: usize> Trajectory<N> for DescribedTrajectory<N> {
    fn sample(&self, t: f64) -> State<N> {
        let mut state = State {
            q: [0.0; N],
            qd: [0.0; N],
            qdd: [0.0; N],
        };
        let slots = state.q.iter_mut().zip(&mut state.qd).zip(&mut state.qdd);
        for (((q, qd), qdd), motion) in slots.zip(self.description.motions()) {
            let p = motion.at(t);
            (*q, *qd, *qdd) = (p.q, p.qd, p.qdd);
        }
        state
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Times across the cycle, off the symmetric points, and outside [0, T].
    const TIMES: [f64; 9] = [-1.0, 0.0, 0.7, 2.3, 4.0, 7.9, 11.1, 13.5, 16.0];

    fn trajectories() -> [SwingTrajectory; 3] {
        [
            SwingTrajectory::default(),
            // A large swing, where the nonlinearity of atan2 and √ matters.
            SwingTrajectory {
                amplitude: 0.25,
                period: 3.0,
                height: 0.2,
            },
            SwingTrajectory {
                amplitude: 0.1,
                period: 5.0,
                height: 0.35,
            },
        ]
    }

    fn assert_close(a: &[f64; 5], b: &[f64; 5], tolerance: f64, what: &str, t: f64) {
        for i in 0..5 {
            assert!(
                (a[i] - b[i]).abs() <= tolerance,
                "{what}[{i}] at t = {t}: {} vs {} (tolerance {tolerance:e})",
                a[i],
                b[i]
            );
        }
    }

    #[test]
    fn velocity_is_the_derivative_of_position() {
        // Central difference, step 1e-5 s: truncation h²/6·q⃛ and rounding ε·|q|/h are both
        // far below 1e-8 for these trajectories (q⃛ ≲ 50 for the fast one).
        let h = 1e-5;
        for traj in trajectories() {
            for t in TIMES {
                let (plus, minus) = (traj.sample(t + h), traj.sample(t - h));
                let numeric: [f64; 5] =
                    core::array::from_fn(|i| (plus.q[i] - minus.q[i]) / (2.0 * h));
                assert_close(&traj.sample(t).qd, &numeric, 1e-8, "q̇", t);
            }
        }
    }

    #[test]
    fn acceleration_is_the_derivative_of_velocity_and_the_second_of_position() {
        for traj in trajectories() {
            for t in TIMES {
                let exact = traj.sample(t).qdd;
                // From q̇: step 1e-5 s, as above.
                let h = 1e-5;
                let (plus, minus) = (traj.sample(t + h), traj.sample(t - h));
                let from_qd: [f64; 5] =
                    core::array::from_fn(|i| (plus.qd[i] - minus.qd[i]) / (2.0 * h));
                assert_close(&exact, &from_qd, 1e-7, "q̈ (from q̇)", t);
                // From q: step 1e-3 s; truncation h²/12·q⁗ ≲ 1e-6·50, rounding ε·|q|/h² ≈ 1e-10.
                let h = 1e-3;
                let (plus, here, minus) = (traj.sample(t + h), traj.sample(t), traj.sample(t - h));
                let from_q: [f64; 5] =
                    core::array::from_fn(|i| (plus.q[i] - 2.0 * here.q[i] + minus.q[i]) / (h * h));
                assert_close(&exact, &from_q, 5e-5, "q̈ (from q)", t);
            }
        }
    }

    #[test]
    fn the_default_swing_matches_the_documented_experiment() {
        let traj = SwingTrajectory::default();
        assert_eq!(
            (traj.amplitude, traj.period, traj.height),
            (0.050, 16.0, 0.300)
        );
        // Starts at the reference robot's home, where ÿ = 0 and only the limb's centripetal
        // stretch r̈ = ẏ²/z1 remains.
        let start = traj.sample(0.0);
        assert_eq!(start.q, [0.0, 0.0, 0.3, 0.0, 0.0]);
        let yd = 0.05 * 2.0 * PI / 16.0;
        assert_close(
            &start.qd,
            &[0.0, -yd / 0.3, 0.0, yd / 0.3, 0.0],
            1e-15,
            "q̇",
            0.0,
        );
        assert_close(
            &start.qdd,
            &[0.0, 0.0, yd * yd / 0.3, 0.0, 0.0],
            1e-15,
            "q̈",
            0.0,
        );
        // q(t) = (0, −atan2(y, z1), √(y² + z1²), atan2(y, z1), 0) at the peak, t = T/4.
        let peak = traj.sample(4.0);
        let (y, z1) = (0.05, 0.3);
        let expected = [
            0.0,
            -f64::atan2(y, z1),
            f64::hypot(y, z1),
            f64::atan2(y, z1),
            0.0,
        ];
        assert_close(&peak.q, &expected, 1e-15, "q", 4.0);
        assert_close(&peak.qd, &[0.0; 5], 1e-15, "q̇", 4.0);
        // The middle platform's origin s·Rx(φ)·e_z = (0, y, z1), and it stays horizontal.
        for t in TIMES {
            let s = traj.sample(t);
            let (phi, len) = (s.q[1], s.q[2]);
            let (y, _, _) = traj.lateral(t);
            assert!((-len * phi.sin() - y).abs() < 1e-15, "y at t = {t}");
            assert!((len * phi.cos() - 0.3).abs() < 1e-15, "z at t = {t}");
            assert_eq!(s.q[1] + s.q[3], 0.0, "φ + ψ at t = {t}");
        }
    }

    #[test]
    fn a_described_trajectory_samples_its_description() {
        let reference = parakin_model::reference();
        let description = TrajectoryDescription::default_for(&reference);
        let fixed = DescribedTrajectory::<5>::new(description.clone()).expect("5 coordinates");
        for t in TIMES {
            let (a, b) = (fixed.sample(t), description.sample(t));
            assert_eq!(
                (&a.q[..], &a.qd[..], &a.qdd[..]),
                (&b.q[..], &b.qd[..], &b.qdd[..])
            );
        }
        assert_eq!(
            DescribedTrajectory::<3>::new(description).err(),
            Some(DofMismatch {
                described: 5,
                expected: 3
            })
        );
    }

    #[test]
    fn the_swing_is_periodic() {
        let traj = SwingTrajectory::default();
        for t in TIMES {
            let (a, b) = (traj.sample(t), traj.sample(t + traj.period));
            assert_close(&a.q, &b.q, 1e-14, "q", t);
            assert_close(&a.qd, &b.qd, 1e-14, "q̇", t);
            assert_close(&a.qdd, &b.qdd, 1e-14, "q̈", t);
        }
    }
}
