//! Tests of the plant on the reference robot.

use super::*;
use nalgebra::{SMatrix, SVector};
use parakin_generated::three_platform::{PARAMETERS, ThreePlatform};

type Robot = ThreePlatform;
type TestPlant = Plant<Robot, 5, 7, PARAMETERS>;
const DT: f64 = 1e-3;

/// Forces f = J_r·(J_rᵀ·J_r)⁻¹·G(q): the minimum-norm distribution with J_rᵀ·f = G.
fn gravity_forces(q: &[f64; 5], params: &[f64; PARAMETERS]) -> [f64; 7] {
    let mut jac = [[0.0; 5]; 7];
    let mut g = [0.0; 5];
    Robot::actuator_jacobian(q, &mut jac);
    Robot::gravity_forces(q, params, &mut g);
    let j = SMatrix::<f64, 7, 5>::from_fn(|r, c| jac[r][c]);
    let g = SVector::<f64, 5>::from_column_slice(&g);
    let jtj = (j.transpose() * j)
        .cholesky()
        .expect("J_rᵀJ_r is positive definite at home");
    let f = j * jtj.solve(&g);
    let residual = j.transpose() * f - g;
    assert!(
        residual.norm() < 1e-9,
        "J_rᵀ f = G residual {}",
        residual.norm()
    );
    core::array::from_fn(|i| f[i])
}

