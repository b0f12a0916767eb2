//! Identification: exact data recover the base parameters; the plant's noisy sensors give
//! estimates within their reported standard deviations.

use nalgebra::{DMatrix, DVector};
use parakin_generated::three_platform::{ACTUATORS as A, DOF as N, PARAMETERS as P, ThreePlatform};
use parakin_kernel::{Mechanism, Role};
use parakin_runtime::DriveSet;
use parakin_sim::experiment::Scenario;
use parakin_sim::identification::excitation::{self, motor_motion};
use parakin_sim::identification::{
    EstimatedMotion, IdentificationError, Options, column_values, full_parameters, identify,
    regression, report, signal, truth,
};
use parakin_sim::trajectory::Trajectory;

type Robot = ThreePlatform;

/// Exact motion and exact sensor values along the optimised excitation, from the kernels:
/// τ = inverse_dynamics(π_plant), the limb forces the minimum-norm distribution of τ, the
/// current estimates and commands from the drives' motor equation with the plant's
/// friction. No plant, no filter: what the solve must reproduce.
#[test]
fn exact_data_recover_the_base_parameters() {
    let options = Options::default();
    let drives = DriveSet::<A>::of::<Robot, N, P>().unwrap();
    let v_c = options.coulomb_velocity;
    let layout = regression::layout::<Robot, N, A, P>(&drives, v_c, 64, 0x1a70).unwrap();
    let design =
        excitation::design::<Robot, N, A, P>(&layout, &drives, &options.excitation, v_c).unwrap();
    let truth = truth::<Robot, N, A, P>(&Scenario::MISMATCH).unwrap();
    let kf = drives.torque_per_force();
    let mut motion = EstimatedMotion {
        cutoff: options.cutoff,
        times: Vec::new(),
        states: Vec::new(),
        motor_velocity: Vec::new(),
        motor_acceleration: Vec::new(),
        force: Vec::new(),
        torque: Vec::new(),
        coulomb: Vec::new(),
    };
    for k in 0..1500 {
        let t = 0.5 + 0.01 * k as f64;
        let s = design.trajectory.sample(t);
        let (v, a) = motor_motion::<Robot, N, A, P>(&s, &drives);
        let mut tau = [0.0; N];
        Robot::inverse_dynamics(&s.q, &s.qd, &s.qdd, &truth.parameters, &mut tau);
        let mut jacobian = [[0.0; N]; A];
        Robot::actuator_jacobian(&s.q, &mut jacobian);
        let jr = DMatrix::from_fn(A, N, |i, j| jacobian[i][j]);
        let forces =
            &jr * (jr.transpose() * &jr).try_inverse().unwrap() * DVector::from_row_slice(&tau);
        let own: [f64; A] = core::array::from_fn(|i| {
            let model = truth.drives.model(i).unwrap();
            let phi = parakin_runtime::DriveModel::friction_regressor(v[i], a[i], v_c);
            let theta = model.friction_parameters();
            (0..3).map(|c| phi[c] * theta[c]).sum()
        });
        motion
            .force
            .push(core::array::from_fn(|i| match Robot::ROLES[i] {
                Role::Position => forces[i] + own[i] / kf[i],
                Role::Force => forces[i],
            }));
        motion
            .torque
            .push(core::array::from_fn(|i| kf[i] * forces[i] + own[i]));
        motion.states.push(s);
        motion.coulomb.push(regression::coulomb_column(&v, v_c));
        motion.motor_velocity.push(v);
        motion.motor_acceleration.push(a);
        motion.times.push(t);
    }
    let prior = layout
        .base_values(&column_values(&layout, &Robot::NOMINAL_PARAMETERS, &drives))
        .unwrap();
    let identified =
        identify::<Robot, N, A, P>(&motion, &layout, &drives, &prior, &options).unwrap();
    let true_base = layout
        .base_values(&column_values(&layout, &truth.parameters, &truth.drives))
        .unwrap();
    // Relative to |β_b|, floored at 1e-3·max|β| (a combination can be 0 in truth, as
    // l5.upper.mu0 − l6.upper.mu0 of two equal links).
    let floor = 1e-3 * true_base.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let mut worst = 0.0f64;
    for (b, (value, truth)) in identified.base.values.iter().zip(&true_base).enumerate() {
        let e = (value - truth).abs() / truth.abs().max(floor);
        assert!(
            e <= 1e-6,
            "{}: {value} against {truth} ({e:e})",
            layout.base_name(b).unwrap()
        );
        worst = worst.max(e);
    }
    for (i, fit) in &identified.force_drive_friction {
        let t = truth.drives.model(*i).unwrap().friction_parameters();
        for (value, truth) in fit.values.iter().zip(t) {
            let e = (value - truth).abs() / truth.abs();
            assert!(
                e <= 1e-6,
                "drive #{}: {value} against {truth} ({e:e})",
                i + 1
            );
        }
    }
    eprintln!(
        "exact data: {} base parameters of {} columns, worst relative error {worst:e}",
        layout.base.len(),
        layout.len()
    );
}

