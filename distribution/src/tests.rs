use super::*;
use crate::bounded::null_space_basis;
use crate::linalg::MAX_DIM;
use parakin_generated::Mechanism;
use parakin_generated::three_platform::{self as robot, ThreePlatform};

const N: usize = robot::DOF;
const A: usize = robot::ACTUATORS;
const R: usize = A - N;

fn distributor() -> Distributor<N, A, R> {
    let roles = ThreePlatform::ROLES.map(|r| r == parakin_generated::Role::Force);
    Distributor::new(&roles, DistributionSettings::default()).unwrap()
}

fn null_space(jr: &[[f64; N]; A]) -> [[f64; MAX_REDUNDANCY]; MAX_DIM] {
    let d = distributor();
    let mut z = [[0.0; MAX_REDUNDANCY]; MAX_DIM];
    null_space_basis(jr.as_flattened(), &d.dims(), R, &d.settings, &mut z).unwrap();
    z
}

/// A state off home, the required force of a swing-like motion there.
fn state() -> ([[f64; N]; A], [f64; N]) {
    let q = [0.05, -0.1, 0.31, 0.08, 0.12];
    let qd = [0.1, -0.2, 0.05, 0.2, -0.1];
    let qdd = [0.5, -0.3, 0.2, 0.4, 0.6];
    let mut jr = [[0.0; N]; A];
    ThreePlatform::actuator_jacobian(&q, &mut jr);
    let mut tau = [0.0; N];
    ThreePlatform::inverse_dynamics(&q, &qd, &qdd, &ThreePlatform::NOMINAL_PARAMETERS, &mut tau);
    (jr, tau)
}

fn jt_times(jr: &[[f64; N]; A], f: &[f64; A]) -> [f64; N] {
    let mut out = [0.0; N];
    for (row, fi) in jr.iter().zip(f) {
        for j in 0..N {
            out[j] += row[j] * fi;
        }
    }
    out
}

fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).fold(0.0, |m, (x, y)| m.max((x - y).abs()))
}

#[test]
fn minimum_norm_forces_reproduce_the_required_force() {
    let (jr, tau) = state();
    let f = distributor().minimum_norm(&jr, &tau).unwrap();
    // J_rᵀ·f_r = τ_req to 1e-9 relative to |τ|.
    let scale = tau.iter().fold(1.0f64, |m, t| m.max(t.abs()));
    assert!(max_abs_diff(&jt_times(&jr, &f), &tau) < 1e-9 * scale);
}

#[test]
fn minimum_norm_forces_have_the_least_norm() {
    // Any null-space change of f_r keeps the equality and increases the norm.
    let (jr, tau) = state();
    let f = distributor().minimum_norm(&jr, &tau).unwrap();
    let z = null_space(&jr);
    for k in 0..R {
        let residual = jt_times(&jr, &core::array::from_fn(|i| z[i][k]));
        assert!(residual.iter().all(|r| r.abs() < 1e-12), "{residual:?}");
    }
    let norm = |v: &[f64; A]| v.iter().map(|x| x * x).sum::<f64>();
    for k in 0..R {
        let mut g = f;
        for i in 0..A {
            g[i] += 0.5 * z[i][k];
        }
        assert!(norm(&g) > norm(&f));
        assert!(max_abs_diff(&jt_times(&jr, &g), &tau) < 1e-9);
    }
}

#[test]
fn non_redundant_forces_are_the_unique_position_solution() {
    let (jr, tau) = state();
    let d = distributor();
    let f = d.non_redundant(&jr, &tau).unwrap();
    let mut full = [0.0; A];
    for (k, &i) in d.partition.position.iter().enumerate() {
        full[i] = f[k];
    }
    assert!(max_abs_diff(&jt_times(&jr, &full), &tau) < 1e-9);
}

#[test]
fn coordination_matrix_keeps_the_generalised_force() {
    // f_d − K_c·Δτ_R together with f_R + Δτ_R produces the same τ.
    let (jr, tau) = state();
    let d = distributor();
    let p = d.partition;
    let f = d.minimum_norm(&jr, &tau).unwrap();
    let kc = d.coordination(&jr).unwrap();
    let delta = [3.0, -2.0];
    let mut g = f;
    for (c, &j) in p.force.iter().enumerate() {
        g[j] += delta[c];
    }
    for (k, &i) in p.position.iter().enumerate() {
        g[i] -= (0..R).map(|c| kc[k][c] * delta[c]).sum::<f64>();
    }
    assert!(max_abs_diff(&jt_times(&jr, &g), &tau) < 1e-9);
}

