//! Dynamics of the reference robot (π = NOMINAL_PARAMETERS unless stated): structure of M,
//! c and G, energy, a free simulation, and τ against an independent numeric Lagrangian.

use nalgebra::{Cholesky, SMatrix, SymmetricEigen, Vector3};
use parakin_tests::lagrangian::NumericLagrangian;
use parakin_tests::{
    Mn, N, Params, Q, QD_MAX, QDD_MAX, Rng, body, five_point, five_point_second, kernels, nominal,
    norm_error, unit,
};

const SAMPLES: usize = 250;

/// ∂M/∂qₖ by five-point differences, step h.
fn dm(q: &Q, k: usize, h: f64) -> Mn {
    let p = nominal();
    let ek = unit(k);
    five_point(|t| kernels::mass(&(q + ek * t), &p), h)
}

/// The reference robot's numeric Lagrangian (parakin_tests::lagrangian).
fn numeric()
-> NumericLagrangian<parakin_tests::Robot, N, { parakin_tests::A }, { parakin_tests::P }> {
    NumericLagrangian::new(&parakin_model::reference())
}

#[test]
fn mass_matrix_is_symmetric_positive_definite() {
    // Against M_num, assembled independently from the generated poses and the spec's
    // physical inertial data (parakin_tests::lagrangian: Σ m·J_cᵀ·J_c + J_ωᵀ·I·J_ω with
    // five-point velocities, step 1e-3), at 250 random q. Symmetry: the kernel computes one
    // triangle and mirrors it, so M = Mᵀ proves nothing; every entry of *both* triangles is
    // held against M_num's own, |M_ij − M_num,ij| ≤ 1e-10·√(M_num,ii·M_num,jj) (the scale of
    // entry ij of a positive definite matrix, |M_ij| ≤ √(M_ii·M_jj), in its own units kg,
    // kg·m or kg·m²; M_num's differences err by ≲ 3e-10 kg on M_ss ≈ 13 kg and far less
    // elsewhere). Positive definiteness: Cholesky succeeds, the smallest eigenvalue equals
    // M_num's to 1e-9·λ_max (Weyl: |Δλ| ≤ ‖ΔM‖₂ ≤ N·max|ΔM_ij|) and is ≥ 0.1 (mixed units).
    // Measured: entries worst 2.3e-11, λ_min worst 5.4e-15, smallest λ_min 0.133 (condition
    // number ≤ 109).
    let p = nominal();
    let lagrangian = numeric();
    let mut rng = Rng::new(0x2001);
    let (mut worst_entry, mut worst_eig, mut smallest) = (0.0f64, 0.0f64, f64::INFINITY);
    for _ in 0..SAMPLES {
        let q = rng.q();
        let m = kernels::mass(&q, &p);
        let m_num = lagrangian.mass_matrix(&q);
        for i in 0..N {
            for j in 0..N {
                let scale = (m_num[(i, i)] * m_num[(j, j)]).sqrt();
                let e = (m[(i, j)] - m_num[(i, j)]).abs() / scale;
                worst_entry = worst_entry.max(e);
                assert!(
                    e <= 1e-10,
                    "M[{i}][{j}] = {} vs M_num's {} ({e:e} of √(M_ii·M_jj)) at {q:?}",
                    m[(i, j)],
                    m_num[(i, j)]
                );
            }
        }
        assert!(Cholesky::new(m).is_some(), "Cholesky fails at {q:?}: {m}");
        let eig = SymmetricEigen::new(m).eigenvalues;
        let eig_num = SymmetricEigen::new(m_num).eigenvalues;
        let (min, min_num) = (eig.min(), eig_num.min());
        let e = (min - min_num).abs() / eig_num.max();
        worst_eig = worst_eig.max(e);
        assert!(e <= 1e-9, "λ_min = {min} vs M_num's {min_num} at {q:?}");
        smallest = smallest.min(min);
        assert!(min >= 0.1, "λ_min = {min} at {q:?}");
    }
    eprintln!("M: entries {worst_entry:e}, λ_min {worst_eig:e}, smallest λ_min {smallest}");
}

