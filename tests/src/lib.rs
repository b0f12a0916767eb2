//! Shared helpers of parakin's cross-crate property tests (the tests themselves live in
//! `tests/`): a seeded deterministic random number generator, a sampler of states inside the
//! spec's ranges, the reference robot's compiled kernels with nalgebra types, finite
//! differences, and an independent numeric Lagrangian ([`lagrangian`]).
//!
//! Everything here is deterministic: the same seed gives the same samples on every platform
//! (splitmix64 and IEEE arithmetic only).

pub mod lagrangian;

/// Runs `visitor(k)` on the k-th mechanism compiled into parakin-generated — every spec of
/// `model/specs/`, through its registry — and returns each module name with the output.
pub fn for_every_spec<V: parakin_kernel::MechanismVisitor>(
    visitor: impl Fn(usize) -> V,
) -> Vec<(&'static str, V::Output)> {
    parakin_generated::MECHANISMS
        .iter()
        .enumerate()
        .map(|(k, &name)| {
            // Invariant: every name of MECHANISMS is registered.
            let output = parakin_generated::visit_mechanism(name, visitor(k))
                .unwrap_or_else(|| panic!("`{name}` is in MECHANISMS but not registered"));
            (name, output)
        })
        .collect()
}

/// The kernels of the specs that are not reference mechanisms (`oracle_general`,
/// `embed_robot`), compiled by this crate's build script through the build API.
pub mod test_mechanisms {
    include!(concat!(env!("OUT_DIR"), "/test_mechanisms.rs"));
}

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};
use parakin_generated::Mechanism;
pub use parakin_generated::three_platform::{self, ThreePlatform as Robot};

/// Number of generalised coordinates, q = (β, φ, s, ψ, θ).
pub const N: usize = three_platform::DOF;
/// Number of actuators.
pub const A: usize = three_platform::ACTUATORS;
/// Number of inertial parameters π.
pub const P: usize = three_platform::PARAMETERS;

/// A vector of N generalised coordinates (or their rates).
pub type Q = SVector<f64, N>;
/// A vector of A actuator quantities.
pub type L = SVector<f64, A>;
/// An N×N matrix.
pub type Mn = SMatrix<f64, N, N>;
/// The actuator Jacobian, A×N.
pub type Jr = SMatrix<f64, A, N>;
/// The inertial parameter vector π.
pub type Params = SVector<f64, P>;

/// splitmix64 (Steele, Lea, Flood 2014): a tiny, fast, well-mixed 64-bit generator. Not
/// cryptographic; deterministic for a given seed.
#[derive(Debug, Clone)]
pub struct Rng(u64);

impl Rng {
    /// A generator seeded with `seed`.
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1) with 53 random bits.
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    /// A random configuration inside the spec's `RANGES` (β, φ, ψ ±0.2 rad, θ ±0.3 rad,
    /// s ∈ [0.26, 0.34] m).
    pub fn q(&mut self) -> Q {
        Q::from_fn(|i, _| {
            let [lo, hi] = three_platform::RANGES[i];
            self.uniform(lo, hi)
        })
    }

    /// A random velocity, every component in ±`max` (rad/s or m/s).
    pub fn qd(&mut self, max: f64) -> Q {
        Q::from_fn(|_, _| self.uniform(-max, max))
    }

    /// A random configuration near home: every component within ±`radius` of `HOME`.
    pub fn q_near_home(&mut self, radius: f64) -> Q {
        Q::from_fn(|i, _| three_platform::HOME[i] + self.uniform(-radius, radius))
    }
}

/// Default bound on sampled velocities, rad/s or m/s.
pub const QD_MAX: f64 = 0.5;
/// Default bound on sampled accelerations, rad/s² or m/s².
pub const QDD_MAX: f64 = 1.0;

fn arr(v: &Q) -> [f64; N] {
    (*v).into()
}

fn params_arr(p: &Params) -> [f64; P] {
    (*p).into()
}

/// The spec's nominal π.
pub fn nominal() -> Params {
    Params::from(<Robot as Mechanism<N, A, P>>::NOMINAL_PARAMETERS)
}

/// The home configuration q0.
pub fn home() -> Q {
    Q::from(<Robot as Mechanism<N, A, P>>::HOME)
}

/// The compiled kernels of the reference robot with nalgebra types.
pub mod kernels {
    use super::*;

    /// L(q).
    pub fn coordinates(q: &Q) -> L {
        let mut out = [0.0; A];
        Robot::actuator_coordinates(&arr(q), &mut out);
        L::from(out)
    }

    /// J_r(q).
    pub fn jacobian(q: &Q) -> Jr {
        let mut out = [[0.0; N]; A];
        Robot::actuator_jacobian(&arr(q), &mut out);
        Jr::from_fn(|i, j| out[i][j])
    }

    /// J̇_r·q̇.
    pub fn jacobian_rate(q: &Q, qd: &Q) -> L {
        let mut out = [0.0; A];
        Robot::actuator_jacobian_rate_times_qd(&arr(q), &arr(qd), &mut out);
        L::from(out)
    }

    /// M(q, π).
    pub fn mass(q: &Q, p: &Params) -> Mn {
        let mut out = [[0.0; N]; N];
        Robot::mass_matrix(&arr(q), &params_arr(p), &mut out);
        Mn::from_fn(|i, j| out[i][j])
    }

    /// c(q, q̇, π) = C·q̇.
    pub fn coriolis(q: &Q, qd: &Q, p: &Params) -> Q {
        let mut out = [0.0; N];
        Robot::coriolis_forces(&arr(q), &arr(qd), &params_arr(p), &mut out);
        Q::from(out)
    }

