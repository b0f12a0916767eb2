//! Every kernel of the reference robot (the fused `dynamics_cycle` and
//! `forward_dynamics_terms` too) and the kernel cycle, each in three implementations:
//! `generated` (the compiled kernels), `interpreted` (the same expression graph as codegen
//! tapes, registers preallocated) and `nalgebra_fd` (nalgebra dynamic matrices and finite
//! differences, `parakin_sim::cycle::naive`; none for `forward_dynamics_terms`, the plant's
//! kernel). After the run the ratios to `generated` are printed from criterion's estimates.
//!
//! It sits beside its baselines: the interpreted tapes and the naive model are this crate's,
//! and a bench of `parakin-generated` could not reach them without a dev-dependency on this
//! crate, which depends on it.
//!
//! `cargo bench -p parakin-sim --bench kernels`

mod common;

use common::states;
use criterion::Criterion;
use parakin_bench_support::Run;
use parakin_codegen::derive::{KernelSet, kernel_set};
use parakin_codegen::symbolic::Inputs;
use parakin_generated::Mechanism as _;
use parakin_generated::three_platform::{ACTUATORS, DOF, ThreePlatform as K};
use parakin_sim::cycle::naive::NaiveModel;
use parakin_sim::cycle::{
    InterpretedCycle, ReferenceCycle, ReferencePlanner, TapeKernel, kernel_cycle,
};
use std::hint::black_box;

const FUNCTIONS: [&str; 3] = ["generated", "interpreted", "nalgebra_fd"];

/// The seeded states as vectors, for the interpreted and nalgebra baselines.
fn dynamic_states() -> Vec<(Vec<f64>, Vec<f64>, Vec<f64>)> {
    states()
        .iter()
        .map(|s| (s.q.to_vec(), s.qd.to_vec(), s.qdd.to_vec()))
        .collect()
}

/// (group, the kernels of the set it evaluates).
const GROUPS: [(&str, &[&str]); 10] = [
    ("kernel_poses", &[]),
    ("kernel_L", &["actuator_coordinates"]),
    ("kernel_J_r", &["actuator_jacobian"]),
    ("kernel_Jdot_qd", &["actuator_jacobian_rate_times_qd"]),
    ("kernel_M", &["mass_matrix"]),
    ("kernel_c", &["coriolis_forces"]),
    ("kernel_G", &["gravity_forces"]),
    ("kernel_inverse_dynamics", &["inverse_dynamics"]),
    ("kernel_dynamics_cycle", &["dynamics_cycle"]),
    // The plant's kernel: no nalgebra + FD counterpart (`parakin bench` has none either).
    ("kernel_forward_dynamics_terms", &["forward_dynamics_terms"]),
];

fn tapes(set: &KernelSet, group: &str, names: &[&str]) -> Vec<TapeKernel> {
    if group == "kernel_poses" {
        set.kernels
            .iter()
            .filter(|k| k.name.starts_with("body_pose_") || k.name.starts_with("limb_pose_"))
            .filter_map(|k| TapeKernel::new(set, &k.name))
            .collect()
    } else {
        names
            .iter()
            .map(|n| TapeKernel::new(set, n).expect("always derived"))
            .collect()
    }
}

fn generated(group: &str, s: &parakin_sim::trajectory::State<DOF>) {
    let p = black_box(&K::NOMINAL_PARAMETERS);
    match group {
        "kernel_poses" => {
            for b in 0..K::BODY_NAMES.len() {
                black_box(K::body_pose(&s.q, b));
            }
            for l in 0..K::LIMB_NAMES.len() {
                black_box(K::limb_pose(&s.q, l));
            }
        }
        "kernel_L" => {
            let mut o = [0.0; ACTUATORS];
            K::actuator_coordinates(&s.q, &mut o);
            black_box(o);
        }
        "kernel_J_r" => {
            let mut o = [[0.0; DOF]; ACTUATORS];
            K::actuator_jacobian(&s.q, &mut o);
            black_box(o);
        }
        "kernel_Jdot_qd" => {
            let mut o = [0.0; ACTUATORS];
            K::actuator_jacobian_rate_times_qd(&s.q, &s.qd, &mut o);
            black_box(o);
        }
        "kernel_M" => {
            let mut o = [[0.0; DOF]; DOF];
            K::mass_matrix(&s.q, p, &mut o);
            black_box(o);
        }
        "kernel_c" => {
            let mut o = [0.0; DOF];
            K::coriolis_forces(&s.q, &s.qd, p, &mut o);
            black_box(o);
        }
        "kernel_G" => {
            let mut o = [0.0; DOF];
            K::gravity_forces(&s.q, p, &mut o);
            black_box(o);
        }
        "kernel_dynamics_cycle" => {
            let mut o = (
                [0.0; ACTUATORS],
                [[0.0; DOF]; ACTUATORS],
                [0.0; ACTUATORS],
                [[0.0; DOF]; DOF],
                [0.0; DOF],
                [0.0; DOF],
                [0.0; DOF],
            );
            K::dynamics_cycle(
                &s.q, &s.qd, &s.qdd, p, &mut o.0, &mut o.1, &mut o.2, &mut o.3, &mut o.4, &mut o.5,
                &mut o.6,
            );
            black_box(o);
        }
        "kernel_forward_dynamics_terms" => {
            let mut o = (
                [0.0; ACTUATORS],
                [[0.0; DOF]; ACTUATORS],
                [[0.0; DOF]; DOF],
                [0.0; DOF],
            );
            K::forward_dynamics_terms(&s.q, &s.qd, p, &mut o.0, &mut o.1, &mut o.2, &mut o.3);
            black_box(o);
        }
        _ => {
            let mut o = [0.0; DOF];
            K::inverse_dynamics(&s.q, &s.qd, &s.qdd, p, &mut o);
            black_box(o);
        }
    }
}