#[test]
fn mdot_minus_2c_is_skew_symmetric() {
    // N = Ṁ − 2C is skew-symmetric as a matrix, Nᵀ = −N, at 250 random (q, q̇). C is not a
    // kernel output; c = C(q, q̇)·q̇ is a quadratic form in q̇ (checked first: c(q, −q̇) =
    // c(q, q̇) and c(q, 2q̇) = 4·c(q, q̇) to 1e-12 relative, rounding), so its polarisation
    // C(q, q̇)·e_j = (c(q, q̇ + u·e_j) − c(q, q̇ − u·e_j))/(4u), u = QD_MAX (exact for a
    // quadratic form, up to rounding), is the C of the Christoffel symbols (the one with
    // Γ_ijk = Γ_ikj). Ṁ = dM(q + t·q̇)/dt by a five-point difference, step h = 2e-4 (the
    // best of 1e-3…1e-4: truncation h⁴/30·M⁽⁵⁾ and rounding ≈ 1.5·ε·|M|/h ≈ 2e-11 balance
    // there). This checks the N·(N+1)/2 entries of N + Nᵀ = 2·(Ṁ − C − Cᵀ) at each sample,
    // not only the scalar q̇ᵀ·N·q̇ (which the Christoffel test's c = Σ Γ·q̇·q̇ already
    // implies at its own samples): |N_ij + N_ji| ≤ 2e-10·max(1, ‖Ṁ‖∞) (units of M per s).
    // Measured worst 3.8e-11; c quadratic to 0 (bit-identical).
    let p = nominal();
    let h = 2e-4;
    let u = QD_MAX;
    let mut rng = Rng::new(0x2002);
    let (mut worst, mut worst_quadratic) = (0.0f64, 0.0f64);
    for _ in 0..SAMPLES {
        let q = rng.q();
        let qd = rng.qd(QD_MAX);
        let c = kernels::coriolis(&q, &qd, &p);
        for (scaled, factor) in [(-qd, 1.0), (qd * 2.0, 4.0)] {
            let e = norm_error(&kernels::coriolis(&q, &scaled, &p), &(c * factor), 1e-6);
            worst_quadratic = worst_quadratic.max(e);
            assert!(e <= 1e-12, "c not quadratic in q̇ ({e:e}) at {q:?}, {qd:?}");
        }
        let columns: [Q; N] = core::array::from_fn(|j| {
            (kernels::coriolis(&q, &(qd + unit(j) * u), &p)
                - kernels::coriolis(&q, &(qd - unit(j) * u), &p))
                / (4.0 * u)
        });
        let cm = Mn::from_columns(&columns);
        let mdot = five_point(|t| kernels::mass(&(q + qd * t), &p), h);
        let n = mdot - cm * 2.0;
        let scale = mdot.amax().max(1.0);
        for i in 0..N {
            for j in i..N {
                let e = (n[(i, j)] + n[(j, i)]).abs() / scale;
                worst = worst.max(e);
                assert!(
                    e <= 2e-10,
                    "N[{i}][{j}] + N[{j}][{i}] = {:e} (‖Ṁ‖∞ = {scale}) at q = {q:?}, q̇ = {qd:?}\n{n}",
                    n[(i, j)] + n[(j, i)]
                );
            }
        }
    }
    eprintln!("Ṁ − 2C: skew to {worst:e}; c quadratic to {worst_quadratic:e}");
}

#[test]
fn coriolis_matches_christoffel_symbols_of_m() {
    // c_i = Σ_jk (∂M_ij/∂q_k − ½·∂M_jk/∂q_i)·q̇_j·q̇_k at 250 random (q, q̇), with ∂M/∂q_k
    // by five-point differences, step h = 2e-4; tolerance ‖c − c_fd‖∞ ≤ 1e-9·max(1, ‖c_fd‖∞)
    // (N or N·m). Measured worst 4.7e-12.
    let p = nominal();
    let h = 2e-4;
    let mut rng = Rng::new(0x2003);
    for _ in 0..SAMPLES {
        let q = rng.q();
        let qd = rng.qd(QD_MAX);
        let d: Vec<Mn> = (0..N).map(|k| dm(&q, k, h)).collect();
        let mut fd = Q::zeros();
        for k in 0..N {
            fd += d[k] * qd * qd[k];
        }
        for i in 0..N {
            fd[i] -= 0.5 * qd.dot(&(d[i] * qd));
        }
        let c = kernels::coriolis(&q, &qd, &p);
        let err = norm_error(&c, &fd, 1.0);
        assert!(
            err <= 1e-9,
            "c off by {err:e} at q = {q:?}, q̇ = {qd:?}\n{c} vs {fd}"
        );
    }
}