fn max_abs_diff<const K: usize>(a: &[f64; K], b: &[f64; K]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// A plant at home, pre-loaded to the gravity-balancing forces, and the holding torques.
fn equilibrium(config: PlantConfig<7, PARAMETERS>, qd: [f64; 5]) -> (TestPlant, [f64; 7]) {
    let q = Robot::HOME;
    let f = gravity_forces(&q, &config.parameters);
    let plant = TestPlant::with_config(config, &q, &qd, &f).expect("valid plant");
    let tau = plant.drives().torques_for_forces(&f);
    (plant, tau)
}

#[test]
fn plant_preload_gives_requested_forces_exactly() {
    let q = [0.01, -0.02, 0.31, 0.015, 0.03];
    let qd = [0.05, -0.02, 0.01, 0.04, -0.1];
    let forces = [120.0, -35.0, 80.0, 10.0, -4.0, 250.0, -60.0];
    let plant = TestPlant::new_at(&q, &qd, &forces).unwrap();
    let err = max_abs_diff(plant.limb_forces(), &forces);
    assert!(err < 1e-6, "pre-load force error {err:e} N");
    // ẋ = L̇: the series damping carries nothing.
    let xd = plant
        .drives()
        .rates_for_motor_velocities(&plant.state().motor_velocity);
    assert!(max_abs_diff(&xd, plant.actuator_rates()) < 1e-12);
    // The held command is the static holding torque.
    let kf = plant.drives().torque_per_force();
    for i in 0..7 {
        assert!((plant.applied_torques()[i] - kf[i] * forces[i]).abs() < 1e-12);
    }
}

#[test]
fn plant_static_equilibrium_stays_put() {
    let (mut plant, tau) = equilibrium(TestPlant::default_config(), [0.0; 5]);
    let q0 = *plant.q();
    let f0 = *plant.limb_forces();
    for _ in 0..100 {
        plant.step(&tau, DT).unwrap();
    }
    let dq = max_abs_diff(plant.q(), &q0);
    let df = max_abs_diff(plant.limb_forces(), &f0);
    eprintln!("static equilibrium after 0.1 s: |q − q0| = {dq:e}, |F − F0| = {df:e} N");
    assert!(dq < 1e-6, "drifted {dq:e} in 0.1 s");
    assert!((plant.time() - 0.1).abs() < 1e-12);
}

#[test]
fn plant_static_equilibrium_with_an_ideal_force_source() {
    // Actuator #7 without a drive: its input is the force itself.
    let mut config = TestPlant::default_config();
    config.drives[6] = None;
    let (mut plant, tau) = equilibrium(config, [0.0; 5]);
    assert_eq!(plant.drives().torque_per_force()[6], 1.0);
    let q0 = *plant.q();
    for _ in 0..100 {
        plant.step(&tau, DT).unwrap();
    }
    assert!(max_abs_diff(plant.q(), &q0) < 1e-6);
    assert_eq!(plant.limb_forces()[6], tau[6]);
}

#[test]
fn plant_energy_is_conserved_without_losses() {
    let config = TestPlant::default_config().lossless().ideal_sensors();
    let qd = [0.02, -0.01, 0.005, 0.015, -0.03];
    let (mut plant, tau) = equilibrium(config, qd);
    // Constant motor torques do work τ·θm: their potential is −τ·θm (an ideal source:
    // −F·L).
    let input_potential = |p: &TestPlant| -> f64 {
        (0..7)
            .map(|i| match p.drives().model(i) {
                Some(_) => -tau[i] * p.state().motor_angle[i],
                None => -tau[i] * p.actuator_coordinates()[i],
            })
            .sum()
    };
    let e0 = plant.energy().total() + input_potential(&plant);
    let kinetic0 = plant.energy().rigid_kinetic;
    let mut worst: f64 = 0.0;
    let mut exchanged: f64 = 0.0;
    for _ in 0..100 {
        plant.step(&tau, DT).unwrap();
        let e = plant.energy();
        worst = worst.max((e.total() + input_potential(&plant) - e0).abs());
        exchanged = exchanged.max((e.rigid_kinetic - kinetic0).abs());
    }
    eprintln!(
        "energy: initial kinetic {kinetic0:e} J, max exchange {exchanged:e} J, \
         max drift {worst:e} J over 0.1 s"
    );
    assert!(
        exchanged > 1e-6,
        "the test must exchange energy between the parts"
    );
    assert!(worst < 1e-6 * kinetic0, "energy drift {worst:e} J");
}

#[test]
fn plant_lossy_drives_dissipate() {
    // With the nominal (damped) drives and η = 1, the same run loses energy.
    let mut config = TestPlant::default_config().ideal_sensors();
    for d in config.drives.iter_mut().flatten() {
        d.efficiency = 1.0;
    }
    let qd = [0.02, -0.01, 0.005, 0.015, -0.03];
    let (mut plant, tau) = equilibrium(config, qd);
    let total = |p: &TestPlant| -> f64 {
        p.energy().total()
            - (0..7)
                .map(|i| tau[i] * p.state().motor_angle[i])
                .sum::<f64>()
    };
    let e0 = total(&plant);
    for _ in 0..50 {
        plant.step(&tau, DT).unwrap();
    }
    assert!(total(&plant) < e0);
}

/// q and the limb forces after 0.2 s from the pre-loaded equilibrium with a velocity
/// disturbance and a torque step on drives #1 and #6 (which rings the drivetrains).
fn disturbed_run(substeps: usize, rigid_update: RigidUpdate) -> ([f64; 5], [f64; 7]) {
    disturbed_run_with(Integrator::Rk4, substeps, rigid_update)
}

fn disturbed_run_with(
    integrator: Integrator,
    substeps: usize,
    rigid_update: RigidUpdate,
) -> ([f64; 5], [f64; 7]) {
    let qd = [0.01, -0.005, 0.002, 0.008, -0.02];
    let mut config = TestPlant::default_config().ideal_sensors();
    config.substeps = substeps;
    config.integrator = integrator;
    config.rigid_update = rigid_update;
    let (mut plant, mut tau) = equilibrium(config, qd);
    tau[0] += 0.005; // ≈ 5.7 N
    tau[5] -= 0.005;
    for _ in 0..200 {
        plant.step(&tau, DT).unwrap();
    }
    (*plant.q(), *plant.limb_forces())
}

#[test]
fn plant_integrator_converges() {
    let q0 = Robot::HOME;
    let (q10, f10) = disturbed_run(10, RigidUpdate::EveryStage);
    let (q20, f20) = disturbed_run(20, RigidUpdate::EveryStage);
    let displacement = max_abs_diff(&q20, &q0);
    let change = max_abs_diff(&q10, &q20);
    let force_change = max_abs_diff(&f10, &f20);
    eprintln!(
        "convergence after 0.2 s: displacement {displacement:.3e}, 10 vs 20 substeps \
         {change:.2e} ({:.2e} of it), forces {force_change:.2e} N",
        change / displacement
    );
    for (substeps, update) in [
        (3, RigidUpdate::EveryStage),
        (5, RigidUpdate::EveryStage),
        (10, RigidUpdate::EverySubstep),
    ] {
        let (q, f) = disturbed_run(substeps, update);
        eprintln!(
            "convergence: {substeps} substeps {update:?} vs 20: q {:.2e} of the displacement, \
             forces {:.2e} N",
            max_abs_diff(&q, &q20) / displacement,
            max_abs_diff(&f, &f20)
        );
    }
    assert!(displacement > 1e-5, "the disturbance must move the plant");
    assert!(change < 0.01 * displacement);
    assert!(force_change < 1e-3);
}

#[test]
fn plant_multirate_integrator_converges_to_the_reference() {
    // The multirate integrator against RK4 at 20 substeps after the disturbed 0.2 s: q
    // within 1e-3 of the displacement and the limb forces within 0.01 N at 4 substeps, and
    // no worse than at 2 (where RK4's error in the drivetrains still dominates the
    // extrapolation's of the rigid terms).
    let (q20, f20) = disturbed_run(20, RigidUpdate::EveryStage);
    let displacement = max_abs_diff(&q20, &Robot::HOME);
    let error = |substeps| {
        let (q, f) = disturbed_run_with(Integrator::Multirate, substeps, RigidUpdate::EveryStage);
        (
            max_abs_diff(&q, &q20) / displacement,
            max_abs_diff(&f, &f20),
        )
    };
    let (q2, f2) = error(2);
    let (q4, f4) = error(4);
    eprintln!(
        "multirate vs RK4 at 20: 2 substeps q {q2:.2e}, F {f2:.2e} N; 4 substeps q {q4:.2e}, F {f4:.2e} N"
    );
    assert!(q4 < 1e-3 && f4 < 1e-2, "4 substeps: q {q4:e}, F {f4:e} N");
    assert!(
        f4 < f2,
        "more substeps must not be worse: {f4:e} against {f2:e} N"
    );
}

#[test]
fn plant_multirate_first_period_is_full_rk4() {
    // Without a previous evaluation there is no slope: the first period is RK4 at the same
    // substeps, bit for bit.
    let (rk4, _) = equilibrium(TestPlant::default_config(), [0.01; 5]);
    let mut config = TestPlant::default_config();
    config.integrator = Integrator::Multirate;
    let (multirate, tau) = equilibrium(config, [0.01; 5]);
    let (mut a, mut b) = (rk4, multirate);
    assert_eq!(a.step(&tau, DT).unwrap(), b.step(&tau, DT).unwrap());
    assert_eq!(a.state(), b.state());
    // From the second period on they differ (by the extrapolation), slightly.
    a.step(&tau, DT).unwrap();
    b.step(&tau, DT).unwrap();
    assert_ne!(a.state(), b.state());
    assert!(max_abs_diff(a.limb_forces(), b.limb_forces()) < 1e-3);
    assert_eq!(b.integrator(), Integrator::Multirate);
}

#[test]
fn integrator_keys_round_trip() {
    for i in Integrator::ALL {
        assert_eq!(Integrator::from_key(i.key()), Some(i));
    }
    assert_eq!(Integrator::from_key("euler"), None);
}

#[test]
fn plant_same_seed_same_measurements() {
    let run = |seed: u64| -> Vec<Measurement<7>> {
        let mut config = TestPlant::default_config();
        config.sensors.seed = seed;
        let (mut plant, tau) = equilibrium(config, [0.003, 0.0, 0.0, -0.002, 0.01]);
        let mut out = vec![*plant.measurement()];
        for _ in 0..50 {
            out.push(plant.step(&tau, DT).unwrap());
        }
        out
    };
    let a = run(7);
    let b = run(7);
    let c = run(8);
    assert_eq!(a, b);
    assert_ne!(a, c);
}

#[test]
fn plant_measurements_model_the_sensors() {
    let (mut plant, tau) = equilibrium(TestPlant::default_config().ideal_sensors(), [0.0; 5]);
    let m = plant.step(&tau, DT).unwrap();
    let f = *plant.limb_forces();
    let x = plant.drive_positions();
    for i in 0..7 {
        assert_eq!(m.position[i], x[i]);
        match Robot::ROLES[i] {
            // Force sensor: the true force.
            Role::Force => assert_eq!(m.force[i], f[i]),
            // Current estimate: τm/K_f, exact in equilibrium (no friction, no inertia).
            Role::Position => assert!((m.force[i] - f[i]).abs() < 1e-6),
        }
    }
    // The encoder reports the drive position x = L + F/k, not L.
    let k = Robot::DRIVES[0].unwrap().stiffness;
    let l = plant.actuator_coordinates();
    assert!((x[0] - l[0] - f[0] / k).abs() < 1e-12);

    // Quantisation: 17 bits per motor turn, 3.8e-8 m at a ball screw, 4.8e-7 rad at #5.
    let (plant, _) = equilibrium(TestPlant::default_config(), [0.0; 5]);
    let r = plant.drives().output_per_motor_radian();
    let x0 = plant.drives().offsets();
    let res = 2.0 * core::f64::consts::PI / (1u64 << 17) as f64;
    assert!((r[0] * res - 3.8147e-8).abs() < 1e-11);
    assert!((r[4] * res - 4.7937e-7).abs() < 1e-10);
    let m = plant.measurement();
    let x = plant.drive_positions();
    for i in 0..7 {
        let counts = (m.position[i] - x0[i]) / (r[i] * res);
        assert!(
            (counts - counts.round()).abs() < 1e-6,
            "not on the count grid"
        );
        assert!((m.position[i] - x[i]).abs() <= 0.5 * r[i] * res * (1.0 + 1e-9));
    }
}

#[test]
fn plant_current_estimate_errs_by_friction_and_inertia() {
    // A constant extra torque accelerates the motors: the estimate τm/K_f then differs
    // from the true force by (Jm·θ̈m + Bm·θ̇m + τ_c)/K_f.
    let (mut plant, mut tau) = equilibrium(TestPlant::default_config().ideal_sensors(), [0.0; 5]);
    tau[0] += 0.01;
    let m = plant.step(&tau, DT).unwrap();
    let kf = plant.drives().torque_per_force()[0];
    assert!((m.force[0] - tau[0] / kf).abs() < 1e-9);
    assert!((m.force[0] - plant.limb_forces()[0]).abs() > 1.0);
}

#[test]
fn plant_finite_difference_velocity() {
    let mut config = TestPlant::default_config();
    config.sensors.noise = false;
    config.sensors.quantisation = false;
    let (mut plant, mut tau) = equilibrium(config, [0.0; 5]);
    tau[2] += 0.01;
    let before = plant.drive_positions();
    let m = plant.step(&tau, DT).unwrap();
    let after = plant.drive_positions();
    for i in 0..7 {
        assert!((m.velocity[i] - (after[i] - before[i]) / DT).abs() < 1e-12);
    }
}

#[test]
fn plant_saturates_motor_torque() {
    let (mut plant, _) = equilibrium(TestPlant::default_config(), [0.0; 5]);
    let limits = plant.drives().torque_limits();
    let kf = plant.drives().torque_per_force();
    // Ball screw: P/(2π·η)·1000 N; gear: 60 N·m/(100·0.9).
    assert!((limits[0] - 0.005 / (2.0 * core::f64::consts::PI * 0.9) * 1000.0).abs() < 1e-12);
    assert!((limits[4] - 60.0 / 90.0).abs() < 1e-12);
    assert!((kf[4] - 1.0 / 90.0).abs() < 1e-15);
    let tau = [1e3, -1e3, 0.0, 0.0, 1e3, 0.0, 0.0];
    plant.step(&tau, DT).unwrap();
    assert_eq!(plant.applied_torques()[0], limits[0]);
    assert_eq!(plant.applied_torques()[1], -limits[1]);
    assert_eq!(plant.applied_torques()[4], limits[4]);
}

#[test]
fn plant_conversions_round_trip() {
    let drives = DriveSet::of::<Robot, 5, PARAMETERS>().unwrap();
    let f = [100.0, -20.0, 3.0, 0.0, 5.0, -700.0, 1.0];
    let back = drives.forces_for_torques(&drives.torques_for_forces(&f));
    assert!(max_abs_diff(&back, &f) < 1e-12);
    let x = [0.4, 0.38, 0.33, 0.31, 0.02, 0.6, 0.58];
    let back = drives.positions_for_motor_angles(&drives.motor_angles_for_positions(&x));
    assert!(max_abs_diff(&back, &x) < 1e-14);
    assert_eq!(
        drives.motor_angles_for_positions(drives.offsets()),
        [0.0; 7]
    );
    let v = [0.01, -0.02, 0.0, 0.1, 0.2, -0.3, 0.0];
    let back = drives.rates_for_motor_velocities(&drives.motor_velocities_for_rates(&v));
    assert!(max_abs_diff(&back, &v) < 1e-15);
}

#[test]
fn plant_parameter_helpers() {
    let nominal = Robot::NOMINAL_PARAMETERS;
    let names = Robot::PARAMETER_NAMES;
    let heavy = scale_masses(&nominal, 1.5).unwrap();
    for (h, n) in heavy.iter().zip(&nominal) {
        assert_eq!(*h, 1.5 * n);
    }
    // Scaling π scales G.
    let (mut g0, mut g1) = ([0.0; 5], [0.0; 5]);
    let q = [0.02, 0.01, 0.3, -0.01, 0.05];
    Robot::gravity_forces(&q, &nominal, &mut g0);
    Robot::gravity_forces(&q, &heavy, &mut g1);
    for j in 0..5 {
        assert!((g1[j] - 1.5 * g0[j]).abs() < 1e-12 * (1.0 + g0[j].abs()));
    }
    let loaded = add_point_mass(&nominal, &names, "A", 2.0).unwrap();
    let a = names.iter().position(|n| *n == "A.mass").unwrap();
    for i in 0..PARAMETERS {
        assert_eq!(loaded[i], nominal[i] + if i == a { 2.0 } else { 0.0 });
    }
    assert!(matches!(
        add_point_mass(&nominal, &names, "D", 1.0),
        Err(ParameterError::UnknownBody { .. })
    ));
    assert!(add_point_mass(&nominal, &names, "nope", 1.0).is_err());
    assert!(add_point_mass(&nominal, &names, "A", f64::NAN).is_err());
    assert!(scale_masses(&nominal, 0.0).is_err());
    assert!(scale_masses(&nominal, f64::INFINITY).is_err());
}

#[test]
fn plant_errors_are_typed() {
    let q = Robot::HOME;
    // Zero inertia: the mass matrix is singular — a typed error, never NaN.
    let mut config = TestPlant::default_config();
    config.parameters = [0.0; PARAMETERS];
    let mut plant = TestPlant::with_config(config, &q, &[0.0; 5], &[0.0; 7]).unwrap();
    assert!(matches!(
        plant.step(&[0.0; 7], DT),
        Err(PlantError::MassMatrix { .. })
    ));

    let mut plant = TestPlant::new_at(&q, &[0.0; 5], &[0.0; 7]).unwrap();
    assert!(matches!(
        plant.step(&[f64::NAN; 7], DT),
        Err(PlantError::NonFiniteInput { .. })
    ));
    assert!(matches!(
        plant.step(&[0.0; 7], 0.0),
        Err(PlantError::InvalidPeriod { .. })
    ));

    // One RK4 step per 50 ms period is far beyond the drivetrain's stability limit.
    let mut config = TestPlant::default_config();
    config.substeps = 1;
    let f = gravity_forces(&q, &config.parameters);
    let mut plant = TestPlant::with_config(config, &q, &[0.0; 5], &f).unwrap();
    let tau = plant.drives().torques_for_forces(&f);
    let mut tau2 = tau;
    tau2[0] += 0.1;
    let mut failed = None;
    for _ in 0..200 {
        if let Err(e) = plant.step(&tau2, 0.05) {
            failed = Some(e);
            break;
        }
    }
    assert!(
        matches!(
            failed,
            Some(PlantError::Diverged { .. } | PlantError::MassMatrix { .. })
        ),
        "{failed:?}"
    );
    assert!(plant.state().is_finite());

    let mut config = TestPlant::default_config();
    config.drives[0].as_mut().unwrap().rotor_inertia = 0.0;
    assert!(matches!(
        TestPlant::with_config(config, &q, &[0.0; 5], &[0.0; 7]),
        Err(PlantError::InvalidDrive { actuator: 0, .. })
    ));
    let mut config = TestPlant::default_config();
    config.substeps = 0;
    assert!(TestPlant::with_config(config, &q, &[0.0; 5], &[0.0; 7]).is_err());
}

#[test]
fn plant_noise_statistics() {
    let mut rng = SplitMix64::new(42);
    let n = 200000;
    let (mut s, mut s2) = (0.0, 0.0);
    for _ in 0..n {
        let z = rng.gaussian();
        s += z;
        s2 += z * z;
    }
    let mean = s / n as f64;
    let var = s2 / n as f64 - mean * mean;
    assert!(mean.abs() < 0.03, "mean {mean}");
    assert!((var - 1.0).abs() < 0.05, "variance {var}");
}

/// A counting allocator, per thread, to check that the step allocates nothing.
mod counting {
    use std::alloc::{GlobalAlloc, Layout, System};
    use std::cell::Cell;

    pub struct Counting;

    thread_local! {
        pub static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
    }

    // SAFETY: delegates to the system allocator; the counter is a const-initialised
    // thread-local without destructor, which does not allocate.
    unsafe impl GlobalAlloc for Counting {
        unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
            ALLOCATIONS.with(|c| c.set(c.get() + 1));
            unsafe { System.alloc(layout) }
        }
        unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
            unsafe { System.dealloc(ptr, layout) }
        }
        unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
            ALLOCATIONS.with(|c| c.set(c.get() + 1));
            unsafe { System.realloc(ptr, layout, new_size) }
        }
    }

    #[global_allocator]
    static GLOBAL: Counting = Counting;
}

