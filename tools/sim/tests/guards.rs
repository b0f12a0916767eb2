//! The guards in the closed loop: silent in the paper's runs.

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
