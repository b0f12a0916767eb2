//! The kinematic and dynamic properties of every mechanism in `model/specs/`, through the
//! generated registry: one [`MechanismVisitor`] runs every check generically over
//! `visit::<M, N, A, P, R>()`, and each test calls it for each name in
//! [`parakin_generated::MECHANISMS`]. The spec is the only place where mechanisms differ:
//! q is sampled in each spec's `RANGES`, q̇ within ±[`QD_MAX`].
//!
//! Tolerances are those of the reference robot's tests (kinematics.rs, dynamics.rs), each
//! relative to max(1, the compared quantity's own size) so that they scale with the
//! mechanism's forces and energies; the steps are those measured best there.

use nalgebra::{Cholesky, SMatrix, SVector};
use parakin_generated::{MECHANISMS, Mechanism};
use parakin_kernel::MechanismVisitor;
use parakin_tests::{QD_MAX, Rng, central, elementwise_error, five_point, norm_error};

const SAMPLES: usize = 100;

fn lengths<M: Mechanism<N, A, P>, const N: usize, const A: usize, const P: usize>(
    q: &SVector<f64, N>,
) -> SVector<f64, A> {
    let mut out = [0.0; A];
    M::actuator_coordinates(&(*q).into(), &mut out);
    SVector::from(out)
}

fn jacobian<M: Mechanism<N, A, P>, const N: usize, const A: usize, const P: usize>(
    q: &SVector<f64, N>,
) -> SMatrix<f64, A, N> {
    let mut out = [[0.0; N]; A];
    M::actuator_jacobian(&(*q).into(), &mut out);
    SMatrix::from_fn(|i, j| out[i][j])
}

fn mass<M: Mechanism<N, A, P>, const N: usize, const A: usize, const P: usize>(
    q: &SVector<f64, N>,
) -> SMatrix<f64, N, N> {
    let mut out = [[0.0; N]; N];
    M::mass_matrix(&(*q).into(), &M::NOMINAL_PARAMETERS, &mut out);
    SMatrix::from_fn(|i, j| out[i][j])
}

fn coriolis<M: Mechanism<N, A, P>, const N: usize, const A: usize, const P: usize>(
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
) -> SVector<f64, N> {
    let mut out = [0.0; N];
    M::coriolis_forces(
        &(*q).into(),
        &(*qd).into(),
        &M::NOMINAL_PARAMETERS,
        &mut out,
    );
    SVector::from(out)
}

fn gravity<M: Mechanism<N, A, P>, const N: usize, const A: usize, const P: usize>(
    q: &SVector<f64, N>,
) -> SVector<f64, N> {
    let mut out = [0.0; N];
    M::gravity_forces(&(*q).into(), &M::NOMINAL_PARAMETERS, &mut out);
    SVector::from(out)
}

fn sample_q<M: Mechanism<N, A, P>, const N: usize, const A: usize, const P: usize>(
    rng: &mut Rng,
) -> SVector<f64, N> {
    SVector::from_fn(|i, _| {
        let [lo, hi] = M::RANGES[i];
        rng.uniform(lo, hi)
    })
}

fn sample_qd<const N: usize>(rng: &mut Rng, max: f64) -> SVector<f64, N> {
    SVector::from_fn(|_, _| rng.uniform(-max, max))
}

fn unit<const N: usize>(k: usize) -> SVector<f64, N> {
    SVector::from_fn(|i, _| if i == k { 1.0 } else { 0.0 })
}

/// Which property a visit checks; each returns the worst error it saw.
#[derive(Clone, Copy)]
enum Check {
    /// J_r against central differences of L: step 1e-6, ≤ 1e-7·max(1, |J_fd|) per entry.
    Jacobian,
    /// J̇_r·q̇ against (J(q + hq̇) − J(q − hq̇))/(2h)·q̇, h = 1e-6: ≤ 1e-7·max(1, ‖·‖∞).
    JacobianRate,
    /// M = Mᵀ to 1e-12·max(1, ‖M‖∞) and positive definite (Cholesky succeeds).
    MassSymmetricPd,
    /// |q̇ᵀ(Ṁ − 2C)q̇| ≤ 1e-9·max(1, |q̇ᵀṀq̇|), Ṁ by five points, h = 2e-4.
    Skew,
    /// c against the Christoffel symbols of M (five points, h = 2e-4): ≤ 1e-9·max(1, ‖c‖∞).
    Christoffel,
    /// G = ∇V (five points, h = 2e-4): ≤ 1e-10·max(1, ‖G‖∞).
    GravityGradient,
    /// A free run (RK4, 1e-4 s, ≤ 0.5 s, see [`free_run`]): |E(t) − E(0)| ≤ 1e-8·max(1,
    /// |T₀| + |V₀|); returns that ratio.
    Energy,
}

struct Visit(Check, u64);

impl MechanismVisitor for Visit {
    type Output = f64;

