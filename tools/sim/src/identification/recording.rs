//! Step 2 of the identification: the excitation runs on the plant of a scenario under the
//! force–position hybrid controller, and only what its sensors report and the
//! controller's own commands are kept ([`record`] → [`Record`]); and the plant's own
//! values, for the report's truth error only ([`truth`]).

use super::options::Options;
use crate::error::IdentificationError;
use crate::plant::{Plant, PlantError};
use crate::scenario::{RunOptions, Scenario, hybrid_controller, scenario_plant};
use crate::trajectory::Trajectory;
use parakin_kernel::Mechanism;
use parakin_runtime::{ControlConfig, Controller, DriveSet, Measurement, Planner, Strategy};

/// What was recorded of one run: sample k at `first + k·dt`.
#[derive(Debug, Clone, PartialEq)]
pub struct Record<const A: usize> {
    /// Time of the first sample, s.
    pub first: f64,
    /// Sampling interval, s.
    pub dt: f64,
    /// The measurements.
    pub measurements: Vec<Measurement<A>>,
    /// The motor torque commands held over the period that ends at each sample, after the
    /// drives' saturation (what the controller knows it sent).
    pub torques: Vec<[f64; A]>,
}

/// The plant's own values, for the report's truth error only.
#[derive(Debug, Clone, PartialEq)]
pub struct Truth<const A: usize, const P: usize> {
    /// π_plant.
    pub parameters: [f64; P],
    /// The plant's drives.
    pub drives: DriveSet<A>,
}

/// The plant of `scenario`: π_plant as `experiment::run` builds it.
fn plant_parameters<M: Mechanism<N, A, P>, const N: usize, const A: usize, const P: usize>(
    scenario: &Scenario,
) -> Result<[f64; P], IdentificationError> {
    Ok(crate::scenario::plant_parameters::<M, N, A, P>(scenario)?)
}

/// The plant's values in `scenario` (for the report only).
pub fn truth<M: Mechanism<N, A, P>, const N: usize, const A: usize, const P: usize>(
    scenario: &Scenario,
) -> Result<Truth<A, P>, IdentificationError> {
    let config = Plant::<M, N, A, P>::default_config();
    Ok(Truth {
        parameters: plant_parameters::<M, N, A, P>(scenario)?,
        drives: DriveSet::<A>::of::<M, N, P>()
            .and_then(|d| d.with_drives(&config.drives))
            .map_err(PlantError::from)?,
    })
}

/// Runs `trajectory` on the plant of `scenario` under the force–position hybrid
/// controller from `options.start`, and records the samples of t ∈ (0, duration].
pub fn record<M, const N: usize, const A: usize, const P: usize, const R: usize>(
    trajectory: &impl Trajectory<N>,
    scenario: &Scenario,
    options: &Options,
) -> Result<Record<A>, IdentificationError>
where
    M: Mechanism<N, A, P>,
{
    let mut planner = Planner::<M, N, A, P, R>::new()?;
    let mut plan = planner.plan(&trajectory.sample(options.start))?;
    let run = RunOptions {
        dt: options.dt,
        substeps: options.substeps,
        // The excitation run keeps the reference integrator at its own substeps.
        integrator: crate::plant::Integrator::Rk4,
        start: options.start,
        end: options.duration,
        noise: options.noise,
        seed: options.seed,
        ..RunOptions::default()
    };
    let mut plant = scenario_plant::<M, N, A, P, R>(scenario, &run, &plan)?;
    let control = ControlConfig {
        known_friction: scenario.known_friction,
        ..ControlConfig::default()
    };
    // The controller's drive model is the spec's (what it knows), not the plant's.
    let drives = DriveSet::<A>::of::<M, N, P>().map_err(PlantError::from)?;
    let mut controller = hybrid_controller::<M, N, A, P, R>(
        options.gains,
        Strategy::ForcePositionHybrid,
        control,
        &drives,
        &mut planner,
        &plan.state.q,
        options.dt,
    )?;
    let mut measurement = *plant.measurement();
    let steps = ((options.duration - options.start) / options.dt).round() as usize;
    let mut out = Record {
        first: options.dt,
        dt: options.dt,
        measurements: Vec::new(),
        torques: Vec::new(),
    };
    for k in 0..steps {
        let torques = drives.saturate(&controller.update(&plan, &measurement, options.dt));
        measurement = plant.step(&torques, options.dt)?;
        let t = options.start + (k + 1) as f64 * options.dt;
        plan = planner.plan(&trajectory.sample(t))?;
        if t > 0.5 * options.dt {
            out.measurements.push(measurement);
            out.torques.push(torques);
        }
    }
    Ok(out)
}
