//! The naive column of the kernel table: nalgebra and finite differences
//! ([`parakin_sim::cycle::naive`]), one job per row it has a counterpart for.

use super::inputs::DynamicState;
use super::rows::KernelRow;
use super::timer::{Job, cycling};
use crate::cli::CliError;
use parakin_sim::cycle::naive::NaiveModel;
use std::hint::black_box;

/// The naive model's jobs at `states`, its kernel cycle checked once at the first.
pub(super) fn jobs<'a>(
    model: &'a NaiveModel,
    states: &'a [DynamicState],
) -> Result<Vec<(KernelRow, Job<'a>)>, CliError> {
    let (q, qd, qdd) = states
        .first()
        .ok_or_else(|| CliError::Message("no benchmark states".into()))?;
    model
        .kernel_cycle(q, qd, qdd)
        .map_err(|e| CliError::Message(format!("naive kernel cycle: {e}")))?;
    Ok(KernelRow::all()
        .filter_map(|row| job(row, model, states).map(|j| (row, j)))
        .collect())
}

/// The job of `row`, if the naive model has its counterpart: none for the distribution
/// (timed on the compiled cycles alone) or forward_dynamics_terms (the plant runs only on
/// generated or interpreted kernels).
fn job<'a>(row: KernelRow, model: &'a NaiveModel, states: &'a [DynamicState]) -> Option<Job<'a>> {
    Some(match row {
        KernelRow::Distribution
        | KernelRow::DistributionGeneral
        | KernelRow::ForwardDynamicsTerms => return None,
        KernelRow::Poses => on(model, states, |m, q, _, _| {
            let k = m.kinematics(q);
            let axes: Vec<_> = k.limbs.iter().map(|(f, t)| (t - f).normalize()).collect();
            black_box((k, axes));
        }),
        KernelRow::ActuatorCoordinates => on(model, states, |m, q, _, _| {
            black_box(m.actuator_coordinates(q));
        }),
        KernelRow::ActuatorJacobian => on(model, states, |m, q, _, _| {
            black_box(m.actuator_jacobian(q));
        }),
        KernelRow::JacobianRateTimesQd => on(model, states, |m, q, qd, _| {
            black_box(m.actuator_jacobian_rate_times_qd(q, qd));
        }),
        KernelRow::MassMatrix => on(model, states, |m, q, _, _| {
            black_box(m.mass_matrix(q));
        }),
        KernelRow::CoriolisForces => on(model, states, |m, q, qd, _| {
            black_box(m.coriolis_forces(q, qd));
        }),
        KernelRow::GravityForces => on(model, states, |m, q, _, _| {
            black_box(m.gravity_forces(q));
        }),
        KernelRow::InverseDynamics => on(model, states, |m, q, qd, qdd| {
            black_box(m.inverse_dynamics(q, qd, qdd));
        }),
        KernelRow::DynamicsCycle => on(model, states, |m, q, qd, qdd| {
            black_box(m.dynamics(q, qd, qdd));
        }),
        KernelRow::KernelCycle => on(model, states, |m, q, qd, qdd| {
            let _ = black_box(m.kernel_cycle(q, qd, qdd));
        }),
    })
}

/// A job calling `f` on the model and each of `states` in turn.
fn on<'a>(
    model: &'a NaiveModel,
    states: &'a [DynamicState],
    f: impl Fn(&NaiveModel, &[f64], &[f64], &[f64]) + 'a,
) -> Job<'a> {
    cycling(states, move |(q, qd, qdd)| f(model, q, qd, qdd))
}
