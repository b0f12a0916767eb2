//! The distribution and coordination of the reference robot from J_r and τ_req (computed
//! outside the timing at seeded states): the fixed-size `Distributor` (`fixed`), the slice
//! form the interpreter uses with run-time dimensions (`slices`), and nalgebra's dynamic
//! factorisations (`nalgebra`: LU for f_nr and K_c, Cholesky for f_r and K_sync).
//!
//! It measures `parakin-distribution` from `parakin-runtime`, which re-exports it, because
//! its inputs are the planner's kernel cycles at the seeded states (`Planner`,
//! `kernel_cycle`, `SeededStates`), which a bench of the distribution crate could not reach
//! without a dev-dependency on the crate that depends on it.
//!
//! `cargo bench -p parakin-runtime --bench distribution`

use criterion::Criterion;
use nalgebra::{DMatrix, DVector};
use parakin_bench_support::{Run, SEED, STATES};
use parakin_generated::Mechanism as _;
use parakin_generated::three_platform::{ACTUATORS, DOF, PARAMETERS, ThreePlatform};
use parakin_runtime::distribution::{
    Dims, DistributionSettings, Distributor, clip_to_limits, coordination_matrix,
    minimum_norm_forces, non_redundant_and_coordination, non_redundant_forces, synchronous_gain,
};
use parakin_runtime::{KernelCycle, Planner, SeededStates, kernel_cycle};
use std::cell::Cell;
use std::hint::black_box;

const R: usize = ACTUATORS - DOF;
const FUNCTIONS: [&str; 3] = ["fixed", "slices", "nalgebra"];
const GROUPS: [&str; 7] = [
    "distribution_f_nr",
    "distribution_f_r",
    "distribution_K_c",
    "distribution_f_nr_and_K_c",
    "distribution_K_sync",
    "distribution_bounded",
    "distribution_all",
];

struct Input {
    jr: [[f64; DOF]; ACTUATORS],
    tau: [f64; DOF],
    kc: [[f64; R]; DOF],
    jr_dyn: DMatrix<f64>,
    tau_dyn: DVector<f64>,
    kc_dyn: DMatrix<f64>,
}

fn nalgebra_f_nr(x: &Input, position: &[usize]) -> Option<DVector<f64>> {
    x.jr_dyn
        .select_rows(position)
        .transpose()
        .lu()
        .solve(&x.tau_dyn)
}

fn nalgebra_f_r(x: &Input) -> Option<DVector<f64>> {
    let gram = (x.jr_dyn.transpose() * &x.jr_dyn).cholesky()?;
    Some(&x.jr_dyn * gram.solve(&x.tau_dyn))
}

fn nalgebra_kc(x: &Input, position: &[usize], force: &[usize]) -> Option<DMatrix<f64>> {
    let jd = x.jr_dyn.select_rows(position);
    jd.transpose()
        .lu()
        .solve(&x.jr_dyn.select_rows(force).transpose())
}

fn nalgebra_ksync(kc: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let (n, r) = kc.shape();
    let kt_we = kc.transpose() * DMatrix::<f64>::identity(n, n);
    Some(
        (&kt_we * kc + DMatrix::<f64>::identity(r, r) * 1e-3)
            .cholesky()?
            .solve(&kt_we),
    )
}

