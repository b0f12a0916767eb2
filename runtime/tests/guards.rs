//! Each runtime guard on its own, on the reference robot's compiled kernels with no plant:
//! the controllers, the planner and forward kinematics fed what a misbehaving machine
//! gives.

use parakin_generated::three_platform::{ACTUATORS, DOF, PARAMETERS, REDUNDANT, ThreePlatform};
use parakin_runtime::{
    ControlConfig, Controller, DriveSet, FkError, FkGuard, FkOptions, ForwardKinematics,
    GuardConfig, HybridController, Measurement, Mechanism, Plan, PlanGuard, Planner, State,
    Strategy,
};

type Robot = ThreePlatform;
type Control = HybridController<DOF, ACTUATORS, REDUNDANT>;
const DT: f64 = 1e-3;

fn planner() -> Planner<Robot, DOF, ACTUATORS, PARAMETERS, REDUNDANT> {
    Planner::new().expect("the reference robot's roles give a square J_nr")
}

fn drives() -> DriveSet<ACTUATORS> {
    DriveSet::of::<Robot, DOF, PARAMETERS>().expect("the spec's drives are valid")
}

fn plan() -> Plan<DOF, ACTUATORS, REDUNDANT> {
    planner()
        .plan(&State::at_rest(Robot::HOME))
        .expect("plans at home")
}

/// Noisy force readings (σ = 0.02 N) around the plan, seeded: the screen's noise model.
fn noisy(
    plan: &Plan<DOF, ACTUATORS, REDUNDANT>,
    drives: &DriveSet<ACTUATORS>,
    k: usize,
) -> Measurement<ACTUATORS> {
    let mut m = plan.ideal_measurement(drives, k as f64 * DT);
    let mut rng = parakin_runtime::SplitMix64::new(k as u64 + 1);
    for f in &mut m.force {
        *f += 0.02 * rng.gaussian();
    }
    m
}

/// A controller with the spike check on the force readings (σ = 0.02 N, a short warm-up).
fn screened(strategy: Strategy, drives: &DriveSet<ACTUATORS>) -> Control {
    let mut guards = GuardConfig::for_drives(drives);
    guards.force_sigma = [0.02; ACTUATORS];
    guards.spike_warm_up = 20;
    Control::new(strategy, ControlConfig::default(), drives, &Robot::ROLES)
        .expect("the reference robot's roles fit")
        .with_guards(guards)
}

fn finite(torques: &[f64; ACTUATORS]) -> bool {
    torques.iter().all(|t| t.is_finite())
}

#[test]
fn a_non_finite_reading_holds_the_drives_last_safe_command_and_is_counted() {
    let (plan, drives) = (plan(), drives());
    for strategy in Strategy::ALL {
        let mut c = screened(strategy, &drives);
        let mut last = [0.0; ACTUATORS];
        for k in 0..50 {
            last = c.update(&plan, &noisy(&plan, &drives, k), DT);
        }
        for (k, (channel, drive)) in [(0, 0), (1, 2), (2, 5)].into_iter().enumerate() {
            let mut m = noisy(&plan, &drives, 50 + k);
            let slot = match channel {
                0 => &mut m.position[drive],
                1 => &mut m.velocity[drive],
                _ => &mut m.force[drive],
            };
            *slot = if channel == 1 {
                f64::INFINITY
            } else {
                f64::NAN
            };
            let t = c.update(&plan, &m, DT);
            assert!(finite(&t), "{}: {t:?}", strategy.key());
            // At rest on the plan the feed-forward does not move: the held command is the
            // last one.
            assert_eq!(t[drive], last[drive], "{}", strategy.key());
            last = t;
        }
        assert_eq!(
            c.guard_counts().non_finite_measurement,
            3,
            "{}",
            strategy.key()
        );
        assert_eq!(c.guard_counts().total(), 3, "{:?}", c.guard_counts());
    }
}

