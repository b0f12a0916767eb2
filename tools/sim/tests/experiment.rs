//! The experiment's invariants (issue: plant, controllers, experiment). These simulate
//! seconds of plant time; run them in release (`cargo test --release`), as the README's
//! test command does.

use parakin_runtime::{ControlConfig, Strategy};
use parakin_sim::experiment::{Metrics, RunOptions, Scenario, run_reference};
use parakin_sim::plant::Integrator;

fn options(end: f64, noise: bool) -> RunOptions {
    RunOptions {
        end,
        noise,
        ..RunOptions::default()
    }
}

/// The bound on the drive error peak (N; N·m for #5) over the first quarter cycle with
/// noise, 2.5× what each strategy measured (synthesised gains, seed 1).
fn quarter_cycle_bound(scenario: Scenario, strategy: Strategy) -> f64 {
    match (scenario.name, strategy) {
        // Noise and the drivetrains' transients only: measured 0.076–0.104 N (such
        // noise-level figures move by up to ~25 % on a rounding-level change,
        // docs/experiment.md; well inside the margin).
        ("nominal", _) => 0.25,
        // The identified plant leaves the noise level too: measured 0.087 N.
        (_, Strategy::IdentifiedModel) => 0.25,
        // Coordination moves the position drives' unplanned load onto the redundant ones:
        // measured 12.2 and 12.1 N.
        (_, Strategy::SynchronousCoordination | Strategy::NnSynchronousCoordination) => 30.0,
        // The baseline and the force loops carry the unmodelled masses and friction on the
        // position drives: measured 32.0, 32.4 and 31.4 N.
        _ => 80.0,
    }
}

#[test]
fn every_controller_tracks_the_swing_in_both_scenarios() {
    // Over the first quarter cycle (the fastest lateral motion), with noise: every strategy
    // stays finite and keeps the drive error peak within 2.5× of what it measured
    // (`quarter_cycle_bound`), far below the force limits (1000 N, 60 N·m) too.
    for scenario in [Scenario::NOMINAL, Scenario::MISMATCH] {
        for strategy in Strategy::ALL {
            let r = run_reference(
                strategy,
                scenario,
                ControlConfig::default(),
                &options(4.0, true),
            )
            .unwrap_or_else(|e| panic!("{} / {}: {e}", scenario.name, strategy.key()));
            assert!(r.diverged.is_none(), "{:?}", r.diverged);
            let m = r.metrics;
            let bound = quarter_cycle_bound(scenario, strategy);
            assert!(
                m.drive_error_peak.is_finite() && m.drive_error_peak < bound,
                "{} / {}: drive error peak {} (bound {bound})",
                scenario.name,
                strategy.key(),
                m.drive_error_peak
            );
        }
    }
}

#[test]
fn closing_the_force_loop_lowers_the_internal_force_error() {
    // Noise off, plant = model, one full cycle: the force loop must take at least 10 % off
    // the baseline's internal force error peak and 20 % off its RMS (measured: 75.4 % and
    // 66.6 % of the baseline's, 0.0204 N against 0.0270 N and 0.00176 N against 0.00264 N;
    // noise off, these figures move by < 1 % with the integration step, tested below).
    let opts = options(16.0, false);
    let run = |s| run_reference(s, Scenario::NOMINAL, ControlConfig::default(), &opts).unwrap();
    let base = run(Strategy::ForcePositionHybrid).metrics;
    let active = run(Strategy::ActiveInternalForce).metrics;
    let peak = active.internal_force_error_peak / base.internal_force_error_peak;
    let rms = active.internal_force_error_rms / base.internal_force_error_rms;
    assert!(
        peak < 0.9,
        "active {} vs baseline {}: {:.1} % of the peak",
        active.internal_force_error_peak,
        base.internal_force_error_peak,
        100.0 * peak
    );
    assert!(rms < 0.8, "active leaves {:.1} % of the RMS", 100.0 * rms);
}