fn distribution(c: &mut Criterion) {
    let planner = Planner::<ThreePlatform, DOF, ACTUATORS, PARAMETERS, R>::new()
        .expect("reference partition");
    let d: Distributor<DOF, ACTUATORS, R> = planner.distributor;
    let (position, force) = (d.partition.position, d.partition.force);
    let settings = DistributionSettings::default();
    let inputs: Vec<Input> = SeededStates::new(&ThreePlatform::RANGES, SEED)
        .take(STATES)
        .map(|s| {
            let mut k = KernelCycle::zeros();
            kernel_cycle(&planner, &s, &mut k).expect("regular states");
            Input {
                jr: k.jr,
                tau: k.tau_req,
                kc: k.kc,
                jr_dyn: DMatrix::from_row_slice(ACTUATORS, DOF, k.jr.as_flattened()),
                tau_dyn: DVector::from_column_slice(&k.tau_req),
                kc_dyn: DMatrix::from_row_slice(DOF, R, k.kc.as_flattened()),
            }
        })
        .collect();
    // The slice form with run-time dimensions, as the interpreter calls it.
    let position_dyn = position.to_vec();
    let force_dyn = force.to_vec();
    let dims = Dims {
        actuators: ACTUATORS,
        dof: DOF,
        position: &position_dyn,
        force: &force_dyn,
    };
    let we = vec![1.0; DOF];
    let wu = vec![1e-3; R];
    let limits = ThreePlatform::LIMITS;
    // Limits that make the bounded distribution search (90 % of the largest |f_r|).
    let tight: Vec<[f64; ACTUATORS]> = inputs
        .iter()
        .map(|x| {
            let f = d.minimum_norm(&x.jr, &x.tau).expect("regular");
            let largest = f.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            [0.9 * largest; ACTUATORS]
        })
        .collect();

    for group in GROUPS {
        let mut g = c.benchmark_group(group);
        let counter = Cell::new(0usize);
        let pick = || {
            let k = counter.get();
            counter.set(k + 1);
            k % inputs.len()
        };
        g.bench_function("fixed", |b| {
            b.iter(|| {
                let k = pick();
                let x = black_box(&inputs[k]);
                match group {
                    "distribution_f_nr" => {
                        let _ = black_box(d.non_redundant(&x.jr, &x.tau));
                    }
                    "distribution_f_r" => {
                        let _ = black_box(d.minimum_norm(&x.jr, &x.tau));
                    }
                    "distribution_K_c" => {
                        let _ = black_box(d.coordination(&x.jr));
                    }
                    "distribution_f_nr_and_K_c" => {
                        let _ = black_box(d.non_redundant_and_coordination(&x.jr, &x.tau));
                    }
                    "distribution_K_sync" => {
                        let _ = black_box(Distributor::<DOF, ACTUATORS, R>::synchronous(
                            &x.kc,
                            &planner.we,
                            &planner.wu,
                        ));
                    }
                    "distribution_bounded" => {
                        let _ = black_box(d.bounded(&x.jr, &x.tau, &tight[k]));
                    }
                    _ => {
                        let (f_nr, kc) = d
                            .non_redundant_and_coordination(&x.jr, &x.tau)
                            .unwrap_or(([0.0; DOF], [[0.0; R]; DOF]));
                        let mut f_r = d.minimum_norm(&x.jr, &x.tau).unwrap_or([0.0; ACTUATORS]);
                        clip_to_limits(&mut f_r, &limits);
                        let ks = Distributor::<DOF, ACTUATORS, R>::synchronous(
                            &kc,
                            &planner.we,
                            &planner.wu,
                        );
                        let _ = black_box((f_nr, f_r, kc, ks));
                    }
                }
            })
        });
        g.bench_function("slices", |b| {
            b.iter(|| {
                let k = pick();
                let x = black_box(&inputs[k]);
                let jr = x.jr.as_flattened();
                let (mut f_nr, mut f_r, mut kc, mut ks) =
                    ([0.0; DOF], [0.0; ACTUATORS], [0.0; DOF * R], [0.0; R * DOF]);
                match group {
                    "distribution_f_nr" => {
                        let _ = non_redundant_forces(jr, &dims, &x.tau, &settings, &mut f_nr);
                    }
                    "distribution_f_r" => {
                        let _ = minimum_norm_forces(jr, &dims, &x.tau, &settings, &mut f_r);
                    }
                    "distribution_K_c" => {
                        let _ = coordination_matrix(jr, &dims, &settings, &mut kc);
                    }
                    "distribution_f_nr_and_K_c" => {
                        let _ = non_redundant_and_coordination(
                            jr, &dims, &x.tau, &settings, &mut f_nr, &mut kc,
                        );
                    }
                    "distribution_K_sync" => {
                        let _ = synchronous_gain(x.kc.as_flattened(), &we, &wu, &mut ks);
                    }
                    "distribution_bounded" => {
                        let _ = parakin_runtime::distribution::bounded_forces(
                            jr, &dims, &x.tau, &tight[k], &settings, &mut f_r,
                        );
                    }
                    _ => {
                        let _ = non_redundant_and_coordination(
                            jr, &dims, &x.tau, &settings, &mut f_nr, &mut kc,
                        );
                        let _ = minimum_norm_forces(jr, &dims, &x.tau, &settings, &mut f_r);
                        clip_to_limits(&mut f_r, &limits);
                        let _ = synchronous_gain(&kc, &we, &wu, &mut ks);
                    }
                }
                black_box((f_nr, f_r, kc, ks));
            })
        });
        if group != "distribution_bounded" {
            g.bench_function("nalgebra", |b| {
                b.iter(|| {
                    let x = black_box(&inputs[pick()]);
                    match group {
                        "distribution_f_nr" => {
                            black_box(nalgebra_f_nr(x, &position));
                        }
                        "distribution_f_r" => {
                            black_box(nalgebra_f_r(x));
                        }
                        "distribution_K_c" => {
                            black_box(nalgebra_kc(x, &position, &force));
                        }
                        "distribution_f_nr_and_K_c" => {
                            // One LU for both, as the fixed and slice forms do.
                            let lu = x.jr_dyn.select_rows(&position).transpose().lu();
                            let f_nr = lu.solve(&x.tau_dyn);
                            let kc = lu.solve(&x.jr_dyn.select_rows(&force).transpose());
                            black_box((f_nr, kc));
                        }
                        "distribution_K_sync" => {
                            black_box(nalgebra_ksync(&x.kc_dyn));
                        }
                        _ => {
                            let lu = x.jr_dyn.select_rows(&position).transpose().lu();
                            let f_nr = lu.solve(&x.tau_dyn);
                            let kc = lu.solve(&x.jr_dyn.select_rows(&force).transpose());
                            let f_r = nalgebra_f_r(x).map(|f| {
                                DVector::from_iterator(
                                    ACTUATORS,
                                    f.iter().zip(&limits).map(|(v, l)| v.clamp(-l, *l)),
                                )
                            });
                            let ks = kc.as_ref().and_then(nalgebra_ksync);
                            black_box((f_nr, f_r, kc, ks));
                        }
                    }
                })
            });
        }
        g.finish();
    }
}

fn main() {
    let run = Run::start(env!("CARGO_TARGET_TMPDIR"));
    let mut c = run.criterion();
    distribution(&mut c);
    c.final_summary();
    run.print_ratios("distribution", &GROUPS, &FUNCTIONS);
}