#[test]
fn a_spike_of_100_sigma_is_rejected_and_counted_and_noise_is_not() {
    let (plan, drives) = (plan(), drives());
    for strategy in Strategy::ALL {
        let mut c = screened(strategy, &drives);
        for k in 0..400 {
            c.update(&plan, &noisy(&plan, &drives, k), DT);
        }
        assert_eq!(
            c.guard_counts().total(),
            0,
            "noise alone: {:?}",
            c.guard_counts()
        );
        let last = c.update(&plan, &noisy(&plan, &drives, 400), DT);
        let mut m = noisy(&plan, &drives, 401);
        m.force[6] += 100.0 * 0.02;
        let t = c.update(&plan, &m, DT);
        assert_eq!(c.guard_counts().spike, 1, "{}", strategy.key());
        assert_eq!(t[6], last[6], "{}: the spiking drive holds", strategy.key());
        // The next sample is clean again and accepted.
        c.update(&plan, &noisy(&plan, &drives, 402), DT);
        assert_eq!(c.guard_counts().total(), 1, "{:?}", c.guard_counts());
    }
}

#[test]
fn a_frozen_noisy_reading_is_stale_and_counted() {
    let (plan, drives) = (plan(), drives());
    let mut c = screened(Strategy::ActiveInternalForce, &drives);
    let mut m = noisy(&plan, &drives, 0);
    for k in 0..30 {
        m = noisy(&plan, &drives, k);
        c.update(&plan, &m, DT);
    }
    for k in 30..80 {
        let mut frozen = noisy(&plan, &drives, k);
        frozen.force[5] = m.force[5];
        assert!(finite(&c.update(&plan, &frozen, DT)));
    }
    assert_eq!(
        c.guard_counts().stale_measurement,
        50,
        "{:?}",
        c.guard_counts()
    );
    // Without a noise model (the default σ = ∞) a repeat is normal: nothing is counted.
    let mut plain = Control::new(
        Strategy::ActiveInternalForce,
        ControlConfig::default(),
        &drives,
        &Robot::ROLES,
    )
    .expect("the reference robot's roles fit");
    for k in 0..10 {
        plain.update(&plan, &plan.ideal_measurement(&drives, k as f64 * DT), DT);
    }
    assert_eq!(plain.guard_counts().total(), 0);
}

#[test]
fn torque_limits_saturate_the_command_without_winding_up_the_integrators() {
    // A constant position error on every position drive with torque limits of 1e-3 N·m:
    // every command stays within ±1e-3, and once the error is gone the command is the one of
    // a controller that never saw it (the integrators did not wind up while saturated).
    let (plan, drives) = (plan(), drives());
    let mut guards = GuardConfig::for_drives(&drives);
    guards.torque_limit = [1e-3; ACTUATORS];
    for strategy in Strategy::ALL {
        let make = || {
            Control::new(strategy, ControlConfig::default(), &drives, &Robot::ROLES)
                .expect("the reference robot's roles fit")
                .with_guards(guards)
        };
        let (mut c, mut fresh) = (make(), make());
        let mut off = plan.ideal_measurement(&drives, 0.0);
        for p in off.position.iter_mut().take(5) {
            *p += 1e-3;
        }
        for _ in 0..500 {
            let t = c.update(&plan, &off, DT);
            assert!(
                t.iter().all(|t| t.abs() <= 1e-3),
                "{}: {t:?}",
                strategy.key()
            );
        }
        let counts = c.guard_counts();
        assert!(
            counts.command_saturated >= 500,
            "{}: {counts:?}",
            strategy.key()
        );
        assert!(
            counts.integrator_clamped >= 500,
            "{}: {counts:?}",
            strategy.key()
        );
        let on = plan.ideal_measurement(&drives, 0.0);
        let (a, b) = (c.update(&plan, &on, DT), fresh.update(&plan, &on, DT));
        for i in 0..5 {
            assert!(
                (a[i] - b[i]).abs() <= 1e-12,
                "{}: #{} {a:?} vs {b:?}",
                strategy.key(),
                i + 1
            );
        }
    }
}