#[test]
fn gravity_forces_are_the_gradient_of_the_potential() {
    // G = ∂V/∂q at 250 random q by five-point differences, step h = 2e-4 (rounding ≈
    // 1.5·ε·|V|/h ≈ 1e-10 N for |V| ≈ 60 J, truncation negligible); tolerance
    // ‖G − G_fd‖∞ ≤ 1e-10·max(1, ‖G_fd‖∞) with ‖G‖∞ ≈ 110 N. Measured worst 1.2e-12.
    let p = nominal();
    let h = 2e-4;
    let mut rng = Rng::new(0x2004);
    for _ in 0..SAMPLES {
        let q = rng.q();
        let g = kernels::gravity(&q, &p);
        let fd = Q::from_fn(|k, _| {
            let ek = unit(k);
            five_point(
                |t| SMatrix::<f64, 1, 1>::new(kernels::potential(&(q + ek * t), &p)),
                h,
            )[0]
        });
        let err = norm_error(&g, &fd, 1.0);
        assert!(err <= 1e-10, "G off by {err:e} at q = {q:?}\n{g} vs {fd}");
    }
}

#[test]
fn kinetic_energy_is_that_of_the_moving_bodies() {
    // The generated T against Σ ½·m·v·v + ½·ωᵀ·I·ω over the bodies and limb links, with v
    // and ω from a five-point difference of each generated pose along q(t) = q + t·q̇
    // (step 1e-3 s; parakin_tests::lagrangian's `kinetic`, not through M), at 250 random
    // (q, q̇); tolerance |T − T_num| ≤ 1e-11·max(1e-3 J, T_num) (the velocities' rounding
    // ≈ 1.5·ε·|x|/h ≈ 2e-13 relative, doubled in v·v). Measured worst 1.6e-12.
    // And T = ½·q̇ᵀ·M·q̇ of the generated M, to 1e-12 (measured: bit-identical).
    let p = nominal();
    let lagrangian = numeric();
    let mut rng = Rng::new(0x2005);
    let mut worst = 0.0f64;
    for _ in 0..SAMPLES {
        let q = rng.q();
        let qd = rng.qd(QD_MAX);
        let t = kernels::kinetic(&q, &qd, &p);
        let t_num = lagrangian.kinetic(&q, &qd);
        let err = (t - t_num).abs() / t_num.max(1e-3);
        worst = worst.max(err);
        assert!(
            err <= 1e-11,
            "T = {t} J vs {t_num} J of the bodies at {q:?}, {qd:?}"
        );
        let quad = 0.5 * qd.dot(&(kernels::mass(&q, &p) * qd));
        let err = (t - quad).abs() / quad.abs().max(1e-3);
        assert!(err <= 1e-12, "T = {t} vs ½q̇ᵀMq̇ = {quad} at {q:?}");
    }
    eprintln!("T against the bodies' velocities: worst {worst:e}");
}

/// q̈ of the free tree: M·q̈ = −c − G (no drive forces, gravity on).
fn free_acceleration(q: &Q, qd: &Q) -> Q {
    let p = nominal();
    let m = kernels::mass(q, &p);
    let rhs = -(kernels::coriolis(q, qd, &p) + kernels::gravity(q, &p));
    Cholesky::new(m)
        .expect("M is positive definite")
        .solve(&rhs)
}

/// One classical RK4 step of the free tree.
fn rk4(q: &Q, qd: &Q, dt: f64) -> (Q, Q) {
    let a1 = free_acceleration(q, qd);
    let (q2, v2) = (q + qd * (dt / 2.0), qd + a1 * (dt / 2.0));
    let a2 = free_acceleration(&q2, &v2);
    let (q3, v3) = (q + v2 * (dt / 2.0), qd + a2 * (dt / 2.0));
    let a3 = free_acceleration(&q3, &v3);
    let (q4, v4) = (q + v3 * dt, qd + a3 * dt);
    let a4 = free_acceleration(&q4, &v4);
    (
        q + (qd + v2 * 2.0 + v3 * 2.0 + v4) * (dt / 6.0),
        qd + (a1 + a2 * 2.0 + a3 * 2.0 + a4) * (dt / 6.0),
    )
}

