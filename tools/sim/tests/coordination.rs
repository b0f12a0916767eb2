//! The coordination's claims, each with a stated margin: the least-squares floor of the
//! drive error is what it says, and in the mismatch plant the synthesised strategies and
//! the identified model relieve the drives by the figures the docs report.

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
    // The reference robot, mismatch, noise on (seed 1), one cycle, synthesised gains: what
    // docs/control.md's table and docs/experiment.md claim, each against the baseline
    // (force_position_hybrid: internal force error peak 6.11 N, RMS 5.61 N; all-drive error
    // peak 34.5 N, RMS 17.3 N), with the margin over the measured ratio:
    // - active_internal_force leaves < 20 % of the internal RMS (measured 4.8 %, ×4.2);
    // - synchronous_coordination leaves < 80 % of the all-drive peak and RMS (measured
    //   64.3 % and 59.6 %, ×1.24 and ×1.34), with the redundant drives' internal peak under
    //   150 % of the baseline's (measured 99.4 %, ×1.5): it relieves the position drives
    //   without concentrating their excess on the redundant ones;
    // - identified_model removes nearly all of both: < 2 % of the internal peak and 0.5 %
    //   of its RMS, < 0.6 % of the all-drive peak and 0.25 % of its RMS (measured 1.06 %,
    //   0.25 %, 0.31 %, 0.11 %: the noise level, ×1.9, ×2.0, ×1.9, ×2.3).
    let base = mismatch(Strategy::ForcePositionHybrid);
    let active = mismatch(Strategy::ActiveInternalForce);
    let coordinated = mismatch(Strategy::SynchronousCoordination);
    let identified = mismatch(Strategy::IdentifiedModel);
    let internal = active.internal_force_error_rms / base.internal_force_error_rms;
    assert!(
        internal < 0.2,
        "AIFR: {:.1} % of the internal RMS",
        100.0 * internal
    );
    let peak = coordinated.drive_error_peak / base.drive_error_peak;
    let rms = coordinated.drive_error_rms / base.drive_error_rms;
    assert!(
        peak < 0.8 && rms < 0.8,
        "coordination: {peak:.3} of the peak, {rms:.3} of the RMS"
    );
    let redundant = coordinated.internal_force_error_peak / base.internal_force_error_peak;
    assert!(
        redundant < 1.5,
        "coordination: {:.1} % of the internal peak",
        100.0 * redundant
    );
    for (what, ratio, bound) in [
        (
            "internal peak",
            identified.internal_force_error_peak / base.internal_force_error_peak,
            0.02,
        ),
        (
            "internal RMS",
            identified.internal_force_error_rms / base.internal_force_error_rms,
            0.005,
        ),
        (
            "drive peak",
            identified.drive_error_peak / base.drive_error_peak,
            0.006,
        ),
        (
            "drive RMS",
            identified.drive_error_rms / base.drive_error_rms,
            0.0025,
        ),
    ] {
        assert!(
            ratio < bound,
            "identified model: {:.2} % of the baseline's {what} (bound {:.2} %)",
            100.0 * ratio,
            100.0 * bound
        );
    }
    // The floor bounds every strategy from below.
    for m in [base, active, coordinated, identified] {
        assert!(m.drive_error_floor_rms <= m.drive_error_rms, "{m:?}");
        assert!(
            m.drive_error_floor_peak <= m.drive_error_peak + 1e-12,
            "{m:?}"
        );
    }
}