#[test]
fn force_limits_saturate_the_set_points_and_hold_the_force_loop_at_the_limit() {
    // A force drive that reads 500 N less than planned with force limits of 30 N: its force
    // set-point is held at the limit, and its PID's output (the incremental form's
    // integrator) does not run away — the command stays at the limit's torque.
    let (plan, drives) = (plan(), drives());
    let mut guards = GuardConfig::for_drives(&drives);
    guards.force_limit = [30.0; ACTUATORS];
    for strategy in [
        Strategy::ActiveInternalForce,
        Strategy::NnActiveInternalForce,
    ] {
        let mut c = Control::new(strategy, ControlConfig::default(), &drives, &Robot::ROLES)
            .expect("the reference robot's roles fit")
            .with_guards(guards);
        let mut m = plan.ideal_measurement(&drives, 0.0);
        m.force[5] -= 500.0;
        let first = c.update(&plan, &m, DT);
        let mut t = first;
        for _ in 0..1000 {
            t = c.update(&plan, &m, DT);
        }
        let limit_torque = drives.torques_for_forces(&[30.0; ACTUATORS])[5];
        assert!(
            (t[5] - limit_torque).abs() < 1e-9,
            "{}: {} vs {limit_torque}",
            strategy.key(),
            t[5]
        );
        // Every period but the first few of the network's smaller gains saturates.
        assert!(
            c.guard_counts().command_saturated >= 900,
            "{:?}",
            c.guard_counts()
        );
        assert!(
            c.guard_counts().integrator_clamped >= 900,
            "{:?}",
            c.guard_counts()
        );
    }
}

#[test]
fn the_coordination_integrator_stays_within_its_bound() {
    // Position drives that report 200 N more than planned drive Δτ_R into its bound of
    // 0.5 N: the clamp is counted in every period once the bound is reached, and the
    // position drives' feed-forward moves by no more than K_c times the bound.
    let (plan, drives) = (plan(), drives());
    let config = ControlConfig {
        coordination_bound: 0.5,
        ..ControlConfig::default()
    };
    for strategy in [
        Strategy::SynchronousCoordination,
        Strategy::NnSynchronousCoordination,
    ] {
        // Frozen readings wind the position integrators up against the torque limits, which
        // the watchdog would (rightly) end: off here, to see the coordination's bound alone.
        let guards = GuardConfig {
            watchdog_periods: u32::MAX,
            ..GuardConfig::for_drives(&drives)
        };
        let mut c = Control::new(strategy, config, &drives, &Robot::ROLES)
            .expect("the reference robot's roles fit")
            .with_guards(guards);
        let ideal = plan.ideal_measurement(&drives, 0.0);
        let mut m = ideal;
        for f in m.force.iter_mut().take(5) {
            *f += 200.0;
        }
        for _ in 0..1000 {
            assert!(finite(&c.update(&plan, &m, DT)));
        }
        let before = c.guard_counts().integrator_clamped;
        assert!(before > 0, "{:?}", c.guard_counts());
        for _ in 0..100 {
            c.update(&plan, &m, DT);
        }
        // Both branches (R = 2) clamped in each of the 100 periods.
        let clamped = c.guard_counts().integrator_clamped - before;
        assert!(clamped >= 200, "{}: {clamped}", strategy.key());
    }
}

#[test]
fn a_diverging_network_falls_back_to_the_fixed_gains() {
    // A learning rate of 1e9 drives the weights out of their bound at once: the network is
    // frozen with bounded weights, the fallback is counted once per network, and the
    // commands stay finite.
    let (plan, drives) = (plan(), drives());
    let config = ControlConfig {
        learning_rate: 1e9,
        ..ControlConfig::default()
    };
    for (strategy, networks) in [
        (Strategy::NnActiveInternalForce, 2),
        (Strategy::NnSynchronousCoordination, 1),
    ] {
        let mut c = Control::new(strategy, config, &drives, &Robot::ROLES)
            .expect("the reference robot's roles fit");
        let mut m = plan.ideal_measurement(&drives, 0.0);
        for f in &mut m.force {
            *f += 5.0;
        }
        for k in 0..200 {
            m.force[0] += if k % 2 == 0 { 3.0 } else { -3.0 };
            let t = c.update(&plan, &m, DT);
            assert!(finite(&t), "{}: {t:?}", strategy.key());
        }
        let bound = c.guards().weight_bound;
        assert_eq!(
            c.guard_counts().network_fallback,
            networks,
            "{}",
            strategy.key()
        );
        assert!(
            c.max_abs_weight() <= bound,
            "{}: {}",
            strategy.key(),
            c.max_abs_weight()
        );
        let branch = if networks == 2 { Some(0) } else { None };
        assert!(c.network_fell_back(branch));
    }
}