/// Runs the free tree for `steps` RK4 steps of `dt` from (q, q̇); returns the largest
/// |E(t) − E(0)|, E(0) = T + V at the start, |T₀| + |V₀|, and the largest T reached.
fn free_run(mut q: Q, mut qd: Q, dt: f64, steps: usize) -> (f64, f64, f64, f64) {
    let p = nominal();
    let energy = |q: &Q, qd: &Q| {
        let (t, v) = (kernels::kinetic(q, qd, &p), kernels::potential(q, &p));
        (t + v, t.abs() + v.abs(), t)
    };
    let (e0, scale, _) = energy(&q, &qd);
    let mut drift = 0.0f64;
    let mut t_max = 0.0f64;
    for _ in 0..steps {
        (q, qd) = rk4(&q, &qd, dt);
        let (e, _, t) = energy(&q, &qd);
        drift = drift.max((e - e0).abs());
        t_max = t_max.max(t);
    }
    (drift, e0, scale, t_max)
}

#[test]
fn free_simulation_conserves_energy() {
    // Gravity on, no drive forces: q̈ = M⁻¹·(−c − G), classical RK4, step 1e-4 s, 2 s
    // (20 000 steps, ≈ 0.3 s of test time each in the dev profile). Tolerance at every step:
    // |E(t) − E(0)| ≤ 1e-8·(|T₀| + |V₀|) (|V₀| ≈ 61 J: V is zero at the base's height).
    // The free tree falls through the base (s reaches ≈ −15 m and T ≈ 2.6 kJ by t = 2 s),
    // so the same bound relative to the energy actually exchanged is even tighter.
    // Measured: |ΔE| ≤ 2.0e-11 J from near home (T reaches 2.6 kJ), ≤ 1.7e-10 J from a
    // random state with |q̇| ≤ 0.5 (T reaches 1.4 kJ): ≤ 2.6e-12 relative.
    let mut rng = Rng::new(0x2006);
    let starts = [
        (rng.q_near_home(0.02), rng.qd(0.05)),
        (rng.q(), rng.qd(QD_MAX)),
    ];
    for (q, qd) in starts {
        let (drift, e0, scale, t_max) = free_run(q, qd, 1e-4, 20_000);
        assert!(
            drift <= 1e-8 * scale,
            "energy drifts by {drift:e} J (E₀ = {e0} J, scale {scale} J) from q = {q:?}, \
             q̇ = {qd:?}"
        );
        // It did move: the run exchanged far more energy than it lost.
        assert!(t_max > 100.0, "T only reached {t_max} J");
    }
}

#[test]
fn inertial_data_is_the_reference_files() {
    // The numeric Lagrangian below takes its masses from parakin_model::reference(); check
    // them against the table of shared/reference-mechanism.md first (exact: the spec writes
    // the same decimals).
    let m = parakin_model::reference();
    let rigid = |name: &str| {
        m.bodies[m.body_index(name).expect("body exists")]
            .inertia
            .expect("a moving body")
    };
    let diag = |a: f64, b: f64, c: f64| [[a, 0.0, 0.0], [0.0, b, 0.0], [0.0, 0.0, c]];
    let a = rigid("A");
    assert_eq!((a.mass, a.com), (6.0, [-0.030, 0.0, -0.020]));
    assert_eq!(a.inertia_com, diag(0.15, 0.12, 0.26));
    let b = rigid("B");
    assert_eq!((b.mass, b.com), (4.0, [0.0; 3]));
    assert_eq!(b.inertia_com, diag(0.012, 0.016, 0.027));
    let lower = rigid("upr_lower");
    assert_eq!((lower.mass, lower.com), (0.8, [0.0, 0.0, 0.08]));
    assert_eq!(lower.inertia_com, diag(0.0020, 0.0020, 0.0));
    let upper = rigid("upr_upper");
    assert_eq!((upper.mass, upper.com), (0.4, [0.0, 0.0, -0.10]));
    assert_eq!(upper.inertia_com, diag(0.0010, 0.0010, 0.0));
    assert_eq!(m.limbs.len(), 6);
    for limb in &m.limbs {
        let (l, u) = (limb.lower_link, limb.upper_link);
        assert_eq!(
            (l.mass, l.com_distance, l.inertia_perpendicular),
            (1.2, 0.10, 0.0040)
        );
        assert_eq!(
            (u.mass, u.com_distance, u.inertia_perpendicular),
            (0.5, 0.12, 0.0020)
        );
    }
    assert_eq!(m.gravity, [0.0, 0.0, -9.81]);
}