/// The mismatch plant with the reference sensors (noise σ = 0.02 N / 0.2 N, 17-bit
/// encoders), seeded. Measured with these seeds: every inertial base parameter within
/// 2.91 σ of the plant's value (asserted: 3.5 σ); the drive values within 3.42 σ (asserted:
/// 4.5 σ) and 5.2 % (asserted: 10 %), the Coulomb friction within 0.3 %; the rotor
/// inertias of the force drives to 0.01 %.
#[test]
fn noisy_sensors_give_estimates_within_their_standard_deviations() {
    let report = report::run_reference(&Scenario::MISMATCH, &Options::default()).unwrap();
    for e in &report.base_parameters {
        if !e.name.starts_with('#') {
            assert!(
                e.sigmas() <= 3.5,
                "{}: {} σ off the plant",
                e.name,
                e.sigmas()
            );
        }
    }
    for e in &report.friction {
        assert!(
            e.sigmas() <= 4.5,
            "{}: {} σ off the plant",
            e.name,
            e.sigmas()
        );
        assert!(
            e.relative_error() <= 0.1,
            "{}: {} off",
            e.name,
            e.relative_error()
        );
    }
    for drive in ["#6", "#7"] {
        let jm = report
            .friction
            .iter()
            .find(|e| e.name == format!("{drive}.rotor_inertia"))
            .unwrap();
        assert!(
            jm.relative_error() <= 1e-2,
            "{}: {}",
            jm.name,
            jm.relative_error()
        );
    }
    // The identified model predicts the second trajectory's joint forces far better than
    // the nominal one (measured 0.028 % against 20.6 % of the RMS).
    assert!(report.validation.joint_relative <= 2e-3);
    assert!(report.validation_nominal.joint_relative >= 0.1);
    for e in report.base_parameters.iter().chain(&report.friction) {
        eprintln!(
            "{:<60} {:>14.6e} ± {:>10.3e}  truth {:>14.6e}  {:>6.2} σ  {:>9.2e} rel",
            e.name,
            e.value,
            e.standard_deviation,
            e.truth,
            e.sigmas(),
            e.relative_error()
        );
    }
    eprintln!(
        "cond {} (excitation {}), residual {}, validation {:?}, nominal {:?}, time {} s",
        report.condition_number,
        report.excitation_condition_number,
        report.residual_rms,
        report.validation,
        report.validation_nominal,
        report.identification_seconds
    );
}

/// Lengths and indices that do not fit — a channel shorter than the low-pass's window, a
/// motion whose series differ in length, a layout index past the columns, prior values
/// shorter than the layout — are typed errors naming what, not panics.
#[test]
fn data_that_do_not_fit_are_errors() {
    let low_pass = signal::LowPass::new(0.0, 1e-3, 100, 4.0).unwrap();
    let short = low_pass.project(&[vec![0.0; 100], vec![0.0; 99]], 0.0, "the channels");
    assert_eq!(
        short.unwrap_err(),
        IdentificationError::Length {
            what: "the channels",
            expected: 100,
            found: 99
        }
    );
    assert_eq!(
        low_pass
            .project(&[vec![1.0; 100]], 0.0, "one")
            .unwrap()
            .len(),
        1
    );

    let options = Options::default();
    let drives = DriveSet::<A>::of::<Robot, N, P>().unwrap();
    let layout =
        regression::layout::<Robot, N, A, P>(&drives, options.coulomb_velocity, 64, 0x1a70)
            .unwrap();
    let s = excitation::design::<Robot, N, A, P>(&layout, &drives, &options.excitation, 0.1)
        .unwrap()
        .trajectory
        .sample(0.3);
    let (v, a) = motor_motion::<Robot, N, A, P>(&s, &drives);
    let motion = EstimatedMotion {
        cutoff: options.cutoff,
        times: vec![0.0, 0.01],
        states: vec![s; 2],
        motor_velocity: vec![v; 2],
        motor_acceleration: vec![a; 2],
        force: vec![[0.0; A]],
        torque: vec![[0.0; A]; 2],
        coulomb: vec![[0.0; A]; 2],
    };
    let prior = vec![0.0; layout.base.len()];
    assert_eq!(
        identify::<Robot, N, A, P>(&motion, &layout, &drives, &prior, &options).unwrap_err(),
        IdentificationError::Length {
            what: "the motion's forces",
            expected: 2,
            found: 1
        }
    );

    let past = layout.base.len();
    assert!(matches!(
        layout.base_name(past),
        Err(IdentificationError::Index { index, .. }) if index == past
    ));
    let theta = column_values(
        &layout,
        &truth::<Robot, N, A, P>(&Scenario::MISMATCH)
            .unwrap()
            .parameters,
        &drives,
    );
    assert_eq!(layout.base_values(&theta).unwrap().len(), layout.base.len());
    assert!(matches!(
        layout.base_values(&theta[..P / 2]),
        Err(IdentificationError::Index { .. })
    ));
    let mut broken = layout.clone();
    broken.friction_drives.push(A);
    let rows = regression::joint_rows::<Robot, N, A, P>(&s, &v, &a, &[0.0; A], &drives, &broken);
    assert_eq!(
        rows.unwrap_err(),
        IdentificationError::Index {
            what: "the layout's friction drive",
            index: A,
            len: A
        }
    );
    let identified = parakin_sim::identification::Identified {
        base: regression::Fit {
            values: vec![0.0; layout.base.len() - 1],
            standard_deviations: Vec::new(),
            residual: Vec::new(),
            condition_number: 1.0,
        },
        force_drive_friction: Vec::new(),
        weights: Vec::new(),
        information: Vec::new(),
    };
    assert!(matches!(
        full_parameters(&layout, &identified, &theta),
        Err(IdentificationError::Length { .. })
    ));
}