#[test]
fn coordination_lowers_the_drive_error() {
    // Noise off, plant = model, one full cycle: coordination must take at least 10 % off the
    // baseline's all-drive error peak and 20 % off its RMS (measured: 74.5 % and 67.0 %,
    // 0.0439 N against 0.0590 N and 0.00229 N against 0.00342 N). Most of that is the force
    // loop strategy 3 runs too (active_internal_force alone: 76.4 % and 67.4 %; with the
    // coordination switched off this test still passes): here the plan is the plant's and
    // there is little load to move. What the coordination itself does is asserted in
    // `mismatch` (tests/coordination.rs, and the quarter-cycle bounds above).
    let opts = options(16.0, false);
    let run = |s| run_reference(s, Scenario::NOMINAL, ControlConfig::default(), &opts).unwrap();
    let base = run(Strategy::ForcePositionHybrid).metrics;
    let sync = run(Strategy::SynchronousCoordination).metrics;
    let peak = sync.drive_error_peak / base.drive_error_peak;
    let rms = sync.drive_error_rms / base.drive_error_rms;
    assert!(
        peak < 0.9,
        "coordination {} vs baseline {}: {:.1} % of the peak",
        sync.drive_error_peak,
        base.drive_error_peak,
        100.0 * peak
    );
    assert!(
        rms < 0.8,
        "coordination leaves {:.1} % of the RMS",
        100.0 * rms
    );
}

#[test]
fn network_weights_stay_bounded_over_ten_cycles() {
    // 10 cycles of 16 s with noise in the mismatch scenario: the weights start in
    // [−0.5, 0.5] and must stay within a bound that rules out drift, |w| < 3 (measured
    // max |w| 1.16 for nn_active_internal_force, 0.80 for nn_synchronous_coordination;
    // after one cycle 0.51 and 0.69), and the learning must not wear the tracking down: the
    // drive error peak over the 10 cycles stays within 10 % of the first cycle's (measured:
    // equal, 33.9 N and 12.7 N, both reached in the first cycle).
    let ten = RunOptions {
        end: 160.0,
        record_every: 1000,
        ..RunOptions::default()
    };
    let one = RunOptions {
        end: 16.0,
        record_every: 1000,
        ..RunOptions::default()
    };
    for strategy in [
        Strategy::NnActiveInternalForce,
        Strategy::NnSynchronousCoordination,
    ] {
        let run = |o: &RunOptions| {
            let r =
                run_reference(strategy, Scenario::MISMATCH, ControlConfig::default(), o).unwrap();
            assert!(r.diverged.is_none(), "{}: {:?}", strategy.key(), r.diverged);
            r.metrics
        };
        let (m, first) = (run(&ten), run(&one));
        let w = m.max_abs_weight;
        assert!(
            w.is_finite() && w < 3.0,
            "{}: max |w| = {w}",
            strategy.key()
        );
        assert!(
            m.drive_error_peak <= 1.1 * first.drive_error_peak,
            "{}: drive error peak {} over 10 cycles, {} over the first",
            strategy.key(),
            m.drive_error_peak,
            first.drive_error_peak
        );
    }
}

/// The reported figures of one run of `strategy` in `scenario` with `options` (default
/// control configuration).
fn metrics(strategy: Strategy, scenario: Scenario, options: &RunOptions) -> Metrics {
    run_reference(strategy, scenario, ControlConfig::default(), options)
        .unwrap()
        .metrics
}

/// The four reported figures of `a` beside those of `b`: internal force and drive error,
/// peak and RMS.
fn paired_figures(a: &Metrics, b: &Metrics) -> [(f64, f64); 4] {
    [
        (a.internal_force_error_peak, b.internal_force_error_peak),
        (a.internal_force_error_rms, b.internal_force_error_rms),
        (a.drive_error_peak, b.drive_error_peak),
        (a.drive_error_rms, b.drive_error_rms),
    ]
}

/// Runs `strategies` in `scenario` with 10 and 20 RK4 substeps per period and asserts
/// that each reported figure moves by less than `bound` (relative); returns the largest
/// move.
fn assert_halving_the_step_moves_every_figure_below(
    strategies: &[Strategy],
    scenario: Scenario,
    noise: bool,
    bound: f64,
) -> f64 {
    let mut worst = 0.0f64;
    for &strategy in strategies {
        let coarse = RunOptions {
            substeps: 10,
            integrator: Integrator::Rk4,
            noise,
            ..RunOptions::default()
        };
        let fine = RunOptions {
            substeps: 20,
            ..coarse
        };
        let (a, b) = (
            metrics(strategy, scenario, &coarse),
            metrics(strategy, scenario, &fine),
        );
        for (x, y) in paired_figures(&a, &b) {
            worst = worst.max((x - y).abs() / y.abs());
            assert!(
                (x - y).abs() < bound * y.abs(),
                "{} / {}: {x} vs {y}",
                scenario.name,
                strategy.key()
            );
        }
    }
    worst
}

