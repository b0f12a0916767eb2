//! The experiment's invariants (issue: plant, controllers, experiment). These simulate
//! seconds of plant time; run them in release (`cargo test --release`), as the README's
//! test command does.

use parakin_runtime::{ControlConfig, Strategy};
use parakin_sim::experiment::{RunOptions, Scenario, run_reference};

fn options(end: f64, noise: bool) -> RunOptions {
    RunOptions {
        end,
        noise,
        ..RunOptions::default()
    }
}

#[test]
fn every_controller_tracks_the_swing_in_both_scenarios() {
    // Over the first quarter cycle (the fastest lateral motion), with noise: every strategy
    // stays finite and keeps the drive error far below the force limits (1000 N, 60 N·m).
    for scenario in [Scenario::NOMINAL, Scenario::MISMATCH] {
        for strategy in Strategy::ALL {
            let r = run_reference(
                strategy,
                scenario,
                ControlConfig::default(),
                &options(4.0, true),
            )
            .unwrap_or_else(|e| panic!("{} / {}: {e}", scenario.name, strategy.key()));
            let m = r.metrics;
            assert!(
                m.drive_error_peak.is_finite() && m.drive_error_peak < 100.0,
                "{} / {}: drive error peak {}",
                scenario.name,
                strategy.key(),
                m.drive_error_peak
            );
        }
    }
}

#[test]
fn closing_the_force_loop_lowers_the_internal_force_error() {
    // Noise off, plant = model, one full cycle.
    let opts = options(16.0, false);
    let run = |s| run_reference(s, Scenario::NOMINAL, ControlConfig::default(), &opts).unwrap();
    let base = run(Strategy::ForcePositionHybrid).metrics;
    let active = run(Strategy::ActiveInternalForce).metrics;
    assert!(
        active.internal_force_error_peak < base.internal_force_error_peak,
        "active {} vs baseline {}",
        active.internal_force_error_peak,
        base.internal_force_error_peak
    );
    assert!(active.internal_force_error_rms < base.internal_force_error_rms);
}

#[test]
fn coordination_lowers_the_drive_error() {
    let opts = options(16.0, false);
    let run = |s| run_reference(s, Scenario::NOMINAL, ControlConfig::default(), &opts).unwrap();
    let base = run(Strategy::ForcePositionHybrid).metrics;
    let sync = run(Strategy::SynchronousCoordination).metrics;
    assert!(
        sync.drive_error_peak < base.drive_error_peak,
        "coordination {} vs baseline {}",
        sync.drive_error_peak,
        base.drive_error_peak
    );
}

#[test]
fn network_weights_stay_bounded_over_ten_cycles() {
    // 10 cycles of 16 s with noise in the mismatch scenario: the weights start in
    // [−0.5, 0.5] and must stay within a bound that rules out drift (|w| < 10).
    let opts = RunOptions {
        end: 160.0,
        record_every: 1000,
        ..RunOptions::default()
    };
    for strategy in [
        Strategy::NnActiveInternalForce,
        Strategy::NnSynchronousCoordination,
    ] {
        let r = run_reference(
            strategy,
            Scenario::MISMATCH,
            ControlConfig::default(),
            &opts,
        )
        .unwrap();
        let w = r.metrics.max_abs_weight;
        assert!(
            w.is_finite() && w < 10.0,
            "{}: max |w| = {w}",
            strategy.key()
        );
        assert!(r.metrics.drive_error_peak < 100.0);
    }
}

/// Runs `strategies` in `scenario` with 10 and 20 RK4 substeps per period and asserts
/// that each reported figure moves by less than 1 %.
fn assert_halving_the_step_moves_every_figure_below_one_percent(
    strategies: &[Strategy],
    scenario: Scenario,
    noise: bool,
) {
    for &strategy in strategies {
        let coarse = RunOptions {
            substeps: 10,
            noise,
            ..RunOptions::default()
        };
        let fine = RunOptions {
            substeps: 20,
            ..coarse
        };
        let run = |o: &RunOptions| {
            run_reference(strategy, scenario, ControlConfig::default(), o)
                .unwrap()
                .metrics
        };
        let (a, b) = (run(&coarse), run(&fine));
        for (x, y) in [
            (a.internal_force_error_peak, b.internal_force_error_peak),
            (a.internal_force_error_rms, b.internal_force_error_rms),
            (a.drive_error_peak, b.drive_error_peak),
            (a.drive_error_rms, b.drive_error_rms),
        ] {
            assert!(
                (x - y).abs() < 0.01 * y.abs(),
                "{} / {}: {x} vs {y}",
                scenario.name,
                strategy.key()
            );
        }
    }
}