/// The sign of the coordination, proved on a static case: drive errors e_d that the
/// redundant drives can take over are lowered by Δτ_R = K_sync·e_d (error e_d − K_c·Δτ_R),
/// while the opposite sign makes them worse — for an error in the range of K_c, it doubles.
#[test]
fn synchronous_correction_lowers_the_weighted_drive_error() {
    let (jr, _) = state();
    let kc = distributor().coordination(&jr).unwrap();
    let we = [1.0; N];
    let wu = [1e-3; R];
    let ksync = Distributor::<N, A, R>::synchronous(&kc, &we, &wu).unwrap();
    // A drive error the redundant drives can absorb: e_d = K_c·(4, −1).
    let e_d: [f64; N] = core::array::from_fn(|i| kc[i][0] * 4.0 - kc[i][1]);
    let correction: [f64; R] = core::array::from_fn(|a| (0..N).map(|i| ksync[a][i] * e_d[i]).sum());
    let after = |sign: f64| -> f64 {
        (0..N)
            .map(|i| {
                let e = e_d[i] - sign * (0..R).map(|a| kc[i][a] * correction[a]).sum::<f64>();
                we[i] * e * e
            })
            .sum()
    };
    let before: f64 = e_d.iter().zip(&we).map(|(e, w)| w * e * e).sum();
    assert!(after(1.0) < 1e-3 * before, "{} vs {before}", after(1.0));
    let doubled = after(-1.0);
    assert!(
        (doubled / before - 4.0).abs() < 1e-2,
        "opposite sign: {doubled} vs {before}"
    );
}

#[test]
fn synchronous_gain_is_the_minimiser_of_the_index() {
    // ∂J/∂Δτ_R = −K_cᵀ·We·(e − K_c·Δ) + Wu·Δ = 0 at Δ = K_sync·e.
    let (jr, _) = state();
    let kc = distributor().coordination(&jr).unwrap();
    let we = [1.0, 2.0, 0.5, 1.5, 3.0];
    let wu = [0.1, 0.2];
    let k = Distributor::<N, A, R>::synchronous(&kc, &we, &wu).unwrap();
    let e = [0.3, -0.2, 0.5, 0.1, -0.4];
    let delta: [f64; R] = core::array::from_fn(|a| (0..N).map(|i| k[a][i] * e[i]).sum());
    for a in 0..R {
        let grad: f64 = -(0..N)
            .map(|i| kc[i][a] * we[i] * (e[i] - (0..R).map(|b| kc[i][b] * delta[b]).sum::<f64>()))
            .sum::<f64>()
            + wu[a] * delta[a];
        assert!(grad.abs() < 1e-12, "{grad}");
    }
}

#[test]
fn bounded_forces_meet_the_limits_and_the_equality() {
    let (jr, tau) = state();
    let d = distributor();
    let f0 = d.minimum_norm(&jr, &tau).unwrap();
    // Generous limits except on the most loaded actuator, cut to 90 % of its
    // minimum-norm force: the null space can carry the difference.
    let mut limits: [f64; A] = core::array::from_fn(|i| 1.5 * f0[i].abs());
    let heaviest = (0..A)
        .max_by(|&a, &b| f0[a].abs().total_cmp(&f0[b].abs()))
        .unwrap();
    limits[heaviest] = 0.9 * f0[heaviest].abs();
    let f = d.bounded(&jr, &tau, &limits).unwrap();
    assert!(
        f.iter()
            .zip(&limits)
            .all(|(f, l)| f.abs() <= l * (1.0 + 1e-9))
    );
    assert!(max_abs_diff(&jt_times(&jr, &f), &tau) < 1e-9);
    // Clipping the minimum-norm solution breaks the equality at the same limits.
    let mut clipped = f0;
    clip_to_limits(&mut clipped, &limits);
    assert!(max_abs_diff(&jt_times(&jr, &clipped), &tau) > 1e-3);
}

#[test]
fn bounded_forces_report_infeasibility() {
    let (jr, tau) = state();
    let limits = [1e-3; A];
    assert_eq!(
        distributor().bounded(&jr, &tau, &limits),
        Err(DistributionError::Infeasible)
    );
}

