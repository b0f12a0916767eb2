//! The coordination's claims, each with a stated margin: the least-squares floor of the
//! drive error is what it says, and in the mismatch plant the synthesised strategies
//! relieve the drives by the figures the docs report.

use parakin_generated::{MECHANISMS, visit_mechanism};
use parakin_kernel::{Mechanism, MechanismVisitor};
use parakin_runtime::{ControlConfig, Strategy};
use parakin_sim::experiment::{Metrics, RunOptions, Scenario, drive_error_floor, run_reference};

/// Checks the floor P·e at seeded poses near home with seeded errors e.
struct FloorCheck;

impl MechanismVisitor for FloorCheck {
    type Output = ();

    fn visit<
        M: Mechanism<N, A, P>,
        const N: usize,
        const A: usize,
        const P: usize,
        const R: usize,
    >(
        self,
    ) {
        let mut state = 0x9e37_79b9_7f4a_7c15_u64 ^ M::NAME.len() as u64;
        let mut draw = move || {
            // xorshift64*: a seeded draw in [−1, 1).
            state ^= state >> 12;
            state ^= state << 25;
            state ^= state >> 27;
            (state.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        };
        for _ in 0..20 {
            let mut q = M::HOME;
            for x in q.iter_mut() {
                *x += 0.02 * draw();
            }
            let e: [f64; A] = core::array::from_fn(|_| 10.0 * draw());
            let floor = drive_error_floor::<M, N, A, P>(&q, &e).expect("a regular pose");
            let mut jacobian = [[0.0; N]; A];
            M::actuator_jacobian(&q, &mut jacobian);
            // The rest e − P·e is an internal force: J_rᵀ·(e − P·e) = 0 …
            for j in 0..N {
                let column = jacobian.iter().map(|row| row[j]);
                let generalised: f64 = column
                    .clone()
                    .zip(&e)
                    .zip(&floor)
                    .map(|((c, x), f)| c * (x - f))
                    .sum();
                let scale: f64 = column.zip(&e).map(|(c, x)| (c * x).abs()).sum();
                assert!(
                    generalised.abs() <= 1e-9 * scale.max(1e-12),
                    "{}: J_rᵀ·(e − P·e) = {generalised} in coordinate {j}",
                    M::NAME
                );
            }
            // … orthogonal to the floor, so that the floor is the smallest error with the
            // same generalised force.
            let cross: f64 = floor.iter().zip(&e).map(|(f, x)| f * (x - f)).sum();
            let norm: f64 = e.iter().map(|x| x * x).sum();
            assert!(
                cross.abs() <= 1e-9 * norm,
                "{}: P·e·(e − P·e) = {cross}",
                M::NAME
            );
        }
    }
}

#[test]
fn the_floor_is_the_part_of_the_error_no_internal_force_removes() {
    for name in MECHANISMS {
        visit_mechanism(name, FloorCheck).unwrap();
    }
}

fn mismatch(strategy: Strategy) -> Metrics {
    let r = run_reference(
        strategy,
        Scenario::MISMATCH,
        ControlConfig::default(),
        &RunOptions::default(),
    )
    .unwrap();
    assert!(r.diverged.is_none(), "{}: {:?}", strategy.key(), r.diverged);
    r.metrics
}

#[test]
fn in_mismatch_the_synthesised_strategies_relieve_the_drives() {
    // The reference robot, mismatch, noise on, one cycle, synthesised gains. Measured
    // (docs/control.md): AIFR leaves 10 % of the baseline's internal RMS, coordination 39 %
    // of the all-drive peak and 38 % of its RMS; the bounds leave a margin of ×2.5 and
    // ×1.5.
    let base = mismatch(Strategy::ForcePositionHybrid);
    let active = mismatch(Strategy::ActiveInternalForce);
    let coordinated = mismatch(Strategy::SynchronousCoordination);
    let internal = active.internal_force_error_rms / base.internal_force_error_rms;
    assert!(
        internal < 0.25,
        "AIFR: {:.1} % of the internal RMS",
        100.0 * internal
    );
    let peak = coordinated.drive_error_peak / base.drive_error_peak;
    let rms = coordinated.drive_error_rms / base.drive_error_rms;
    assert!(
        peak < 0.6 && rms < 0.6,
        "coordination: {peak:.3} of the peak, {rms:.3} of the RMS"
    );
    // The floor bounds every strategy from below.
    for m in [base, active, coordinated] {
        assert!(m.drive_error_floor_rms <= m.drive_error_rms, "{m:?}");
        assert!(
            m.drive_error_floor_peak <= m.drive_error_peak + 1e-12,
            "{m:?}"
        );
    }
}