#[test]
fn halving_the_integration_step_moves_every_figure_by_less_than_one_percent() {
    // Every reported figure, every strategy, both scenarios, one full cycle, 0.1 ms against
    // 0.05 ms RK4 steps, with sensor noise and encoder quantisation off: with them on, a
    // rounding-level change of the state can flip an encoder count, and the noise-level
    // figures of `nominal` then move by a few per cent for any change of the step (10, 20,
    // 40 substeps alike) — sensitivity, not integration error.
    for scenario in [Scenario::NOMINAL, Scenario::MISMATCH] {
        assert_halving_the_step_moves_every_figure_below_one_percent(
            &Strategy::ALL,
            scenario,
            false,
        );
    }
}

#[test]
fn with_noise_the_mismatch_figures_converge_too() {
    // The paper's strategies' mismatch figures are well above the noise level; with noise
    // on they too move by < 1 % (measured: ≤ 0.33 %). Not `identified_model`'s: its
    // mismatch figures are at the noise level, as everyone's are in `nominal` (measured:
    // 8 % between 10 and 20 substeps).
    assert_halving_the_step_moves_every_figure_below_one_percent(
        &Strategy::PAPER,
        Scenario::MISMATCH,
        true,
    );
}

#[test]
fn the_same_run_gives_the_same_numbers() {
    let opts = options(2.0, true);
    let a = run_reference(
        Strategy::NnSynchronousCoordination,
        Scenario::MISMATCH,
        ControlConfig::default(),
        &opts,
    )
    .unwrap();
    let b = run_reference(
        Strategy::NnSynchronousCoordination,
        Scenario::MISMATCH,
        ControlConfig::default(),
        &opts,
    )
    .unwrap();
    assert_eq!(a, b);
}

#[test]
fn the_identified_model_beats_active_internal_force_regulation_in_mismatch() {
    // With the reference noise, one full cycle: the plant identified from its sensors, then
    // planned and fed forward with, leaves less of both errors than the best feedback
    // strategy on the nominal model (measured 0.070 N and 0.118 N against 3.40 N and
    // 32.8 N).
    let opts = options(16.0, true);
    let run = |s| run_reference(s, Scenario::MISMATCH, ControlConfig::default(), &opts).unwrap();
    let active = run(Strategy::ActiveInternalForce).metrics;
    let identified = run(Strategy::IdentifiedModel).metrics;
    assert!(
        identified.internal_force_error_peak < active.internal_force_error_peak,
        "internal force: identified {} vs active {}",
        identified.internal_force_error_peak,
        active.internal_force_error_peak
    );
    assert!(
        identified.drive_error_peak < active.drive_error_peak,
        "drive: identified {} vs active {}",
        identified.drive_error_peak,
        active.drive_error_peak
    );
    assert!(identified.internal_force_error_rms < active.internal_force_error_rms);
    assert!(identified.drive_error_rms < active.drive_error_rms);
}

#[test]
fn a_run_whose_loop_goes_unstable_is_reported_as_diverged_with_its_time_and_reason() {
    // A plant a million times lighter than the controllers believe: the planned forces fling
    // it off within milliseconds.
    let scenario = Scenario {
        name: "featherweight",
        mass_scale: 1e-6,
        ..Scenario::NOMINAL
    };
    let opts = options(2.0, false);
    let r = run_reference(
        Strategy::ForcePositionHybrid,
        scenario,
        ControlConfig::default(),
        &opts,
    )
    .expect("a divergence is a result, not an error");
    let d = r.diverged.expect("the loop diverges");
    assert!(d.t > opts.start && d.t <= opts.end, "{d:?}");
    assert!(
        d.reason.starts_with("plant:") || d.reason.starts_with("plan:"),
        "{d:?}"
    );
}

#[test]
fn the_synthesised_gains_track_the_swing_within_a_fraction_of_the_ranges() {
    // Nominal, noise on: the baseline's tracking error of every coordinate stays under 2 %
    // of its range span (the reference robot's ranges: β, φ, ψ, θ in rad, s in m).
    let spans = [0.4, 0.4, 0.08, 0.4, 0.6];
    let r = run_reference(
        Strategy::ForcePositionHybrid,
        Scenario::NOMINAL,
        ControlConfig::default(),
        &options(16.0, true),
    )
    .expect("the baseline runs");
    assert!(r.diverged.is_none());
    assert_eq!(r.tracking.peak.len(), 5);
    for (i, (peak, span)) in r.tracking.peak.iter().zip(spans).enumerate() {
        assert!(
            *peak > 0.0 && *peak < 0.02 * span,
            "coordinate {i}: peak tracking error {peak} against a span of {span}"
        );
    }
    assert_eq!(r.guards.command_saturated, 0);
}