#[test]
fn a_growing_error_makes_a_network_fall_back() {
    // Sane weights but an error beyond the divergence bound (a force drive 100 N off with
    // a bound of 10 N): the fallback is taken on the error alone.
    let (plan, drives) = (plan(), drives());
    let mut guards = GuardConfig::for_drives(&drives);
    guards.divergence_error = 10.0;
    let mut c = Control::new(
        Strategy::NnActiveInternalForce,
        ControlConfig::default(),
        &drives,
        &Robot::ROLES,
    )
    .expect("the reference robot's roles fit")
    .with_guards(guards);
    let mut m = plan.ideal_measurement(&drives, 0.0);
    m.force[5] -= 100.0;
    for _ in 0..300 {
        assert!(finite(&c.update(&plan, &m, DT)));
    }
    assert!(c.network_fell_back(Some(0)));
    assert!(!c.network_fell_back(Some(1)));
    assert_eq!(c.guard_counts().network_fallback, 1);
}

#[test]
fn nothing_panics_on_hostile_inputs_and_settings() {
    // NaN limits and bounds, a NaN period, a NaN plan: commands stay finite (the last safe
    // ones), and nothing panics.
    let (plan, drives) = (plan(), drives());
    let mut guards = GuardConfig::for_drives(&drives);
    guards.torque_limit = [f64::NAN; ACTUATORS];
    guards.force_limit = [f64::NAN; ACTUATORS];
    guards.weight_bound = f64::NAN;
    guards.spike_sigmas = f64::NAN;
    let config = ControlConfig {
        coordination_bound: f64::NAN,
        ..ControlConfig::default()
    };
    let mut bad_plan = plan;
    bad_plan.forces[3] = f64::NAN;
    bad_plan.kc[0][0] = f64::INFINITY;
    for strategy in Strategy::ALL {
        let mut c = Control::new(strategy, config, &drives, &Robot::ROLES)
            .expect("the reference robot's roles fit")
            .with_guards(guards);
        for k in 0..20 {
            let m = plan.ideal_measurement(&drives, k as f64 * DT);
            let (p, dt) = match k % 3 {
                0 => (&plan, DT),
                1 => (&plan, f64::NAN),
                _ => (&bad_plan, DT),
            };
            let t = c.update(p, &m, dt);
            assert!(finite(&t), "{} period {k}: {t:?}", strategy.key());
        }
        assert!(
            c.guard_counts().non_finite_command > 0,
            "{:?}",
            c.guard_counts()
        );
    }
}

#[test]
fn a_plan_near_a_singularity_is_refused_and_the_last_safe_one_held_at_rest() {
    let planner = planner();
    let moving = State {
        q: Robot::HOME,
        qd: [0.01, -0.02, 0.03, 0.0, 0.05],
        qdd: [0.1; DOF],
    };
    let mut guard = PlanGuard::default();
    let safe = planner
        .plan_guarded(&moving, &mut guard)
        .expect("home is regular");
    assert!(!guard.holding());
    // The same pose with a threshold above its σ_min: refused, the last safe plan held and
    // brought to rest.
    guard.threshold = 1e3;
    let held = planner
        .plan_guarded(&moving, &mut guard)
        .expect("holds the safe plan");
    assert!(guard.holding());
    assert_eq!(guard.counts().singular_plan, 1);
    assert_eq!(held.position, safe.position);
    assert_eq!(held.forces, safe.forces);
    assert_eq!(
        (held.rate, held.acceleration),
        ([0.0; ACTUATORS], [0.0; ACTUATORS])
    );
    // A non-finite state is refused the same way; with nothing safe yet it is an error.
    guard.threshold = 1e-3;
    let nan = State::at_rest([f64::NAN; DOF]);
    assert!(planner.plan_guarded(&nan, &mut guard).is_ok());
    assert_eq!(guard.counts().non_finite_command, 1);
    assert!(
        planner
            .plan_guarded(&nan, &mut PlanGuard::default())
            .is_err()
    );
    // And a safe plan is taken again.
    planner.plan_guarded(&moving, &mut guard).expect("regular");
    assert!(!guard.holding());
}

