//! The plant run that the experiment and the identification share: a [`Scenario`] (what
//! differs between the plant and the controllers' model), the plant of a scenario
//! ([`plant_parameters`], [`scenario_plant`]) with the [`RunOptions`] of a run, what the
//! controllers believe of the plant ([`ControllerModel`]), the inertia an ideal source's
//! position loop moves ([`ideal_source_inertia`]) and the controller a [`GainRule`] gives
//! ([`hybrid_controller`]). Re-exported by
//! `crate::experiment`, which runs the strategies on it; the identification records its
//! runs on it too. This module knows neither.

use crate::dense::{self, Matrix};
use crate::error::ExperimentError;
use crate::plant::{Integrator, ParameterError, Plant, PlantError, add_point_mass, scale_masses};
use parakin_kernel::Mechanism;
use parakin_runtime::tuning::reflected_inertia;
use parakin_runtime::{ControlConfig, DriveSet, HybridController, Plan, Planner, Strategy};

/// What differs between the plant and the controllers' model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scenario {
    /// Key in `paper.json`.
    pub name: &'static str,
    /// Factor on every mass of the plant (the controllers keep the nominal ones).
    pub mass_scale: f64,
    /// A point mass (kg) at the origin of the mechanism's end effector
    /// (`Mechanism::END_EFFECTOR`: the spec's `end_effector`, or its deepest body), unknown
    /// to the controllers.
    pub payload: f64,
    /// Whether the controllers' drive model knows the Coulomb friction.
    pub known_friction: bool,
    /// Whether the run injects the faults of [`crate::faults`].
    pub faults: bool,
}

impl Scenario {
    /// Plant = model.
    pub const NOMINAL: Scenario = Scenario {
        name: "nominal",
        mass_scale: 1.0,
        payload: 0.0,
        known_friction: true,
        faults: false,
    };
    /// Plant masses +15 %, a 1.5 kg payload at the end effector's origin (O_A for the
    /// reference robot), friction unknown to the controllers.
    pub const MISMATCH: Scenario = Scenario {
        name: "mismatch",
        mass_scale: 1.15,
        payload: 1.5,
        known_friction: false,
        faults: false,
    };
    /// [`Scenario::MISMATCH`] for a mechanism whose end effector weighs
    /// `end_effector_mass` kg: the payload is [`MISMATCH_PAYLOAD_SHARE`] of it, so that
    /// the mismatch fits the machine (1.5 kg on the reference robot's 6 kg platform A).
    pub fn mismatch_for(end_effector_mass: f64) -> Scenario {
        Scenario {
            payload: MISMATCH_PAYLOAD_SHARE * end_effector_mass,
            ..Scenario::MISMATCH
        }
    }

    /// The nominal plant with NaN readings, 100 σ spikes, a 50 ms force-sensor dropout and
    /// a request beyond a drive's limit injected between the plant and the controller
    /// ([`crate::faults`]).
    pub const FAULTS: Scenario = Scenario {
        name: "faults",
        faults: true,
        ..Scenario::NOMINAL
    };
}

/// Which gains the controllers run with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GainRule {
    /// Synthesised from the spec at home ([`ControlConfig::synthesise`](parakin_runtime::ControlConfig::synthesise)): every loop placed
    /// by the rules of `parakin_runtime::tuning`, the coordination weighting every drive
    /// alike.
    Synthesised,
    /// The paper's rule of [`ControlConfig`](parakin_runtime::ControlConfig) (tuned once on the reference robot), with
    /// which `parakin paper` reproduces the paper's tables.
    Paper,
}

/// The mismatch payload's share of the end effector's mass: the paper's 1.5 kg on the
/// reference robot's 6 kg platform A ([`Scenario::mismatch_for`]).
pub const MISMATCH_PAYLOAD_SHARE: f64 = 0.25;

/// How a run is simulated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunOptions {
    /// The gains' rule (synthesised).
    pub gains: GainRule,
    /// Control period, s (1 ms).
    pub dt: f64,
    /// RK4 substeps per period (4 → 0.25 ms with the multirate default; the reference is
    /// RK4 at 10 → 0.1 ms).
    pub substeps: usize,
    /// The plant's integrator ([`Integrator::Multirate`]; [`Integrator::Rk4`] at 10
    /// substeps is the reference it is held to).
    pub integrator: Integrator,
    /// Start time, s (−1).
    pub start: f64,
    /// End of the measured cycle, s (16).
    pub end: f64,
    /// Sensor noise and encoder quantisation.
    pub noise: bool,
    /// Seed of the sensor noise.
    pub seed: u64,
    /// Samples kept for the time series: every `record_every` periods.
    pub record_every: usize,
}

impl Default for RunOptions {
    fn default() -> Self {
        Self {
            gains: GainRule::Synthesised,
            dt: 1e-3,
            substeps: 4,
            integrator: Integrator::Multirate,
            start: -1.0,
            end: 16.0,
            noise: true,
            seed: 1,
            record_every: 10,
        }
    }
}

/// The plant's inertial parameters in `scenario`: the spec's masses scaled by
/// `mass_scale`, plus the payload at the origin of the end effector.
pub fn plant_parameters<M: Mechanism<N, A, P>, const N: usize, const A: usize, const P: usize>(
    scenario: &Scenario,
) -> Result<[f64; P], ParameterError> {
    let scaled = scale_masses(&M::NOMINAL_PARAMETERS, scenario.mass_scale)?;
    add_point_mass(
        &scaled,
        &M::PARAMETER_NAMES,
        M::BODY_NAMES
            .get(M::END_EFFECTOR)
            .copied()
            .unwrap_or_default(),
        scenario.payload,
    )
}

