//! The embeddable path on its own: the planner and every strategy on the reference robot's
//! compiled kernels, with no plant and no tools.

use parakin_generated::three_platform::{ACTUATORS, DOF, PARAMETERS, REDUNDANT, ThreePlatform};
use parakin_runtime::{
    ControlConfig, Controller, DriveSet, HybridController, Mechanism, Planner, Role, RolesError,
    State, Strategy,
};

type Robot = ThreePlatform;

fn planner() -> Planner<Robot, DOF, ACTUATORS, PARAMETERS, REDUNDANT> {
    Planner::new().expect("the reference robot's roles give a square J_nr")
}

#[test]
fn at_rest_on_the_plan_every_strategy_commands_the_holding_torques() {
    // At home at rest, with sensors reading the plan exactly: no error reaches any loop and
    // no drive moves, so every strategy's command is the torque that holds the planned
    // force, τm = K_f·F_des. Tolerance 1e-12 N·m (the commands are ≈ 0.02–0.05 N·m).
    let planner = planner();
    let plan = planner
        .plan(&State::at_rest(Robot::HOME))
        .expect("plans at home");
    let drives = DriveSet::of::<Robot, DOF, PARAMETERS>().expect("the spec's drives are valid");
    let holding = drives.torques_for_forces(&plan.forces);
    assert!(holding.iter().any(|t| t.abs() > 1e-3), "{holding:?}");
    for strategy in Strategy::ALL {
        let mut controller = HybridController::<DOF, ACTUATORS, REDUNDANT>::new(
            strategy,
            ControlConfig::default(),
            &drives,
            &Robot::ROLES,
        )
        .expect("the reference robot's roles fit");
        for period in 0..3 {
            let measurement = plan.ideal_measurement(&drives, period as f64 * 1e-3);
            let torques = controller.update(&plan, &measurement, 1e-3);
            for (i, (t, h)) in torques.iter().zip(&holding).enumerate() {
                assert!(
                    (t - h).abs() <= 1e-12,
                    "{}: actuator #{} commands {t} instead of {h} in period {period}",
                    strategy.key(),
                    i + 1
                );
            }
        }
    }
}

#[test]
fn the_ideal_measurement_carries_the_planned_deflection() {
    // x = L_d + F_des/k on every driven actuator: the drive position a perfect plant holds.
    let planner = planner();
    let state = State {
        q: Robot::HOME,
        qd: [0.01, -0.02, 0.03, 0.0, 0.05],
        qdd: [0.0; DOF],
    };
    let plan = planner.plan(&state).expect("plans");
    let drives = DriveSet::of::<Robot, DOF, PARAMETERS>().expect("drives");
    let m = plan.ideal_measurement(&drives, 0.5);
    assert_eq!(m.time, 0.5);
    assert_eq!(m.velocity, plan.rate);
    assert_eq!(m.force, plan.forces);
    for i in 0..ACTUATORS {
        let k = drives
            .model(i)
            .expect("every reference actuator has a drive")
            .drive
            .stiffness;
        assert_eq!(m.position[i], plan.position[i] + plan.forces[i] / k);
    }
}

#[test]
fn a_position_error_moves_the_position_drives_only() {
    // 1 mm too short on actuator #1: its cascade commands more torque; the force drives,
    // which have no position loop, command what they commanded on the plan.
    let planner = planner();
    let plan = planner.plan(&State::at_rest(Robot::HOME)).expect("plans");
    let drives = DriveSet::of::<Robot, DOF, PARAMETERS>().expect("drives");
    let mut on_plan = HybridController::<DOF, ACTUATORS, REDUNDANT>::new(
        Strategy::ActiveInternalForce,
        ControlConfig::default(),
        &drives,
        &Robot::ROLES,
    )
    .expect("the reference robot's roles fit");
    let mut off_plan = on_plan.clone();
    let exact = plan.ideal_measurement(&drives, 0.0);
    let mut short = exact;
    short.position[0] -= 1e-3;
    let a = on_plan.update(&plan, &exact, 1e-3);
    let b = off_plan.update(&plan, &short, 1e-3);
    assert!(b[0] > a[0] + 1e-3, "{} vs {}", b[0], a[0]);
    for i in 1..ACTUATORS {
        assert_eq!(a[i], b[i], "actuator #{}", i + 1);
    }
}

#[test]
fn roles_that_do_not_give_n_position_and_r_force_actuators_are_refused() {
    let drives = DriveSet::of::<Robot, DOF, PARAMETERS>().expect("drives");
    let mut roles = Robot::ROLES;
    let first_force = roles
        .iter()
        .position(|r| *r == Role::Force)
        .expect("the reference robot has force actuators");
    roles[first_force] = Role::Position;
    let refused = HybridController::<DOF, ACTUATORS, REDUNDANT>::new(
        Strategy::ActiveInternalForce,
        ControlConfig::default(),
        &drives,
        &roles,
    );
    let expected = RolesError {
        position: DOF + 1,
        force: REDUNDANT - 1,
        dof: DOF,
        redundant: REDUNDANT,
    };
    assert_eq!(refused.as_ref().err(), Some(&expected));
    assert_eq!(
        expected.to_string(),
        "the roles give 6 position and 1 force actuators; a controller of 5 coordinates and \
         2 redundant actuators needs exactly that many of each"
    );
}