#[test]
fn inverse_dynamics_matches_a_numeric_lagrangian() {
    // τ = M_num·q̈ + (d/dt M_num)·q̇ − ½·∂(q̇ᵀ·M_num·q̇)/∂q + ∂V_num/∂q, where M_num and V_num
    // are assembled from the generated poses and the model's physical inertial data (see
    // parakin_tests::lagrangian): T is quadratic in q̇, so ∂L/∂q̇ = M_num·q̇ is taken
    // analytically, and only q-derivatives are differenced — five-point, inner step 1e-3
    // (velocities from poses), outer step 1e-3 (of M_num and V_num). At 100 random
    // (q, q̇, q̈). Tolerances, each ‖generated − numeric‖∞ relative to max(1, ‖numeric‖∞):
    // M 1e-9, G 1e-9, c 1e-7, τ 1e-7 (V: 1e-12 relative). Measured worst: M 1.6e-11,
    // G 9.0e-12, c 7.9e-10, τ 2.1e-11; V agrees to 1.4e-14 J. (Other steps were worse:
    // outer 2e-3 gives τ 1.8e-10, 4e-3 gives 2.8e-9; inner 2e-4 with outer 2e-4, 1.9e-10.)
    let p = nominal();
    let lagrangian = numeric();
    let mut rng = Rng::new(0x2007);
    for _ in 0..100 {
        let q = rng.q();
        let qd = rng.qd(QD_MAX);
        let qdd = rng.qd(QDD_MAX);
        let m = kernels::mass(&q, &p);
        let m_num = lagrangian.mass_matrix(&q);
        let em = norm_error(&m, &m_num, 1.0);
        assert!(em <= 1e-9, "M off by {em:e} at {q:?}\n{m} vs {m_num}");
        let v = kernels::potential(&q, &p);
        let v_num = lagrangian.potential(&q);
        assert!(
            (v - v_num).abs() <= 1e-12 * v.abs().max(1.0),
            "V {v} vs {v_num}"
        );
        let g = kernels::gravity(&q, &p);
        let g_num = lagrangian.gravity_forces(&q);
        let eg = norm_error(&g, &g_num, 1.0);
        assert!(eg <= 1e-9, "G off by {eg:e} at {q:?}\n{g} vs {g_num}");
        let c = kernels::coriolis(&q, &qd, &p);
        let c_num = lagrangian.coriolis_forces(&q, &qd);
        let ec = norm_error(&c, &c_num, 1.0);
        assert!(
            ec <= 1e-7,
            "c off by {ec:e} at {q:?}, {qd:?}\n{c} vs {c_num}"
        );
        let tau = kernels::inverse_dynamics(&q, &qd, &qdd, &p);
        let tau_num = m_num * qdd + c_num + g_num;
        let et = norm_error(&tau, &tau_num, 1.0);
        assert!(
            et <= 1e-7,
            "τ off by {et:e} at q = {q:?}, q̇ = {qd:?}, q̈ = {qdd:?}\n{tau} vs {tau_num}"
        );
        // And τ is M·q̈ + c + G of the generated kernels themselves.
        let parts = m * qdd + c + g;
        let ep = norm_error(&tau, &parts, 1.0);
        assert!(ep <= 1e-12, "τ ≠ M·q̈ + c + G by {ep:e}");
    }
}

/// The numeric-Lagrangian check of the mechanism the registry hands over, at 20 random
/// (q, q̇, q̈) of its ranges with q̇, q̈ within ±QD_MAX, ±QDD_MAX: τ of the generated
/// `inverse_dynamics` against M_num·q̈ + c_num + G_num to 1e-7·max(1, ‖τ_num‖∞), as for the
/// reference robot above (returns the worst), and its T against the moving elements'.
struct AgainstLagrangian(u64);

impl parakin_kernel::MechanismVisitor for AgainstLagrangian {
    type Output = (f64, f64);

