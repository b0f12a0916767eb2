//! The generated column of the kernel table: the compiled reference kernels, the
//! distribution and the kernel cycle, one job per row.

use super::rows::KernelRow;
use super::states::R;
use super::timer::{Job, cycling};
use parakin_generated::Mechanism as _;
use parakin_generated::three_platform::{ACTUATORS, DOF, ThreePlatform as K};
use parakin_runtime::distribution::fixed::cycle_forces;
use parakin_runtime::distribution::{
    Dims, DistributionSettings, minimum_norm_forces, non_redundant_and_coordination,
    synchronous_gain,
};
use parakin_sim::cycle::{ReferenceCycle, ReferencePlanner, kernel_cycle};
use parakin_sim::trajectory::State;
use std::hint::black_box;

/// The compiled reference kernels at `states`, one job per row; `cycles` are kernel cycles
/// at `states` (the distribution row's inputs).
pub(super) fn jobs<'a>(
    states: &'a [State<DOF>],
    cycles: &'a [ReferenceCycle],
    planner: &'a ReferencePlanner,
) -> Vec<(KernelRow, Job<'a>)> {
    KernelRow::all()
        .map(|row| (row, job(row, states, cycles, planner)))
        .collect()
}

/// The job of `row`: one call of its compiled kernels (or of the distribution, or of the
/// kernel cycle) per call.
fn job<'a>(
    row: KernelRow,
    states: &'a [State<DOF>],
    cycles: &'a [ReferenceCycle],
    planner: &'a ReferencePlanner,
) -> Job<'a> {
    let p = || black_box(&K::NOMINAL_PARAMETERS);
    match row {
        KernelRow::Poses => cycling(states, |s| {
            for b in 0..K::BODY_NAMES.len() {
                black_box(K::body_pose(&s.q, b));
            }
            for l in 0..K::LIMB_NAMES.len() {
                black_box(K::limb_pose(&s.q, l));
            }
        }),
        KernelRow::ActuatorCoordinates => cycling(states, |s| {
            let mut o = [0.0; ACTUATORS];
            K::actuator_coordinates(&s.q, &mut o);
            black_box(o);
        }),
        KernelRow::ActuatorJacobian => cycling(states, |s| {
            let mut o = [[0.0; DOF]; ACTUATORS];
            K::actuator_jacobian(&s.q, &mut o);
            black_box(o);
        }),
        KernelRow::JacobianRateTimesQd => cycling(states, |s| {
            let mut o = [0.0; ACTUATORS];
            K::actuator_jacobian_rate_times_qd(&s.q, &s.qd, &mut o);
            black_box(o);
        }),
        KernelRow::MassMatrix => cycling(states, move |s| {
            let mut o = [[0.0; DOF]; DOF];
            K::mass_matrix(&s.q, p(), &mut o);
            black_box(o);
        }),
        KernelRow::CoriolisForces => cycling(states, move |s| {
            let mut o = [0.0; DOF];
            K::coriolis_forces(&s.q, &s.qd, p(), &mut o);
            black_box(o);
        }),
        KernelRow::GravityForces => cycling(states, move |s| {
            let mut o = [0.0; DOF];
            K::gravity_forces(&s.q, p(), &mut o);
            black_box(o);
        }),
        KernelRow::InverseDynamics => cycling(states, move |s| {
            let mut o = [0.0; DOF];
            K::inverse_dynamics(&s.q, &s.qd, &s.qdd, p(), &mut o);
            black_box(o);
        }),
        KernelRow::DynamicsCycle => cycling(states, move |s| {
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
                &s.q,
                &s.qd,
                &s.qdd,
                p(),
                &mut o.0,
                &mut o.1,
                &mut o.2,
                &mut o.3,
                &mut o.4,
                &mut o.5,
                &mut o.6,
            );
            black_box(o);
        }),
        KernelRow::ForwardDynamicsTerms => cycling(states, move |s| {
            let mut o = (
                [0.0; ACTUATORS],
                [[0.0; DOF]; ACTUATORS],
                [[0.0; DOF]; DOF],
                [0.0; DOF],
            );
            K::forward_dynamics_terms(&s.q, &s.qd, p(), &mut o.0, &mut o.1, &mut o.2, &mut o.3);
            black_box(o);
        }),
        KernelRow::Distribution => distribution(cycles, planner),
        KernelRow::DistributionGeneral => general_distribution(cycles, planner),
        KernelRow::KernelCycle => {
            let mut c = ReferenceCycle::zeros();
            cycling(states, move |s| {
                let _ = black_box(kernel_cycle(planner, s, &mut c));
                black_box(&c);
            })
        }
    }
}

/// The distribution row: f_nr + K_c, f_r and K_sync from the J_r and τ_req of `cycles`, by
/// the fixed-size function the kernel cycle calls.
fn distribution<'a>(cycles: &'a [ReferenceCycle], planner: &'a ReferencePlanner) -> Job<'a> {
    let partition = planner.distributor.partition;
    let settings = DistributionSettings::default();
    cycling(cycles, move |c| {
        let (mut f_nr, mut kc, mut f_r, mut ks) = (
            [0.0; DOF],
            [[0.0; R]; DOF],
            [0.0; ACTUATORS],
            [[0.0; DOF]; R],
        );
        let _ = cycle_forces(
            &c.jr,
            &c.tau_req,
            &partition,
            &planner.distributor.pivots,
            &settings,
            &planner.we,
            &planner.wu,
            &mut f_nr,
            &mut kc,
            &mut f_r,
            &mut ks,
        );
        black_box((f_nr, kc, f_r, ks));
    })
}

/// The general distribution row: the same by the slice functions, whose sizes are known at
/// run time only.
fn general_distribution<'a>(
    cycles: &'a [ReferenceCycle],
    planner: &'a ReferencePlanner,
) -> Job<'a> {
    let partition = planner.distributor.partition;
    let settings = DistributionSettings::default();
    cycling(cycles, move |c| {
        let dims = Dims {
            actuators: ACTUATORS,
            dof: DOF,
            position: &partition.position,
            force: &partition.force,
        };
        let (mut f_nr, mut kc, mut f_r, mut ks) =
            ([0.0; DOF], [0.0; DOF * R], [0.0; ACTUATORS], [0.0; R * DOF]);
        let jr = c.jr.as_flattened();
        let _ =
            non_redundant_and_coordination(jr, &dims, &c.tau_req, &settings, &mut f_nr, &mut kc);
        let _ = minimum_norm_forces(jr, &dims, &c.tau_req, &settings, &mut f_r);
        let _ = synchronous_gain(&kc, &planner.we, &planner.wu, &mut ks);
        black_box((f_nr, kc, f_r, ks));
    })
}