    fn visit<
        M: Mechanism<N, A, P>,
        const N: usize,
        const A: usize,
        const P: usize,
        const R: usize,
    >(
        self,
    ) -> f64 {
        let Visit(check, seed) = self;
        let mut rng = Rng::new(seed);
        let mut worst = 0.0f64;
        let d_mass = |q: &SVector<f64, N>, k: usize| {
            let ek = unit::<N>(k);
            five_point(|t| mass::<M, N, A, P>(&(q + ek * t)), 2e-4)
        };
        let runs = if matches!(check, Check::Energy) {
            2
        } else {
            SAMPLES
        };
        for _ in 0..runs {
            let q = sample_q::<M, N, A, P>(&mut rng);
            let qd = sample_qd::<N>(&mut rng, QD_MAX);
            let err = match check {
                Check::Jacobian => {
                    let mut fd = SMatrix::<f64, A, N>::zeros();
                    for k in 0..N {
                        let ek = unit::<N>(k);
                        fd.set_column(k, &central(|t| lengths::<M, N, A, P>(&(q + ek * t)), 1e-6));
                    }
                    let err = elementwise_error(&jacobian::<M, N, A, P>(&q), &fd, 1.0);
                    assert!(err <= 1e-7, "{}: J_r off by {err:e} at {q:?}", M::NAME);
                    err
                }
                Check::JacobianRate => {
                    let mut out = [0.0; A];
                    M::actuator_jacobian_rate_times_qd(&q.into(), &qd.into(), &mut out);
                    let rate = SVector::<f64, A>::from(out);
                    let fd = central(|t| jacobian::<M, N, A, P>(&(q + qd * t)), 1e-6) * qd;
                    let err = norm_error(&rate, &fd, 1.0);
                    assert!(err <= 1e-7, "{}: J̇·q̇ off by {err:e} at {q:?}", M::NAME);
                    err
                }
                Check::MassSymmetricPd => {
                    let m = mass::<M, N, A, P>(&q);
                    let err = (m - m.transpose()).amax() / m.amax().max(1.0);
                    assert!(err <= 1e-12, "{}: M asymmetric by {err:e}", M::NAME);
                    assert!(Cholesky::new(m).is_some(), "{}: M not PD at {q:?}", M::NAME);
                    err
                }
                Check::Skew => {
                    let mdot = five_point(|t| mass::<M, N, A, P>(&(q + qd * t)), 2e-4);
                    let quad = qd.dot(&(mdot * qd));
                    let residual = quad - 2.0 * qd.dot(&coriolis::<M, N, A, P>(&q, &qd));
                    let err = residual.abs() / quad.abs().max(1.0);
                    assert!(err <= 1e-9, "{}: q̇ᵀ(Ṁ − 2C)q̇ = {residual:e}", M::NAME);
                    err
                }
                Check::Christoffel => {
                    let d: Vec<SMatrix<f64, N, N>> = (0..N).map(|k| d_mass(&q, k)).collect();
                    let mut fd = SVector::<f64, N>::zeros();
                    for k in 0..N {
                        fd += d[k] * qd * qd[k];
                    }
                    for i in 0..N {
                        fd[i] -= 0.5 * qd.dot(&(d[i] * qd));
                    }
                    let err = norm_error(&coriolis::<M, N, A, P>(&q, &qd), &fd, 1.0);
                    assert!(err <= 1e-9, "{}: c off by {err:e} at {q:?}", M::NAME);
                    err
                }
                Check::GravityGradient => {
                    let fd = SVector::<f64, N>::from_fn(|k, _| {
                        let ek = unit::<N>(k);
                        five_point(
                            |t| {
                                let x = q + ek * t;
                                SMatrix::<f64, 1, 1>::new(M::potential_energy(
                                    &x.into(),
                                    &M::NOMINAL_PARAMETERS,
                                ))
                            },
                            2e-4,
                        )[0]
                    });
                    let err = norm_error(&gravity::<M, N, A, P>(&q), &fd, 1.0);
                    assert!(err <= 1e-10, "{}: G off by {err:e} at {q:?}", M::NAME);
                    err
                }
                Check::Energy => free_run::<M, N, A, P>(q, qd),
            };
            worst = worst.max(err);
        }
        worst
    }
}