#[test]
fn halving_the_integration_step_moves_every_figure_by_less_than_one_percent() {
    // Every reported figure, every strategy, both scenarios, one full cycle, 0.1 ms against
    // 0.05 ms RK4 steps, with sensor noise and encoder quantisation off: with them on, a
    // rounding-level change of the state can flip an encoder count, and the noise-level
    // figures of `nominal` then move by a few per cent for any change of the step (10, 20,
    // 40 substeps alike) — sensitivity, not integration error.
    for scenario in [Scenario::NOMINAL, Scenario::MISMATCH] {
        assert_halving_the_step_moves_every_figure_below(&Strategy::ALL, scenario, false, 0.01);
    }
}

#[test]
fn the_multirate_default_gives_every_figure_within_half_a_percent_of_rk4() {
    // Issue 22's accuracy contract, noise off (with it on, see above, any change of the
    // step moves the noise-level figures by more): every reported figure of every strategy
    // in both scenarios from the default plant (multirate, 4 substeps) against RK4 at
    // 0.1 ms.
    let reference = RunOptions {
        substeps: 10,
        integrator: Integrator::Rk4,
        noise: false,
        ..RunOptions::default()
    };
    let default = RunOptions {
        noise: false,
        ..RunOptions::default()
    };
    assert_eq!(default.integrator, Integrator::Multirate);
    let mut worst = 0.0f64;
    for scenario in [Scenario::NOMINAL, Scenario::MISMATCH] {
        for strategy in Strategy::ALL {
            let (a, b) = (
                metrics(strategy, scenario, &default),
                metrics(strategy, scenario, &reference),
            );
            for (x, y) in paired_figures(&a, &b) {
                let deviation = (x - y).abs() / y.abs();
                worst = worst.max(deviation);
                assert!(
                    deviation < 0.005,
                    "{} / {}: {x} vs {y}",
                    scenario.name,
                    strategy.key()
                );
            }
        }
    }
    eprintln!("largest relative deviation {worst:.2e}");
}

#[test]
fn with_noise_the_mismatch_figures_converge_too() {
    // The paper's strategies' mismatch figures are above the noise level; with noise on
    // they too move by < 2 % (measured: 1.2 %, the network PID's internal peak, 19 % of
    // the baseline's since the friction transfer; the others ≤ 0.33 % before it). Not
    // `identified_model`'s: its mismatch figures are at the noise level, as everyone's are
    // in `nominal` (measured: 8 % between 10 and 20 substeps).
    let worst = assert_halving_the_step_moves_every_figure_below(
        &Strategy::PAPER,
        Scenario::MISMATCH,
        true,
        0.02,
    );
    eprintln!("largest move with noise: {:.3} %", 100.0 * worst);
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
    // planned and fed forward with, leaves less than 10 % of each of the best feedback
    // strategy's errors on the nominal model (measured: internal force peak 0.065 N against
    // 1.80 N, 3.6 %; its RMS 0.0142 N against 0.267 N, 5.3 %; drive error peak 0.106 N
    // against 32.4 N, 0.33 %; its RMS 0.0186 N against 15.7 N, 0.12 %: the margin is ≥ 1.9×).
    let opts = options(16.0, true);
    let run = |s| run_reference(s, Scenario::MISMATCH, ControlConfig::default(), &opts).unwrap();
    let active = run(Strategy::ActiveInternalForce).metrics;
    let identified = run(Strategy::IdentifiedModel).metrics;
    for (what, i, a) in [
        (
            "internal force peak",
            identified.internal_force_error_peak,
            active.internal_force_error_peak,
        ),
        (
            "internal force RMS",
            identified.internal_force_error_rms,
            active.internal_force_error_rms,
        ),
        (
            "drive peak",
            identified.drive_error_peak,
            active.drive_error_peak,
        ),
        (
            "drive RMS",
            identified.drive_error_rms,
            active.drive_error_rms,
        ),
    ] {
        assert!(
            i < 0.1 * a,
            "{what}: identified {i} vs active {a} ({:.2} %)",
            100.0 * i / a
        );
    }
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
