//! The controllers of the reference robot: each strategy's update (networks included) and
//! the full control cycle of one period — `Planner::plan` at the desired state (the kernel
//! cycle's set plus J̇_r·q̇ and the clipping, as the experiment runs it) followed by the
//! update — and, for comparison, `kernel_cycle` followed by the update.
//!
//! It measures `parakin-runtime` from this crate because its inputs are this crate's: the
//! desired states along the swing trajectory, and the measurement and drives of a plant.
//!
//! `cargo bench -p parakin-sim --bench control`

use criterion::Criterion;
use parakin_bench_support::{Run, STATES, measuring};
use parakin_generated::Mechanism as _;
use parakin_generated::three_platform::{ACTUATORS, DOF, PARAMETERS, ThreePlatform};
use parakin_runtime::{ControlConfig, Controller, HybridController, Planner, Strategy};
use parakin_sim::cycle::{ReferenceCycle, kernel_cycle};
use parakin_sim::plant::Plant;
use parakin_sim::trajectory::{State, SwingTrajectory, Trajectory};
use std::hint::black_box;

const R: usize = ACTUATORS - DOF;
const DT: f64 = 1e-3;

fn control(c: &mut Criterion) {
    let planner = Planner::<ThreePlatform, DOF, ACTUATORS, PARAMETERS, R>::new().expect("roles");
    let trajectory = SwingTrajectory::default();
    // Desired states along the swing and their plans; the measurement of a plant started
    // on the first of them.
    let samples: Vec<State<DOF>> = (0..STATES)
        .map(|k| trajectory.sample(0.37 + 1.93 * k as f64))
        .collect();
    let plans: Vec<_> = samples
        .iter()
        .map(|s| planner.plan(s).expect("regular swing"))
        .collect();
    let plant = Plant::<ThreePlatform, DOF, ACTUATORS, PARAMETERS>::new_at(
        &plans[0].state.q,
        &plans[0].state.qd,
        &plans[0].forces,
    )
    .expect("plant");
    let measurement = *plant.measurement();
    let controller = |strategy| {
        HybridController::<DOF, ACTUATORS, R>::new(
            strategy,
            ControlConfig::default(),
            plant.drives(),
            &ThreePlatform::ROLES,
        )
        .expect("the reference robot's roles fit")
    };

    let mut g = c.benchmark_group("controller_update");
    for strategy in Strategy::ALL {
        let mut ctl = controller(strategy);
        let mut i = 0;
        g.bench_function(strategy.key(), |b| {
            b.iter(|| {
                let plan = black_box(&plans[i % plans.len()]);
                i += 1;
                black_box(ctl.update(plan, black_box(&measurement), DT))
            })
        });
    }
    g.finish();

    let mut g = c.benchmark_group("control_cycle");
    for strategy in Strategy::ALL {
        let mut ctl = controller(strategy);
        let mut i = 0;
        g.bench_function(strategy.key(), |b| {
            b.iter(|| {
                let s = black_box(&samples[i % samples.len()]);
                i += 1;
                let plan = planner.plan(s).expect("regular swing");
                black_box(ctl.update(&plan, black_box(&measurement), DT))
            })
        });
    }
    g.finish();

    // The kernel cycle's exact set, then an update with the stored plan.
    let mut g = c.benchmark_group("kernel_cycle_and_update");
    let mut ctl = controller(Strategy::SynchronousCoordination);
    let mut out = ReferenceCycle::zeros();
    let mut i = 0;
    g.bench_function(Strategy::SynchronousCoordination.key(), |b| {
        b.iter(|| {
            let k = i % samples.len();
            i += 1;
            let _ = kernel_cycle(&planner, black_box(&samples[k]), &mut out);
            black_box(&out);
            black_box(ctl.update(&plans[k], black_box(&measurement), DT))
        })
    });
    g.finish();
}

fn main() {
    let mut c = Run::start(env!("CARGO_TARGET_TMPDIR")).criterion();
    control(&mut c);
    c.final_summary();
    if measuring() {
        println!("(controller_update: the update alone; control_cycle: Planner::plan + update)");
    }
}