    fn visit<
        M: parakin_kernel::Mechanism<N, A, P>,
        const N: usize,
        const A: usize,
        const P: usize,
        const R: usize,
    >(
        self,
    ) -> (f64, f64) {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        let spec = parakin_model::load(&root.join(M::SPEC_FILE)).unwrap_or_else(|e| panic!("{e}"));
        let lagrangian = NumericLagrangian::<M, N, A, P>::new(&spec);
        let mut rng = Rng::new(self.0);
        let (mut worst, mut worst_t) = (0.0f64, 0.0f64);
        for _ in 0..20 {
            let q: [f64; N] =
                core::array::from_fn(|i| rng.uniform(M::RANGES[i][0], M::RANGES[i][1]));
            let qd: [f64; N] = core::array::from_fn(|_| rng.uniform(-QD_MAX, QD_MAX));
            let qdd: [f64; N] = core::array::from_fn(|_| rng.uniform(-QDD_MAX, QDD_MAX));
            let mut tau = [0.0; N];
            M::inverse_dynamics(&q, &qd, &qdd, &M::NOMINAL_PARAMETERS, &mut tau);
            let (qv, qdv, qddv) = (
                nalgebra::SVector::from(q),
                nalgebra::SVector::from(qd),
                nalgebra::SVector::from(qdd),
            );
            let tau_num = lagrangian.inverse_dynamics(&qv, &qdv, &qddv);
            let err = (nalgebra::SVector::from(tau) - tau_num).amax() / tau_num.amax().max(1.0);
            assert!(
                err <= 1e-7,
                "{}: τ off the numeric Lagrangian by {err:e} at q = {q:?}, q̇ = {qd:?}, q̈ = {qdd:?}",
                M::NAME
            );
            worst = worst.max(err);
            // T of the generated kernel against the elements' velocities, as for the
            // reference robot, to 2e-9·max(1e-3 J, T_num): the dyads' poses difference less
            // well (measured worst 5.3e-10 for planar_4rrr, 5.2e-11 for delta_redundant,
            // ≤ 7.4e-13 for the others).
            let t = M::kinetic_energy(&q, &qd, &M::NOMINAL_PARAMETERS);
            let t_num = lagrangian.kinetic(&qv, &qdv);
            let err = (t - t_num).abs() / t_num.max(1e-3);
            assert!(
                err <= 2e-9,
                "{}: T = {t} J vs {t_num} J of the moving elements at q = {q:?}, q̇ = {qd:?}",
                M::NAME
            );
            worst_t = worst_t.max(err);
        }
        (worst, worst_t)
    }
}

#[test]
fn every_spec_in_model_specs_matches_its_numeric_lagrangian() {
    for (name, (worst, worst_t)) in
        parakin_tests::for_every_spec(|k| AgainstLagrangian(0x2100 + k as u64))
    {
        eprintln!("{name}: against the numeric Lagrangian, worst τ {worst:e}, T {worst_t:e}");
    }
}

fn parameter(name: &str) -> usize {
    parakin_tests::three_platform::PARAMETER_NAMES
        .iter()
        .position(|n| *n == name)
        .unwrap_or_else(|| panic!("no parameter `{name}`"))
}

#[test]
fn inverse_dynamics_is_linear_in_the_parameters() {
    // τ(2π) = 2·τ(π) (scaling by 2 is exact in floating point; tolerance 1e-14, measured
    // 0) and τ(π₁ + π₂) = τ(π₁) + τ(π₂) for random π ∈ [−1, 1]ᴾ (tolerance 1e-12,
    // measured 2e-15), both ‖·‖∞ relative to max(1, ‖·‖∞); no step.
    let p = nominal();
    let mut rng = Rng::new(0x2008);
    for _ in 0..SAMPLES {
        let q = rng.q();
        let qd = rng.qd(QD_MAX);
        let qdd = rng.qd(QDD_MAX);
        let tau = kernels::inverse_dynamics(&q, &qd, &qdd, &p);
        let tau2 = kernels::inverse_dynamics(&q, &qd, &qdd, &(p * 2.0));
        let e2 = norm_error(&tau2, &(tau * 2.0), 1.0);
        assert!(e2 <= 1e-14, "τ(2π) ≠ 2τ(π) by {e2:e} at {q:?}");
        let p1 = Params::from_fn(|_, _| rng.uniform(-1.0, 1.0));
        let p2 = Params::from_fn(|_, _| rng.uniform(-1.0, 1.0));
        let sum = kernels::inverse_dynamics(&q, &qd, &qdd, &(p1 + p2));
        let parts = kernels::inverse_dynamics(&q, &qd, &qdd, &p1)
            + kernels::inverse_dynamics(&q, &qd, &qdd, &p2);
        let es = norm_error(&sum, &parts, 1.0);
        assert!(es <= 1e-12, "τ(π₁ + π₂) ≠ τ(π₁) + τ(π₂) by {es:e} at {q:?}");
    }
}

