//! Forward kinematics of the reference robot (all 7 actuator coordinates → q): from the
//! previous 1 ms period's q along the swing (the control-loop case, target ≤ 2 µs) and from
//! home at seeded random states of the workspace.
//!
//! It measures `parakin-runtime` from this crate because the control-loop case's inputs are
//! samples of this crate's swing trajectory.
//!
//! `cargo bench -p parakin-sim --bench fk`

mod common;

use common::states;
use criterion::Criterion;
use parakin_bench_support::Run;
use parakin_generated::Mechanism as _;
use parakin_generated::three_platform::{ACTUATORS, DOF, PARAMETERS, ThreePlatform};
use parakin_runtime::{FkOptions, ForwardKinematics};
use parakin_sim::trajectory::{SwingTrajectory, Trajectory};
use std::hint::black_box;

type Fk = ForwardKinematics<ThreePlatform, DOF, ACTUATORS, PARAMETERS>;

fn coordinates(q: &[f64; DOF]) -> [f64; ACTUATORS] {
    let mut l = [0.0; ACTUATORS];
    ThreePlatform::actuator_coordinates(q, &mut l);
    l
}

fn forward_kinematics(c: &mut Criterion) {
    let fk = Fk::new(FkOptions::default()).expect("the default options are valid");
    let trajectory = SwingTrajectory::default();
    let warm: Vec<([f64; ACTUATORS], [f64; DOF])> = (0..8)
        .map(|k| {
            let t = 0.37 + 1.93 * k as f64;
            (
                coordinates(&trajectory.sample(t).q),
                trajectory.sample(t - 1e-3).q,
            )
        })
        .collect();
    let cold: Vec<([f64; ACTUATORS], [f64; DOF])> = states()
        .iter()
        .map(|s| (coordinates(&s.q), ThreePlatform::HOME))
        .collect();
    let mut g = c.benchmark_group("forward_kinematics");
    for (name, inputs) in [("previous_period", &warm), ("from_home", &cold)] {
        for (measured, start) in inputs {
            fk.solve(measured, start)
                .expect("the benchmark's solves converge");
        }
        let mut i = 0;
        g.bench_function(name, |b| {
            b.iter(|| {
                let (measured, start) = black_box(&inputs[i % inputs.len()]);
                i += 1;
                black_box(fk.solve(measured, start))
            })
        });
    }
    g.finish();
}

fn main() {
    let mut c = Run::start(env!("CARGO_TARGET_TMPDIR")).criterion();
    forward_kinematics(&mut c);
    c.final_summary();
}