#[test]
fn forward_kinematics_holds_the_last_safe_pose() {
    let fk = ForwardKinematics::<Robot, DOF, ACTUATORS, PARAMETERS>::new(FkOptions::default())
        .expect("defaults");
    let mut l = [0.0; ACTUATORS];
    Robot::actuator_coordinates(&Robot::HOME, &mut l);
    let mut guard = FkGuard::default();
    guard.max_jump = [1e-2; ACTUATORS];
    let first = fk
        .solve_guarded(&l, &Robot::HOME, &mut guard)
        .expect("home");
    assert!(first.refused.is_none());
    // NaN: held, counted.
    let mut nan = l;
    nan[2] = f64::NAN;
    let held = fk
        .solve_guarded(&nan, &Robot::HOME, &mut guard)
        .expect("held");
    assert_eq!(held.q, first.q);
    assert!(matches!(held.refused, Some(FkError::NonFinite { .. })));
    // A 5 cm jump in one period: a spike.
    let mut jump = l;
    jump[0] += 0.05;
    let held = fk
        .solve_guarded(&jump, &Robot::HOME, &mut guard)
        .expect("held");
    assert!(matches!(held.refused, Some(FkError::Jump { index: 0, .. })));
    // A singularity threshold above the pose's σ_min: refused as singular.
    guard.singular_threshold = 1e3;
    let held = fk
        .solve_guarded(&l, &Robot::HOME, &mut guard)
        .expect("held");
    assert!(matches!(held.refused, Some(FkError::Singular { .. })));
    let counts = guard.counts();
    assert_eq!(
        (
            counts.non_finite_measurement,
            counts.spike,
            counts.singular_pose
        ),
        (1, 1, 1)
    );
    // Nothing safe yet: an error, not a made-up pose.
    assert!(
        fk.solve_guarded(&nan, &Robot::HOME, &mut FkGuard::default())
            .is_err()
    );
}

#[test]
fn the_watchdog_trips_on_a_persistent_tracking_error_and_the_safe_law_drops_the_force_loops() {
    let (plan, drives) = (plan(), drives());
    let reflected = parakin_runtime::tuning::reflected_inertia::<Robot, DOF, ACTUATORS, PARAMETERS>(
        &Robot::HOME,
        &Robot::NOMINAL_PARAMETERS,
    );
    let synthesis = ControlConfig::paper().synthesise(&drives, &Robot::ROLES, &reflected, DT);
    let guards = GuardConfig::for_drives(&drives);
    for strategy in [
        Strategy::SynchronousCoordination,
        Strategy::ActiveInternalForce,
    ] {
        let mut c = Control::with_gains(
            strategy,
            synthesis.config,
            &synthesis.gains,
            &drives,
            &Robot::ROLES,
        )
        .expect("the reference robot's roles fit")
        .with_guards(guards);
        // A force error on the redundant drives winds the force loops up; the position
        // readings are in place: no trip.
        let mut m = plan.ideal_measurement(&drives, 0.0);
        m.force[5] -= 50.0;
        m.force[6] -= 50.0;
        for _ in 0..100 {
            c.update(&plan, &m, DT);
        }
        assert!(!c.watchdog_tripped(), "{}", strategy.key());
        assert_eq!(c.guard_counts().watchdog, 0);
        let wound = c.update(&plan, &m, DT);
        // Drive #1 is reported 10 cm off its plan: far beyond what its position loop can
        // pull in (its saturating error is well under a millimetre).
        m.position[0] += 0.1;
        let periods = guards.watchdog_periods as usize;
        for k in 0..periods - 1 {
            c.update(&plan, &m, DT);
            assert!(!c.watchdog_tripped(), "tripped after {} periods", k + 1);
        }
        c.update(&plan, &m, DT);
        assert!(c.watchdog_tripped(), "{}", strategy.key());
        assert_eq!(c.guard_counts().watchdog, 1);
        // Under the safe law the force loops' outputs decay: the redundant drives' commands
        // return towards the open-loop feed-forward of the plan.
        m.position[0] -= 0.1;
        let mut last = wound;
        for _ in 0..400 {
            last = c.update(&plan, &m, DT);
        }
        let open = Control::with_gains(
            Strategy::ForcePositionHybrid,
            synthesis.config,
            &synthesis.gains,
            &drives,
            &Robot::ROLES,
        )
        .expect("the reference robot's roles fit")
        .update(&plan, &plan.ideal_measurement(&drives, 0.0), DT);
        for j in [5, 6] {
            let before = (wound[j] - open[j]).abs();
            let after = (last[j] - open[j]).abs();
            assert!(
                after < 0.01 * before,
                "{}: drive #{} {} → {} from the open loop's",
                strategy.key(),
                j + 1,
                before,
                after
            );
        }
        assert_eq!(c.guard_counts().watchdog, 1, "trips once");
    }
}