#[test]
fn payload_on_a_adds_a_point_mass_force() {
    // A point mass of 1.5 kg at A's origin: A.mass + 1.5, h and I unchanged (its offset is
    // zero). The change of τ must be J_pAᵀ·m·(a_OA − g), with J_pA the linear rows of A's
    // body Jacobian and a_OA the second derivative of O_A along q(t) = q + t·q̇ + ½t²·q̈ by
    // the five-point formula, step 2e-3 s (truncation h⁴/90·O_A⁽⁶⁾, rounding ≈
    // 5·ε·|O_A|/h² ≈ 2e-10 m/s²). Tolerance ‖Δτ − expected‖∞ ≤ 1e-9·max(1, ‖expected‖∞);
    // measured 2.2e-11.
    let p = nominal();
    let extra = 1.5;
    let mut payload = p;
    payload[parameter("A.mass")] += extra;
    let a = body("A");
    let g = Vector3::from(parakin_tests::three_platform::GRAVITY);
    let h = 2e-3;
    let mut rng = Rng::new(0x2009);
    for _ in 0..SAMPLES {
        let q = rng.q();
        let qd = rng.qd(QD_MAX);
        let qdd = rng.qd(QDD_MAX);
        let delta = kernels::inverse_dynamics(&q, &qd, &qdd, &payload)
            - kernels::inverse_dynamics(&q, &qd, &qdd, &p);
        let path = |t: f64| q + qd * t + qdd * (0.5 * t * t);
        let acc = five_point_second(|t| kernels::pose(&path(t), a).1, h);
        let jp = kernels::body_jacobian(&q, a)
            .fixed_rows::<3>(0)
            .into_owned();
        let expected = jp.transpose() * ((acc - g) * extra);
        let e = norm_error(&delta, &expected, 1.0);
        assert!(
            e <= 1e-9,
            "payload Δτ off by {e:e} at q = {q:?}\n{delta} vs {expected}"
        );
    }
}

#[test]
fn forward_dynamics_terms_equal_the_separate_kernels() {
    // 250 random (q, q̇) with nominal π and with π scaled entry-wise by U[0.5, 1.5]: L, J_r
    // and M equal their kernels exactly (the same expressions); the one-pass bias equals
    // c + G to ‖·‖∞ ≤ 1e-12·max(1, ‖c + G‖∞). Measured worst 5.4e-16.
    use parakin_generated::Mechanism;
    use parakin_generated::three_platform::ThreePlatform as Robot;
    let mut rng = Rng::new(0x2010);
    let mut worst = 0.0f64;
    for sample in 0..SAMPLES {
        let q = rng.q();
        let qd = rng.qd(QD_MAX);
        let p: Params = if sample % 2 == 0 {
            nominal()
        } else {
            nominal().map(|x| x * rng.uniform(0.5, 1.5))
        };
        let (qa, qda): ([f64; N], [f64; N]) = (q.into(), qd.into());
        let pa: [f64; parakin_tests::P] = p.into();
        let mut l = [0.0; parakin_tests::A];
        let mut jac = [[0.0; N]; parakin_tests::A];
        let mut mass = [[0.0; N]; N];
        let mut bias = [0.0; N];
        Robot::forward_dynamics_terms(&qa, &qda, &pa, &mut l, &mut jac, &mut mass, &mut bias);
        assert_eq!(parakin_tests::L::from(l), kernels::coordinates(&q));
        assert_eq!(
            parakin_tests::Jr::from_fn(|i, j| jac[i][j]),
            kernels::jacobian(&q)
        );
        assert_eq!(Mn::from_fn(|i, j| mass[i][j]), kernels::mass(&q, &p));
        let expected = kernels::coriolis(&q, &qd, &p) + kernels::gravity(&q, &p);
        let err = norm_error(&Q::from(bias), &expected, 1.0);
        assert!(
            err <= 1e-12,
            "bias off c + G by {err:e} at q = {q:?}, q̇ = {qd:?}"
        );
        worst = worst.max(err);
    }
    eprintln!("forward_dynamics_terms: bias − (c + G) worst {worst:e}");
}
