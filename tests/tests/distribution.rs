//! The kernel cycle's distribution on every mechanism in `model/specs/`: with the planner's
//! pivot order (partial pivoting's at home), with the natural order and with the reversed
//! one, f_nr, K_c, f_r and K_sync equal the general code's (`Distributor`'s
//! `non_redundant_and_coordination`, `minimum_norm`, `synchronous`) to 1e-13 relative at
//! seeded states across each spec's ranges — whether the fixed order stands there or the
//! factorisation pivots. The home order stands at home, and over most of the workspace;
//! the determinant bound that certifies J_nr's rank never exceeds its σ_min (by SVD).

use nalgebra::DMatrix;
use parakin_generated::Mechanism;
use parakin_kernel::MechanismVisitor;
use parakin_runtime::distribution::fixed::ordered::stands;
use parakin_runtime::{Planner, State, kernel_cycle};
use parakin_tests::Rng;

const SAMPLES: usize = 200;

/// |a − b| ≤ 1e-13·max(1, max|b|), entrywise.
fn assert_equal_to_rounding(name: &str, what: &str, a: &[f64], b: &[f64]) {
    let scale = b.iter().fold(1.0f64, |m, v| m.max(v.abs()));
    let diff = a
        .iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    assert!(
        diff <= 1e-13 * scale,
        "{name}: {what} differs by {diff:e} (scale {scale:e})"
    );
}

struct Visit;

impl MechanismVisitor for Visit {
    /// The shares of the sampled states where the home, the natural and the reversed
    /// order stood.
    type Output = [f64; 3];

    fn visit<
        M: Mechanism<N, A, P>,
        const N: usize,
        const A: usize,
        const P: usize,
        const R: usize,
    >(
        self,
    ) -> [f64; 3] {
        let home = Planner::<M, N, A, P, R>::new().expect("the spec's partition");
        let position = home.distributor.partition.position;
        let threshold = home.distributor.settings.singular_threshold;
        let mut jr_home = [[0.0; N]; A];
        M::actuator_jacobian(&M::HOME, &mut jr_home);
        assert!(
            stands(&jr_home, &position, &home.distributor.pivots, threshold),
            "{}: the home pivot order does not stand at home",
            M::NAME
        );
        let orders: [[usize; N]; 3] = [
            home.distributor.pivots,
            core::array::from_fn(|r| r),
            core::array::from_fn(|r| N - 1 - r),
        ];
        let mut rng = Rng::new(0xd157_0001);
        let (mut stood, mut regular) = ([0usize; 3], 0usize);
        for _ in 0..SAMPLES {
            let state = State {
                q: core::array::from_fn(|i| rng.uniform(M::RANGES[i][0], M::RANGES[i][1])),
                qd: core::array::from_fn(|_| rng.uniform(-0.5, 0.5)),
                qdd: core::array::from_fn(|_| rng.uniform(-1.0, 1.0)),
            };
            let mut general = parakin_runtime::KernelCycle::<N, A, R>::zeros();
            let d = &home.distributor;
            if kernel_cycle(&home, &state, &mut general).is_err() {
                // A singular sample (J_r and τ_req are written before the distribution
                // refuses): the general code must refuse it too.
                assert!(
                    d.non_redundant_and_coordination(&general.jr, &general.tau_req)
                        .is_err()
                        || d.minimum_norm(&general.jr, &general.tau_req).is_err(),
                    "{}: the kernel cycle refused a state the general code accepts",
                    M::NAME
                );
                continue;
            }
            let (f_nr, kc) = d
                .non_redundant_and_coordination(&general.jr, &general.tau_req)
                .expect("the kernel cycle accepted this J_r");
            let f_r = d.minimum_norm(&general.jr, &general.tau_req).expect("rank");
            let ksync = parakin_runtime::distribution::Distributor::<N, A, R>::synchronous(
                &kc, &home.we, &home.wu,
            )
            .expect("weights");
            regular += 1;
            // The determinant bound never exceeds σ_min(J_nr): no order certifies a threshold
            // above it.
            let j_nr = DMatrix::<f64>::from_fn(N, N, |r, c| general.jr[position[r]][c]);
            let sigma_min = j_nr.singular_values().min();
            for (count, order) in stood.iter_mut().zip(&orders) {
                *count += usize::from(stands(&general.jr, &position, order, threshold));
                assert!(
                    !stands(&general.jr, &position, order, sigma_min * (1.0 + 1e-9)),
                    "{}: the bound certifies more than σ_min = {sigma_min:e}",
                    M::NAME
                );
            }
            for order in orders {
                let mut planner = Planner::<M, N, A, P, R>::new().expect("as above");
                planner.distributor.pivots = order;
                let mut out = parakin_runtime::KernelCycle::<N, A, R>::zeros();
                kernel_cycle(&planner, &state, &mut out).expect("the same decision");
                let name = M::NAME;
                assert_equal_to_rounding(name, "f_nr", &out.f_nr, &f_nr);
                assert_equal_to_rounding(name, "K_c", out.kc.as_flattened(), kc.as_flattened());
                assert_equal_to_rounding(name, "f_r", &out.f_r, &f_r);
                assert_equal_to_rounding(
                    name,
                    "K_sync",
                    out.ksync.as_flattened(),
                    ksync.as_flattened(),
                );
            }
        }
        assert!(
            regular > SAMPLES / 2,
            "{}: {regular} regular samples",
            M::NAME
        );
        stood.map(|s| s as f64 / regular as f64)
    }
}

#[test]
fn the_fixed_size_distribution_equals_the_general_one_on_every_spec() {
    let mut pivoted = 0.0;
    for (name, [home, natural, reversed]) in parakin_tests::for_every_spec(|_| Visit) {
        eprintln!(
            "{name}: the pivot order stood at {:.0} % (home), {:.0} % (natural), {:.0} % \
             (reversed) of the states",
            100.0 * home,
            100.0 * natural,
            100.0 * reversed
        );
        assert!(home >= 0.9, "{name}: the home order stood at {home}");
        pivoted += (1.0 - natural) + (1.0 - reversed);
    }
    // The comparison covered the pivoting path too.
    assert!(pivoted > 0.0, "no order ever fell back to pivoting");
}