/// The plant of `scenario` (its inertial parameters) with `options`' substeps, start time
/// and sensors, started on `plan`'s state with the drives pre-loaded to its forces.
pub fn scenario_plant<M, const N: usize, const A: usize, const P: usize, const R: usize>(
    scenario: &Scenario,
    options: &RunOptions,
    plan: &Plan<N, A, R>,
) -> Result<Plant<M, N, A, P>, ExperimentError>
where
    M: Mechanism<N, A, P>,
{
    let mut config = Plant::<M, N, A, P>::default_config();
    config.parameters = plant_parameters::<M, N, A, P>(scenario)?;
    config.substeps = options.substeps;
    config.integrator = options.integrator;
    config.start_time = options.start;
    config.sensors.seed = options.seed;
    if !options.noise {
        config = config.ideal_sensors();
    }
    Ok(Plant::<M, N, A, P>::with_config(
        config,
        &plan.state.q,
        &plan.state.qd,
        &plan.forces,
    )?)
}

/// What the controllers believe of the plant: the inertial parameters they plan with and
/// the drive model of their feed-forward.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControllerModel<const A: usize, const P: usize> {
    /// π of the planner.
    pub parameters: [f64; P],
    /// The drives of the feed-forward (rotor inertia, viscous and Coulomb friction).
    pub drives: DriveSet<A>,
    /// Whether the feed-forward compensates the Coulomb friction.
    pub known_friction: bool,
}

impl<const A: usize, const P: usize> ControllerModel<A, P> {
    /// The spec's model: nominal π and drives; the Coulomb friction as far as `scenario`
    /// lets the controllers know it.
    pub fn nominal<M: Mechanism<N, A, P>, const N: usize>(
        scenario: &Scenario,
    ) -> Result<Self, ExperimentError> {
        Ok(Self {
            parameters: M::NOMINAL_PARAMETERS,
            drives: DriveSet::<A>::of::<M, N, P>().map_err(PlantError::from)?,
            known_friction: scenario.known_friction,
        })
    }
}

/// The mechanism's inertia seen along each actuator at `q` with parameters `parameters`,
/// m_i = 1/(J_r·M⁻¹·J_rᵀ)_ii (kg, or kg·m² for a rotary actuator): the load a position
/// loop on actuator i alone moves. [`HybridController::with_ideal_source_inertia`](parakin_runtime::HybridController::with_ideal_source_inertia) sets
/// the position cascades of ideal sources with it. 0 where M is singular or the row of
/// J_r is zero.
pub fn ideal_source_inertia<
    M: Mechanism<N, A, P>,
    const N: usize,
    const A: usize,
    const P: usize,
>(
    q: &[f64; N],
    parameters: &[f64; P],
) -> Result<[f64; A], ExperimentError> {
    let mut mass = [[0.0; N]; N];
    M::mass_matrix(q, parameters, &mut mass);
    let mut jacobian = [[0.0; N]; A];
    M::actuator_jacobian(q, &mut jacobian);
    let matrix = |rows: usize, values: &[[f64; N]]| {
        Matrix::from_row_major(rows, N, values.iter().flatten().copied().collect())
    };
    let (Some(mass), Some(jacobian)) = (matrix(N, &mass), matrix(A, &jacobian)) else {
        return Err(ExperimentError::Dense(
            "the mass matrix or J_r is not of its size".into(),
        ));
    };
    let Some(mobilities) =
        dense::inverse_quadratic_forms(&mass, &jacobian).map_err(ExperimentError::Dense)?
    else {
        return Ok([0.0; A]);
    };
    Ok(core::array::from_fn(|i| match mobilities.get(i) {
        Some(&mobility) if mobility > 0.0 && mobility.is_finite() => 1.0 / mobility,
        _ => 0.0,
    }))
}

/// The hybrid controller of `strategy` on `drives` with the gains of `rule`:
/// * [`GainRule::Paper`]: the paper's rule of `control`, the ideal sources' position loops
///   set with their inertia at `q` ([`ideal_source_inertia`]);
/// * [`GainRule::Synthesised`]: synthesised from the spec at home
///   ([`ControlConfig::synthesise`](parakin_runtime::ControlConfig::synthesise)), and
///   `planner.wu` set to the synthesis's relative coordination weights
///   ([`Planner::relative_coordination_weights`]), so a plan made before needs making again.
///
/// Both read the inertia of `planner.parameters`, what the controllers believe.
#[allow(clippy::too_many_arguments)]
pub fn hybrid_controller<
    M: Mechanism<N, A, P>,
    const N: usize,
    const A: usize,
    const P: usize,
    const R: usize,
>(
    rule: GainRule,
    strategy: Strategy,
    control: ControlConfig,
    drives: &DriveSet<A>,
    planner: &mut Planner<M, N, A, P, R>,
    q: &[f64; N],
    dt: f64,
) -> Result<HybridController<N, A, R>, ExperimentError> {
    match rule {
        GainRule::Paper => Ok(HybridController::<N, A, R>::new(
            strategy,
            control,
            drives,
            &M::ROLES,
        )?
        .with_ideal_source_inertia(&ideal_source_inertia::<M, N, A, P>(q, &planner.parameters)?)),
        GainRule::Synthesised => {
            let reflected = reflected_inertia::<M, N, A, P>(&M::HOME, &planner.parameters);
            let synthesis = control.synthesise(drives, &M::ROLES, &reflected, dt);
            planner.wu = planner.relative_coordination_weights(
                &M::HOME,
                synthesis.config.coordination_regularisation,
            )?;
            Ok(HybridController::<N, A, R>::with_gains(
                strategy,
                synthesis.config,
                &synthesis.gains,
                drives,
                &M::ROLES,
            )?)
        }
    }
}
