//! The plant and the experiment: one plant step (1 ms control period = 10 RK4 substeps of
//! the rigid mechanism with drives and sensors; every step from the same state), with M, c
//! and G at every RK4 stage (the default) and once per substep, and with 5 substeps at every
//! stage; and one whole experiment run of one strategy (t = −1…16 s: 17 000 control cycles
//! and plant steps).
//!
//! `cargo bench -p parakin-sim --bench plant`

use criterion::{BatchSize, Criterion};
use parakin_bench_support::Run;
use parakin_generated::three_platform::{ACTUATORS, DOF, PARAMETERS, ThreePlatform};
use parakin_runtime::{ControlConfig, Planner, Strategy};
use parakin_sim::experiment::{RunOptions, Scenario, run_reference};
use parakin_sim::plant::{Plant, RigidUpdate};
use parakin_sim::trajectory::{SwingTrajectory, Trajectory};
use std::hint::black_box;
use std::time::Duration;

const R: usize = ACTUATORS - DOF;

type P = Plant<ThreePlatform, DOF, ACTUATORS, PARAMETERS>;

fn plant(c: &mut Criterion) {
    let planner = Planner::<ThreePlatform, DOF, ACTUATORS, PARAMETERS, R>::new().expect("roles");
    let plan = planner
        .plan(&SwingTrajectory::default().sample(0.37))
        .expect("regular swing");
    let mut g = c.benchmark_group("plant_step");
    for (name, update, substeps) in [
        ("every_stage", RigidUpdate::EveryStage, 10),
        ("every_substep", RigidUpdate::EverySubstep, 10),
        ("every_stage_5_substeps", RigidUpdate::EveryStage, 5),
    ] {
        let mut config = P::default_config();
        config.rigid_update = update;
        config.substeps = substeps;
        let plant =
            P::with_config(config, &plan.state.q, &plan.state.qd, &plan.forces).expect("plant");
        let torques = *plant.applied_torques();
        g.bench_function(name, |b| {
            b.iter_batched_ref(
                || plant.clone(),
                |p| black_box(p.step(black_box(&torques), 1e-3)),
                BatchSize::SmallInput,
            )
        });
    }
    g.finish();

    let mut g = c.benchmark_group("experiment_run");
    g.sample_size(10)
        .measurement_time(Duration::from_secs(30))
        .warm_up_time(Duration::from_millis(1));
    g.bench_function(Strategy::ForcePositionHybrid.key(), |b| {
        b.iter(|| {
            black_box(run_reference(
                Strategy::ForcePositionHybrid,
                Scenario::NOMINAL,
                ControlConfig::default(),
                &RunOptions::default(),
            ))
        })
    });
    g.finish();
}

fn main() {
    let mut c = Run::start(env!("CARGO_TARGET_TMPDIR")).criterion();
    plant(&mut c);
    c.final_summary();
}