#[test]
fn bounded_forces_equal_minimum_norm_when_inside_the_limits() {
    let (jr, tau) = state();
    let d = distributor();
    let f0 = d.minimum_norm(&jr, &tau).unwrap();
    let f = d.bounded(&jr, &tau, &[1e6; A]).unwrap();
    assert_eq!(f, f0);
}

#[test]
fn singular_jacobians_are_typed_errors() {
    let (mut jr, tau) = state();
    let d = distributor();
    // Make two position rows equal: J_nr singular.
    jr[1] = jr[0];
    match d.non_redundant(&jr, &tau) {
        Err(DistributionError::SingularNonRedundant { sigma_min }) => assert!(sigma_min < 1e-6),
        other => panic!("expected a singularity, got {other:?}"),
    }
    // Zero column: J_r loses rank.
    for row in jr.iter_mut() {
        row[2] = 0.0;
    }
    assert!(matches!(
        d.minimum_norm(&jr, &tau),
        Err(DistributionError::SingularRedundant { .. })
    ));
}

#[test]
fn bad_weights_are_rejected() {
    let (jr, _) = state();
    let kc = distributor().coordination(&jr).unwrap();
    assert_eq!(
        Distributor::<N, A, R>::synchronous(&kc, &[1.0, 1.0, 0.0, 1.0, 1.0], &[1e-3; R]),
        Err(DistributionError::BadWeight)
    );
}

#[test]
fn bounded_forces_agree_with_a_brute_force_search() {
    // The enumeration's optimum against a fine grid over the null-space coordinates λ:
    // no feasible grid point has a smaller norm, and the grid finds feasible points
    // exactly when the enumeration does.
    let (jr, tau) = state();
    let d = distributor();
    let f0 = d.minimum_norm(&jr, &tau).unwrap();
    let z = null_space(&jr);
    let largest = f0.iter().fold(0.0f64, |m, f| m.max(f.abs()));
    for frac in [0.999, 0.99, 0.97] {
        let limits = [frac * largest; A];
        let result = d.bounded(&jr, &tau, &limits);
        let mut best = f64::INFINITY;
        let steps = 400;
        let span = 20.0;
        for a in 0..=steps {
            for b in 0..=steps {
                let l = [
                    -span + 2.0 * span * a as f64 / steps as f64,
                    -span + 2.0 * span * b as f64 / steps as f64,
                ];
                let ok =
                    (0..A).all(|i| (f0[i] + z[i][0] * l[0] + z[i][1] * l[1]).abs() <= limits[i]);
                if ok {
                    best = best.min(l[0] * l[0] + l[1] * l[1]);
                }
            }
        }
        match result {
            Ok(f) => {
                let lambda_norm: f64 = f.iter().zip(&f0).map(|(a, b)| (a - b) * (a - b)).sum();
                // Grid spacing 0.1: the grid optimum is within one cell of the true one.
                assert!(
                    lambda_norm <= best + 1e-9,
                    "{frac}: {lambda_norm} > grid {best}"
                );
            }
            Err(DistributionError::Infeasible) => {
                assert!(best.is_infinite(), "{frac}: grid found a feasible point");
            }
            Err(e) => panic!("{e}"),
        }
    }
}

#[test]
fn one_factorisation_gives_the_same_non_redundant_forces_and_coordination() {
    let (jr, tau) = state();
    let d = distributor();
    let mut f_nr = [0.0; N];
    let mut kc = [[0.0; R]; N];
    non_redundant_and_coordination(
        jr.as_flattened(),
        &d.dims(),
        &tau,
        &d.settings,
        &mut f_nr,
        kc.as_flattened_mut(),
    )
    .unwrap();
    assert_eq!(f_nr, d.non_redundant(&jr, &tau).unwrap());
    assert_eq!(kc, d.coordination(&jr).unwrap());
    assert_eq!(
        d.non_redundant_and_coordination(&jr, &tau).unwrap(),
        (f_nr, kc)
    );
}

