//! The guards in the closed loop: silent in the paper's runs, and each injected fault of the
//! `faults` scenario handled by its guard with every figure finite.

use parakin_runtime::{ControlConfig, Strategy};
use parakin_sim::experiment::{RunOptions, Scenario, run_reference};

#[test]
fn no_guard_acts_in_the_nominal_and_mismatch_runs() {
    // The full cycle with noise, as `parakin paper` runs it: every count is zero, and the
    // largest accepted change of a force reading stays well inside the spike bound
    // (30 σ), so the guards leave the paper's figures untouched.
    for scenario in [Scenario::NOMINAL, Scenario::MISMATCH] {
        for strategy in Strategy::ALL {
            let r = run_reference(
                strategy,
                scenario,
                ControlConfig::default(),
                &RunOptions::default(),
            )
            .unwrap_or_else(|e| panic!("{} / {}: {e}", scenario.name, strategy.key()));
            assert_eq!(
                r.guards.total(),
                0,
                "{} / {}: {:?}",
                scenario.name,
                strategy.key(),
                r.guards
            );
            // Measured: ≤ 5.5 σ_eff in every run (bound 25).
            assert!(
                r.peak_innovation > 0.0 && r.peak_innovation < 10.0,
                "{} / {}: peak innovation {}",
                scenario.name,
                strategy.key(),
                r.peak_innovation
            );
        }
    }
}

#[test]
fn every_injected_fault_is_handled_by_its_guard_and_every_figure_stays_finite() {
    // The faults scenario to t = 10 s (all injections are before 9.01 s).
    let opts = RunOptions {
        end: 10.0,
        ..RunOptions::default()
    };
    for strategy in Strategy::ALL {
        let r = run_reference(strategy, Scenario::FAULTS, ControlConfig::default(), &opts)
            .unwrap_or_else(|e| panic!("{}: {e}", strategy.key()));
        let (g, injected, handled, m) = (r.guards, r.injected, r.handled, r.metrics);
        let key = strategy.key();
        // Everything of the schedule was injected ...
        assert_eq!(
            (
                injected.nan,
                injected.spike,
                injected.dropout,
                injected.over_limit
            ),
            (3, 3, 50, 1),
            "{key}"
        );
        // ... and each injection counted by its own guard in the period it was injected.
        assert_eq!(handled, injected, "{key}: {g:?}");
        assert_eq!(g.non_finite_measurement, 3, "{key}");
        assert_eq!(g.stale_measurement, 50, "{key}");
        assert!(g.spike >= 3 && g.command_saturated >= 1, "{key}: {g:?}");
        for v in [
            m.internal_force_error_peak,
            m.internal_force_error_rms,
            m.drive_error_peak,
            m.drive_error_rms,
            m.max_abs_weight,
        ] {
            assert!(v.is_finite(), "{key}: {m:?}");
        }
        // The one-period request of twice the limit is held at the limit: the error stays
        // far below it (1000 N).
        assert!(m.drive_error_peak < 200.0, "{key}: {m:?}");
        assert!(
            r.series.error.iter().flatten().all(|e| e.is_finite()),
            "{key}"
        );
    }
    // Before the over-limit request (9.0 s) the only spikes are the three injected: the
    // others come from the readings' real jumps after that request.
    let before = RunOptions {
        end: 8.9,
        ..RunOptions::default()
    };
    let r = run_reference(
        Strategy::ActiveInternalForce,
        Scenario::FAULTS,
        ControlConfig::default(),
        &before,
    )
    .expect("runs");
    assert_eq!(r.guards.spike, 3, "{:?}", r.guards);
}