/// The energy drift of a free run relative to |T₀| + |V₀|, asserted ≤ 1e-8.
fn free_run<M: Mechanism<N, A, P>, const N: usize, const A: usize, const P: usize>(
    mut q: SVector<f64, N>,
    mut qd: SVector<f64, N>,
) -> f64 {
    let p = M::NOMINAL_PARAMETERS;
    let acc = |q: &SVector<f64, N>, qd: &SVector<f64, N>| {
        let rhs = -(coriolis::<M, N, A, P>(q, qd) + gravity::<M, N, A, P>(q));
        Cholesky::new(mass::<M, N, A, P>(q))
            .expect("M is positive definite")
            .solve(&rhs)
    };
    let energy = |q: &SVector<f64, N>, qd: &SVector<f64, N>| {
        let (t, v) = (
            M::kinetic_energy(&(*q).into(), &(*qd).into(), &p),
            M::potential_energy(&(*q).into(), &p),
        );
        (t + v, t.abs() + v.abs())
    };
    let (e0, scale) = energy(&q, &qd);
    let dt = 1e-4;
    let mut drift = 0.0f64;
    // The limb links' model is singular at L = 0 (their axis n = d/L), and a free tree falls
    // through its limbs' anchors (the planar 3-RPR's platform reaches its lowest anchor
    // within 0.4 s): the run stops once a limb is shorter than a quarter of its shortest
    // length at the start, and must have run at least 0.1 s.
    let shortest_limb = |q: &SVector<f64, N>| {
        (0..M::LIMB_NAMES.len())
            .map(|l| {
                let ([a, b], _) = M::limb_pose(&(*q).into(), l).expect("limb index in range");
                (0..3).map(|i| (b[i] - a[i]).powi(2)).sum::<f64>().sqrt()
            })
            .fold(f64::INFINITY, f64::min)
    };
    let floor = 0.25 * shortest_limb(&q);
    // A dyad's θ(q) is singular at its fold and undefined beyond its reach: the run also
    // stops once a dyad's reach margin falls below a quarter of its smallest at the start.
    let smallest_margin = |q: &SVector<f64, N>| {
        (0..M::DYAD_NAMES.len())
            .map(|d| {
                M::dyad_pose(&(*q).into(), d)
                    .expect("dyad index in range")
                    .1
            })
            .fold(f64::INFINITY, f64::min)
    };
    let margin_floor = 0.25 * smallest_margin(&q);
    let mut steps = 0;
    for _ in 0..5000 {
        if shortest_limb(&q) < floor || smallest_margin(&q) < margin_floor {
            break;
        }
        steps += 1;
        let a1 = acc(&q, &qd);
        let (q2, v2) = (q + qd * (dt / 2.0), qd + a1 * (dt / 2.0));
        let a2 = acc(&q2, &v2);
        let (q3, v3) = (q + v2 * (dt / 2.0), qd + a2 * (dt / 2.0));
        let a3 = acc(&q3, &v3);
        let (q4, v4) = (q + v3 * dt, qd + a3 * dt);
        let a4 = acc(&q4, &v4);
        q += (qd + v2 * 2.0 + v3 * 2.0 + v4) * (dt / 6.0);
        qd += (a1 + a2 * 2.0 + a3 * 2.0 + a4) * (dt / 6.0);
        drift = drift.max((energy(&q, &qd).0 - e0).abs());
    }
    assert!(
        steps >= 1000,
        "{}: a limb collapsed or a dyad folded after {steps} steps",
        M::NAME
    );
    let rel = drift / scale.max(1.0);
    assert!(
        rel <= 1e-8,
        "{}: energy drifts by {drift:e} J (E₀ = {e0})",
        M::NAME
    );
    rel
}

fn every_mechanism(check: Check, seed: u64) {
    assert!(
        MECHANISMS.len() >= 4,
        "model/specs/ compiled to {MECHANISMS:?}"
    );
    for (name, worst) in parakin_tests::for_every_spec(|_| Visit(check, seed)) {
        eprintln!("{name}: worst {worst:e}");
    }
}

#[test]
fn actuator_jacobian_matches_central_differences() {
    every_mechanism(Check::Jacobian, 0x6001);
}

#[test]
fn jacobian_rate_matches_central_differences() {
    every_mechanism(Check::JacobianRate, 0x6002);
}

#[test]
fn mass_matrix_is_symmetric_positive_definite() {
    every_mechanism(Check::MassSymmetricPd, 0x6003);
}

#[test]
fn mdot_minus_2c_is_skew() {
    every_mechanism(Check::Skew, 0x6004);
}

#[test]
fn coriolis_matches_christoffel_symbols() {
    every_mechanism(Check::Christoffel, 0x6005);
}

#[test]
fn gravity_is_the_gradient_of_the_potential() {
    every_mechanism(Check::GravityGradient, 0x6006);
}

#[test]
fn free_simulation_conserves_energy() {
    every_mechanism(Check::Energy, 0x6007);
}

/// Every mechanism validation admits fits the embeddable path: the distribution and the
/// coordination solve in scratch of at most `MAX_DIM` rows, and validation caps the
/// actuators (and so the coordinates) there. Raising one limit without the other fails to
/// compile.
const _: () = assert!(
    parakin_model::MAX_ACTUATORS <= parakin_runtime::distribution::linalg::MAX_DIM
        && parakin_model::MAX_COORDINATES <= parakin_model::MAX_ACTUATORS
);