#[test]
fn plant_step_does_not_allocate() {
    for integrator in Integrator::ALL {
        let mut config = TestPlant::default_config();
        config.integrator = integrator;
        let (mut plant, tau) = equilibrium(config, [0.001; 5]);
        plant.step(&tau, DT).unwrap();
        let before = counting::ALLOCATIONS.with(|c| c.get());
        for _ in 0..20 {
            plant.step(&tau, DT).unwrap();
        }
        let after = counting::ALLOCATIONS.with(|c| c.get());
        assert_eq!(after - before, 0, "the {} step allocated", integrator.key());
    }
}

#[test]
fn plant_smooth_sign_is_tanh() {
    // Within 2 ulp of f64::tanh (relative 5e-16) over both branches, odd, saturating.
    let mut worst = 0.0f64;
    for i in 0..=200_000 {
        let x = -25.0 + 50.0 * i as f64 / 200_000.0;
        let t = x.tanh();
        let e = (smooth_sign(x) - t).abs() / t.abs().max(f64::MIN_POSITIVE);
        worst = worst.max(e);
        assert_eq!(smooth_sign(-x), -smooth_sign(x));
    }
    assert!(worst <= 5e-16, "smooth_sign off tanh by {worst:e}");
    for x in [
        0.0,
        1e-300,
        1e-9,
        0.625,
        0.6250000001,
        19.0,
        40.0,
        f64::INFINITY,
    ] {
        let e = (smooth_sign(x) - x.tanh()).abs();
        assert!(e <= 5e-16 * x.tanh().abs().max(1e-300), "x = {x}");
    }
    assert!(smooth_sign(f64::NAN).is_nan());
    // The saturated branch returns what the exponential form would: exactly ±1.
    for i in 0..=10_000 {
        let x = 19.0625 + 30.0 * f64::from(i) / 10_000.0;
        let e = (-2.0 * x).exp();
        assert_eq!((1.0 - e) / (1.0 + e), 1.0, "x = {x}");
        assert_eq!(smooth_sign(x), 1.0);
        assert_eq!(smooth_sign(-x), -1.0);
    }
}