#[test]
fn a_non_finite_jacobian_or_force_is_refused_not_propagated() {
    // The guard on the inputs: NaN or ∞ in J_r or τ_req is a typed error naming the value,
    // never NaN forces.
    let (jr, tau) = state();
    let d = distributor();
    let mut bad_jr = jr;
    bad_jr[3][1] = f64::NAN;
    assert_eq!(
        d.minimum_norm(&bad_jr, &tau),
        Err(DistributionError::NonFinite {
            what: "J_r",
            index: 3 * N + 1
        })
    );
    assert!(matches!(
        d.non_redundant_and_coordination(&bad_jr, &tau),
        Err(DistributionError::NonFinite { what: "J_r", .. })
    ));
    assert!(matches!(
        d.coordination(&bad_jr),
        Err(DistributionError::NonFinite { what: "J_r", .. })
    ));
    let mut bad_tau = tau;
    bad_tau[4] = f64::INFINITY;
    assert_eq!(
        d.non_redundant(&jr, &bad_tau),
        Err(DistributionError::NonFinite {
            what: "tau_req",
            index: 4
        })
    );
    let limits = ThreePlatform::LIMITS;
    assert!(matches!(
        d.bounded(&jr, &bad_tau, &limits),
        Err(DistributionError::NonFinite { .. })
    ));
}

#[test]
fn clipping_counts_what_it_clips_and_never_panics() {
    let mut f = [5.0, -7.0, 1.0, f64::NAN];
    assert_eq!(clip_to_limits(&mut f, &[2.0, 2.0, 2.0, 2.0]), 2);
    assert_eq!(&f[..3], &[2.0, -2.0, 1.0]);
    assert!(f[3].is_nan());
    // A NaN limit (where `f64::clamp` panics) clips nothing.
    let mut g = [5.0];
    assert_eq!(clip_to_limits(&mut g, &[f64::NAN]), 0);
    assert_eq!(g, [5.0]);
}

#[test]
fn slices_too_short_for_the_dimensions_are_length_errors_not_panics() {
    let (jr, tau) = state();
    let d = distributor();
    let dims = d.dims();
    let flat = jr.as_flattened();
    let s = &d.settings;
    let mut f = [0.0; A];
    let short = |what: &'static str| {
        move |e: Result<(), DistributionError>| {
            assert!(
                matches!(e, Err(DistributionError::Length { what: w, .. }) if w == what),
                "{what}: {e:?}"
            );
        }
    };
    short("J_r")(non_redundant_forces(&flat[..N], &dims, &tau, s, &mut f));
    short("tau_req")(minimum_norm_forces(flat, &dims, &tau[..1], s, &mut f));
    short("f_nr")(non_redundant_forces(flat, &dims, &tau, s, &mut f[..1]));
    short("K_c")(coordination_matrix(flat, &dims, s, &mut f[..1]));
    short("limits")(bounded_forces(flat, &dims, &tau, &[1.0], s, &mut f));
    short("f")(bounded_forces(flat, &dims, &tau, &[1e9; A], s, &mut f[..1]));
    let bad = [A; N];
    let dims = Dims {
        position: &bad,
        ..dims
    };
    short("position")(non_redundant_forces(flat, &dims, &tau, s, &mut f));
    let mut k = [0.0; 2];
    short("K_c")(synchronous_gain(&[1.0], &[1.0; N], &[1.0; R], &mut k));
}

/// J_r and τ_req at `COUNT` seeded states drawn uniformly in the coordinate ranges, with
/// rates and accelerations of a brisk motion (a splitmix64 stream: deterministic).
fn seeded_inputs<const COUNT: usize>() -> [([[f64; N]; A], [f64; N]); COUNT] {
    let mut seed = 0x0d15_7a1bu64;
    let mut uniform = move || {
        seed = seed.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = seed;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        (z ^ (z >> 31)) as f64 / u64::MAX as f64
    };
    core::array::from_fn(|_| {
        let q: [f64; N] = ThreePlatform::RANGES.map(|[lo, hi]| lo + (hi - lo) * uniform());
        let qd: [f64; N] = core::array::from_fn(|_| 2.0 * uniform() - 1.0);
        let qdd: [f64; N] = core::array::from_fn(|_| 4.0 * uniform() - 2.0);
        let mut jr = [[0.0; N]; A];
        ThreePlatform::actuator_jacobian(&q, &mut jr);
        let mut tau = [0.0; N];
        let p = ThreePlatform::NOMINAL_PARAMETERS;
        ThreePlatform::inverse_dynamics(&q, &qd, &qdd, &p, &mut tau);
        (jr, tau)
    })
}

/// |a − b| ≤ 1e-13·max(1, max|b|) entrywise: equal to rounding.
fn assert_equal_to_rounding(what: &str, a: &[f64], b: &[f64]) {
    let scale = b.iter().fold(1.0f64, |m, v| m.max(v.abs()));
    let diff = max_abs_diff(a, b);
    assert!(diff <= 1e-13 * scale, "{what}: {diff:e} (scale {scale:e})");
}