fn naive(model: &NaiveModel, group: &str, (q, qd, qdd): (&[f64], &[f64], &[f64])) {
    match group {
        "kernel_poses" => {
            let k = model.kinematics(q);
            let axes: Vec<_> = k.limbs.iter().map(|(f, t)| (t - f).normalize()).collect();
            black_box((k, axes));
        }
        "kernel_L" => {
            black_box(model.actuator_coordinates(q));
        }
        "kernel_J_r" => {
            black_box(model.actuator_jacobian(q));
        }
        "kernel_Jdot_qd" => {
            black_box(model.actuator_jacobian_rate_times_qd(q, qd));
        }
        "kernel_M" => {
            black_box(model.mass_matrix(q));
        }
        "kernel_c" => {
            black_box(model.coriolis_forces(q, qd));
        }
        "kernel_G" => {
            black_box(model.gravity_forces(q));
        }
        "kernel_dynamics_cycle" => {
            black_box(model.dynamics(q, qd, qdd));
        }
        _ => {
            black_box(model.inverse_dynamics(q, qd, qdd));
        }
    }
}

fn kernels(c: &mut Criterion) {
    let mechanism = parakin_model::reference();
    let set = kernel_set(&mechanism);
    let params: Vec<f64> = set.parameters.iter().map(|p| p.nominal).collect();
    let model = NaiveModel::new(&mechanism);
    let states = states();
    let dynamic = dynamic_states();
    for (group, names) in GROUPS {
        let mut g = c.benchmark_group(group);
        let mut i = 0;
        g.bench_function("generated", |b| {
            b.iter(|| {
                let s = black_box(&states[i % states.len()]);
                i += 1;
                generated(group, s);
            })
        });
        let mut tapes = tapes(&set, group, names);
        let mut i = 0;
        g.bench_function("interpreted", |b| {
            b.iter(|| {
                let (q, qd, qdd) = black_box(&dynamic[i % dynamic.len()]);
                i += 1;
                let inputs = Inputs {
                    q,
                    qd,
                    qdd,
                    params: black_box(&params),
                };
                for t in tapes.iter_mut() {
                    black_box(t.eval(&inputs));
                }
            })
        });
        if group != "kernel_forward_dynamics_terms" {
            let mut i = 0;
            g.bench_function("nalgebra_fd", |b| {
                b.iter(|| {
                    let (q, qd, qdd) = black_box(&dynamic[i % dynamic.len()]);
                    i += 1;
                    naive(&model, group, (q, qd, qdd));
                })
            });
        }
        g.finish();
    }

    // The kernel cycle: L, J_r, M, c, G, τ_req, f_nr, f_r, K_c, K_sync from one state.
    let mut g = c.benchmark_group("kernel_cycle");
    let planner = ReferencePlanner::new().expect("reference partition");
    let mut out = ReferenceCycle::zeros();
    let mut i = 0;
    g.bench_function("generated", |b| {
        b.iter(|| {
            let s = black_box(&states[i % states.len()]);
            i += 1;
            let _ = black_box(kernel_cycle(&planner, s, &mut out));
            black_box(&out);
        })
    });
    let mut cycle = InterpretedCycle::new(&mechanism, &set);
    let mut i = 0;
    g.bench_function("interpreted", |b| {
        b.iter(|| {
            let (q, qd, qdd) = black_box(&dynamic[i % dynamic.len()]);
            i += 1;
            let _ = black_box(cycle.run(q, qd, qdd));
            black_box(cycle.f_r());
        })
    });
    let mut i = 0;
    g.bench_function("nalgebra_fd", |b| {
        b.iter(|| {
            let (q, qd, qdd) = black_box(&dynamic[i % dynamic.len()]);
            i += 1;
            let _ = black_box(model.kernel_cycle(q, qd, qdd));
        })
    });
    g.finish();
}

fn main() {
    let run = Run::start(env!("CARGO_TARGET_TMPDIR"));
    let mut c = run.criterion();
    kernels(&mut c);
    c.final_summary();
    let mut groups: Vec<&str> = GROUPS.iter().map(|(g, _)| *g).collect();
    groups.push("kernel_cycle");
    run.print_ratios("kernels", &groups, &FUNCTIONS);
}