#[test]
fn plant_ldl_solve_matches_a_dense_solve() {
    // The factor of forward_dynamics_terms solves M·x = b as nalgebra's Cholesky does.
    let q = [0.01, -0.02, 0.31, 0.015, 0.03];
    let qd = [0.05, -0.02, 0.01, 0.04, -0.1];
    let p = Robot::NOMINAL_PARAMETERS;
    let (mut l, mut jac, mut mass, mut bias) = ([0.0; 7], [[0.0; 5]; 7], [[0.0; 5]; 5], [0.0; 5]);
    Robot::forward_dynamics_terms(&q, &qd, &p, &mut l, &mut jac, &mut mass, &mut bias);
    let m = SMatrix::<f64, 5, 5>::from_fn(|r, c| mass[r][c]);
    let b = [1.0, -2.0, 0.5, 3.0, -0.25];
    let terms = rigid_terms_from(mass, bias, 0.0).unwrap();
    let mut x = b;
    terms.factor.solve_in_place(&mut x);
    let reference = m.cholesky().unwrap().solve(&SVector::<f64, 5>::from(b));
    for i in 0..5 {
        assert!(
            (x[i] - reference[i]).abs() <= 1e-12 * reference.amax(),
            "{x:?} vs {reference}"
        );
    }
    let mut indefinite = mass;
    indefinite[2][2] = -1.0;
    assert!(matches!(
        rigid_terms_from(indefinite, bias, 0.5),
        Err(PlantError::MassMatrix {
            index: 2,
            t: 0.5,
            ..
        })
    ));
}