#[test]
fn the_specialised_distribution_equals_the_general_one() {
    let d = distributor();
    let we = [1.0, 2.0, 0.5, 1.5, 1.0];
    let wu = [1e-3, 3e-3];
    for (jr, tau) in seeded_inputs::<500>() {
        let (f_nr, kc) = d.non_redundant_and_coordination(&jr, &tau).unwrap();
        let f_r = d.minimum_norm(&jr, &tau).unwrap();
        let ksync = Distributor::<N, A, R>::synchronous(&kc, &we, &wu).unwrap();
        let fixed = d.cycle_forces(&jr, &tau, &we, &wu).unwrap();
        assert_equal_to_rounding("f_nr", &fixed.0, &f_nr);
        assert_equal_to_rounding("K_c", fixed.1.as_flattened(), kc.as_flattened());
        assert_equal_to_rounding("f_r", &fixed.2, &f_r);
        assert_equal_to_rounding("K_sync", fixed.3.as_flattened(), ksync.as_flattened());
    }
}

#[test]
fn the_specialised_distribution_fails_where_the_general_one_does() {
    let d = distributor();
    let (jr, tau) = state();
    let (we, wu) = ([1.0; N], [1e-3; R]);
    let both = |jr: &[[f64; N]; A], tau: &[f64; N], we: &[f64; N]| {
        let general = d
            .non_redundant_and_coordination(jr, tau)
            .and_then(|(_, kc)| {
                d.minimum_norm(jr, tau)?;
                Distributor::<N, A, R>::synchronous(&kc, we, &wu)
            });
        (general.err(), d.cycle_forces(jr, tau, we, &wu).err())
    };
    // Two equal position rows: J_nr singular, σ_min estimated alike.
    let mut singular = jr;
    singular[1] = singular[0];
    let (general, fixed) = both(&singular, &tau, &we);
    assert!(matches!(
        general,
        Some(DistributionError::SingularNonRedundant { .. })
    ));
    assert_eq!(general.is_some(), fixed.is_some());
    assert!(matches!(
        fixed,
        Some(DistributionError::SingularNonRedundant { .. })
    ));
    // A nearly dependent pair: the cheap bound fails, the inverse iteration decides.
    let mut near = jr;
    for j in 0..N {
        near[1][j] = near[0][j] + 1e-8 * (j as f64 + 1.0);
    }
    match both(&near, &tau, &we) {
        (
            Some(DistributionError::SingularNonRedundant { sigma_min: a }),
            Some(DistributionError::SingularNonRedundant { sigma_min: b }),
        ) => assert!((a - b).abs() <= 1e-6 * a, "{a} vs {b}"),
        other => panic!("expected two singularities, got {other:?}"),
    }
    // A zero column: J_r (and J_nr) lose rank.
    let mut rankless = jr;
    for row in rankless.iter_mut() {
        row[2] = 0.0;
    }
    assert!(matches!(
        d.cycle_forces(&rankless, &tau, &we, &wu),
        Err(DistributionError::SingularNonRedundant { .. })
    ));
    // Non-finite inputs name the same value.
    let mut nan = jr;
    nan[3][4] = f64::NAN;
    assert_eq!(both(&nan, &tau, &we).0, both(&nan, &tau, &we).1);
    assert_eq!(
        d.cycle_forces(&nan, &tau, &we, &wu),
        Err(DistributionError::NonFinite {
            what: "J_r",
            index: 3 * N + 4
        })
    );
    let mut inf = tau;
    inf[2] = f64::INFINITY;
    assert_eq!(both(&jr, &inf, &we).0, both(&jr, &inf, &we).1);
    // A bad weight.
    let bad = [1.0, 1.0, 0.0, 1.0, 1.0];
    assert_eq!(
        both(&jr, &tau, &bad),
        (
            Some(DistributionError::BadWeight),
            Some(DistributionError::BadWeight)
        )
    );
}

#[test]
fn the_specialised_distribution_refuses_a_partition_outside_the_actuators() {
    let mut d = distributor();
    d.partition.force[1] = A;
    let (jr, tau) = state();
    assert_eq!(
        d.cycle_forces(&jr, &tau, &[1.0; N], &[1e-3; R]),
        Err(DistributionError::Length {
            what: "force",
            needed: A,
            len: A
        })
    );
}