    /// G(q, π).
    pub fn gravity(q: &Q, p: &Params) -> Q {
        let mut out = [0.0; N];
        Robot::gravity_forces(&arr(q), &params_arr(p), &mut out);
        Q::from(out)
    }

    /// τ = M·q̈ + c + G.
    pub fn inverse_dynamics(q: &Q, qd: &Q, qdd: &Q, p: &Params) -> Q {
        let mut out = [0.0; N];
        Robot::inverse_dynamics(&arr(q), &arr(qd), &arr(qdd), &params_arr(p), &mut out);
        Q::from(out)
    }

    /// V(q, π).
    pub fn potential(q: &Q, p: &Params) -> f64 {
        Robot::potential_energy(&arr(q), &params_arr(p))
    }

    /// T(q, q̇, π).
    pub fn kinetic(q: &Q, qd: &Q, p: &Params) -> f64 {
        Robot::kinetic_energy(&arr(q), &arr(qd), &params_arr(p))
    }

    /// Pose (R, origin) of body `body`.
    pub fn pose(q: &Q, body: usize) -> (Matrix3<f64>, Vector3<f64>) {
        let (r, p) = Robot::body_pose(&arr(q), body).expect("body index in range");
        (Matrix3::from_fn(|i, j| r[i][j]), Vector3::from(p))
    }

    /// Body Jacobian at the origin (6×N: linear rows, then angular rows).
    pub fn body_jacobian(q: &Q, body: usize) -> SMatrix<f64, 6, N> {
        let j = Robot::body_jacobian(&arr(q), body).expect("body index in range");
        SMatrix::<f64, 6, N>::from_fn(|i, k| j[i][k])
    }

    /// Limb ends (`from`, `to`) and unit axis.
    pub fn limb(q: &Q, limb: usize) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        let (ends, axis) = Robot::limb_pose(&arr(q), limb).expect("limb index in range");
        (
            Vector3::from(ends[0]),
            Vector3::from(ends[1]),
            Vector3::from(axis),
        )
    }
}

/// Index of the body called `name` in `BODY_NAMES`.
pub fn body(name: &str) -> usize {
    <Robot as Mechanism<N, A, P>>::BODY_NAMES
        .iter()
        .position(|b| *b == name)
        .unwrap_or_else(|| panic!("no body `{name}`"))
}

/// Index of the limb called `name` in `LIMB_NAMES`.
pub fn limb(name: &str) -> usize {
    <Robot as Mechanism<N, A, P>>::LIMB_NAMES
        .iter()
        .position(|l| *l == name)
        .unwrap_or_else(|| panic!("no limb `{name}`"))
}

/// Unit vector e_k of the coordinates.
pub fn unit(k: usize) -> Q {
    Q::from_fn(|i, _| if i == k { 1.0 } else { 0.0 })
}

/// Central difference (f(h) − f(−h))/(2h) of a matrix-valued function of one variable:
/// truncation error h²/6·f‴, rounding ≈ ε·|f|/h.
pub fn central<const R: usize, const C: usize>(
    f: impl Fn(f64) -> SMatrix<f64, R, C>,
    h: f64,
) -> SMatrix<f64, R, C> {
    (f(h) - f(-h)) / (2.0 * h)
}

/// Five-point first derivative (f(−2h) − 8f(−h) + 8f(h) − f(2h))/(12h): truncation error
/// h⁴/30·f⁽⁵⁾, rounding ≈ 1.5·ε·|f|/h.
pub fn five_point<const R: usize, const C: usize>(
    f: impl Fn(f64) -> SMatrix<f64, R, C>,
    h: f64,
) -> SMatrix<f64, R, C> {
    (f(-2.0 * h) - f(2.0 * h) + (f(h) - f(-h)) * 8.0) / (12.0 * h)
}

/// Five-point second derivative (−f(2h) + 16f(h) − 30f(0) + 16f(−h) − f(−2h))/(12h²):
/// truncation error h⁴/90·f⁽⁶⁾, rounding ≈ 5·ε·|f|/h².
pub fn five_point_second<const R: usize, const C: usize>(
    f: impl Fn(f64) -> SMatrix<f64, R, C>,
    h: f64,
) -> SMatrix<f64, R, C> {
    ((f(h) + f(-h)) * 16.0 - f(2.0 * h) - f(-2.0 * h) - f(0.0) * 30.0) / (12.0 * h * h)
}

/// The vector of a skew-symmetric matrix (its antisymmetric part, to be exact):
/// `vee([ω]×) = ω`.
pub fn vee(s: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(
        0.5 * (s[(2, 1)] - s[(1, 2)]),
        0.5 * (s[(0, 2)] - s[(2, 0)]),
        0.5 * (s[(1, 0)] - s[(0, 1)]),
    )
}

/// max over entries of |a − b| / max(floor, |b|): the element-wise relative error with an
/// absolute floor (an error of `tol` passes where |a − b| ≤ tol·max(floor, |b|)).
pub fn elementwise_error<const R: usize, const C: usize>(
    a: &SMatrix<f64, R, C>,
    b: &SMatrix<f64, R, C>,
    floor: f64,
) -> f64 {
    a.iter()
        .zip(b.iter())
        .map(|(x, y)| (x - y).abs() / floor.max(y.abs()))
        .fold(0.0, f64::max)
}

/// ‖a − b‖∞ / max(floor, ‖b‖∞): the error relative to the size of the whole vector or
/// matrix, with an absolute floor.
pub fn norm_error<const R: usize, const C: usize>(
    a: &SMatrix<f64, R, C>,
    b: &SMatrix<f64, R, C>,
    floor: f64,
) -> f64 {
    (a - b).amax() / floor.max(b.amax())
}
