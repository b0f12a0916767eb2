//! One identification end to end, as `parakin identify` reports it.

use super::consistency::Consistency;
use super::*;
use crate::plant::Plant;
use crate::scenario::Scenario;
use crate::trajectory::Trajectory;
use parakin_kernel::{Mechanism, Role};
use parakin_runtime::DriveSet;

/// Measured against predicted forces of the position drives along the validation
/// trajectory ([`predicted_drive_forces`]).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ForceComparison {
    /// The position drives (0-based actuator indices).
    pub drives: Vec<usize>,
    /// The instants, s.
    pub times: Vec<f64>,
    /// Per drive of `drives`: the measured force (low-passed current estimate), N or N·m.
    pub measured: Vec<Vec<f64>>,
    /// Per drive: the identified model's prediction.
    pub identified: Vec<Vec<f64>>,
    /// Per drive: the nominal (spec) model's prediction.
    pub nominal: Vec<Vec<f64>>,
}

impl ForceComparison {
    fn new<M: Mechanism<N, A, P>, const N: usize, const A: usize, const P: usize>(
        motion: &EstimatedMotion<N, A>,
        layout: &ColumnLayout,
        drives: &DriveSet<A>,
        identified: &[f64],
        nominal: &[f64],
    ) -> Result<Self, IdentificationError> {
        let is_position = |&(_, role): &(usize, &Role)| *role == Role::Position;
        let position: Vec<usize> = M::ROLES
            .iter()
            .enumerate()
            .filter(is_position)
            .map(|(i, _)| i)
            .collect();
        // The position drives' values of one instant, in actuator order.
        let of_position = |v: &[f64; A]| -> Vec<f64> {
            v.iter()
                .zip(&M::ROLES)
                .filter(|(_, role)| **role == Role::Position)
                .map(|(x, _)| *x)
                .collect()
        };
        let by_identified =
            predicted_drive_forces::<M, N, A, P>(motion, layout, drives, identified)?;
        let by_nominal = predicted_drive_forces::<M, N, A, P>(motion, layout, drives, nominal)?;
        let mut out = Self {
            measured: vec![Vec::new(); position.len()],
            identified: vec![Vec::new(); position.len()],
            nominal: vec![Vec::new(); position.len()],
            drives: position,
            times: Vec::new(),
        };
        let instants = motion.times.iter().zip(&motion.force);
        for ((a, b), (&t, force)) in by_identified.iter().zip(&by_nominal).zip(instants) {
            let (Some(a), Some(b)) = (a, b) else {
                continue;
            };
            out.times.push(t);
            let series = out
                .measured
                .iter_mut()
                .zip(&mut out.identified)
                .zip(&mut out.nominal);
            let values = of_position(force)
                .into_iter()
                .zip(of_position(a))
                .zip(of_position(b));
            for (((measured, identified), nominal), ((f, a), b)) in series.zip(values) {
                measured.push(f);
                identified.push(a);
                nominal.push(b);
            }
        }
        Ok(out)
    }
}

/// One identified value with its standard deviation and the plant's own value.
#[derive(Debug, Clone, PartialEq)]
pub struct Estimate {
    /// Name.
    pub name: String,
    /// Identified value.
    pub value: f64,
    /// Its standard deviation.
    pub standard_deviation: f64,
    /// The plant's value (report only).
    pub truth: f64,
}

impl Estimate {
    /// |value − truth| / |truth| (absolute where the truth is 0).
    pub fn relative_error(&self) -> f64 {
        let e = (self.value - self.truth).abs();
        if self.truth != 0.0 {
            e / self.truth.abs()
        } else {
            e
        }
    }

    /// |value − truth| in standard deviations.
    pub fn sigmas(&self) -> f64 {
        (self.value - self.truth).abs() / self.standard_deviation
    }
}

/// Everything `parakin identify` prints and writes.
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    /// The mechanism.
    pub mechanism: String,
    /// The scenario.
    pub scenario: &'static str,
    /// The full π and drive columns consistent with the base parameters (dependent
    /// columns at the spec's values), by column name.
    pub parameters: Vec<(String, f64)>,
    /// The base parameters.
    pub base_parameters: Vec<Estimate>,
    /// (J_m, B_m, F_c) per drive, named `#i.rotor_inertia` etc.: the force drives' from
    /// their own motor equations, the position drives' where they are base columns that
    /// absorb nothing.
    pub friction: Vec<Estimate>,
    /// The excitation's criterion: condition number of the column-normalised base
    /// regressor along the planned excitation.
    pub excitation_condition_number: f64,
    /// Condition number of the column-normalised, weighted base regressor of the measured
    /// data.
    pub condition_number: f64,
    /// RMS of the joint-space residual J_rᵀ·f − W·θ̂ on the identification data (N, N·m),
    /// θ̂ the controllers' (consistent) column values.
    pub residual_rms: f64,
    /// The same with the least-squares base parameters β̂ themselves (equal to
    /// `residual_rms` when β̂ was realisable and no projection was needed).
    pub fit_residual_rms: f64,
    /// The sensors' noise σ seen in the rows: the RMS over the identification instants of
    /// √(Σ_i (J_r,ij·σ_i)²), σ_i the force sensor's or the current estimate's σ of actuator
    /// i, unfiltered (N, N·m): what the residual is judged against.
    pub noise_sigma: f64,
    /// The low-pass cut-off the identification data went through, Hz.
    pub cutoff: f64,
    /// What the physical consistency of the identified parameters needed.
    pub consistency: Consistency,
    /// Prediction error on the validation trajectory with the identified model.
    pub validation: PredictionError,
    /// The same with the spec's nominal model (π and drives of the spec).
    pub validation_nominal: PredictionError,
    /// Measured and predicted position-drive forces on the validation trajectory.
    pub validation_forces: ForceComparison,
    /// Largest relative truth error of the base parameters (relative to |β_true| floored at
    /// 1e-3·max|β_true|).
    pub truth_error_base: f64,
    /// Largest |β̂ − β_true|/σ over the base parameters.
    pub truth_error_sigmas: f64,
    /// Largest relative truth error of the friction values.
    pub truth_error_friction: f64,
    /// Rows of the joint-space problem.
    pub rows: usize,
    /// Samples of the record (1 kHz).
    pub samples: usize,
    /// Samples of the identification record with a saturated command
    /// ([`PlantIdentification::saturated_samples`]).
    pub saturated_samples: usize,
    /// Wall time of the identification from the recorded data (motion, solve), s.
    pub identification_seconds: f64,
    /// Wall time of the excitation search, s.
    pub design_seconds: f64,
}

/// The sensors' σ in the rows of `motion` ([`Report::noise_sigma`]).
fn noise_sigma<M: Mechanism<N, A, P>, const N: usize, const A: usize, const P: usize>(
    motion: &EstimatedMotion<N, A>,
) -> Result<f64, IdentificationError> {
    let sensors = Plant::<M, N, A, P>::default_config().sensors;
    let sigma: [f64; A] = core::array::from_fn(|i| match M::ROLES.get(i) {
        Some(Role::Force) => sensors.force_sensor_sigma.get(i).copied().unwrap_or(0.0),
        _ => sensors
            .current_estimate_sigma
            .get(i)
            .copied()
            .unwrap_or(0.0),
    });
    let mut sum = 0.0;
    let mut rows = 0usize;
    for s in &motion.states {
        let mut jacobian = [[0.0; N]; A];
        M::actuator_jacobian(&s.q, &mut jacobian);
        for j in 0..N {
            sum += jacobian
                .iter()
                .zip(&sigma)
                .map(|(row, s)| (row.get(j).copied().unwrap_or(0.0) * s).powi(2))
                .sum::<f64>();
            rows += 1;
        }
    }
    if rows == 0 {
        return Err(IdentificationError::Signal {
            reason: "no regression instant to judge the noise on",
        });
    }
    Ok((sum / rows as f64).sqrt())
}

/// Designs the excitation, runs it and a validation trajectory on the plant of `scenario`,
/// identifies, validates and compares with the plant's values.
pub fn run<M, const N: usize, const A: usize, const P: usize, const R: usize>(
    scenario: &Scenario,
    options: &Options,
) -> Result<Report, IdentificationError>
where
    M: Mechanism<N, A, P>,
{
    let plant = identify_plant::<M, N, A, P, R>(scenario, options)?;
    of::<M, N, A, P, R>(&plant, scenario, options)
}

/// The report of the identification `plant` of `scenario` made with `options`: its
/// validation on a second trajectory and the comparison with the plant's values.
pub fn of<M, const N: usize, const A: usize, const P: usize, const R: usize>(
    plant: &PlantIdentification<N, A>,
    scenario: &Scenario,
    options: &Options,
) -> Result<Report, IdentificationError>
where
    M: Mechanism<N, A, P>,
{
    let PlantIdentification {
        drives,
        layout,
        excitation,
        motion,
        identified,
        theta,
        nominal_theta,
        force_drive_values: identified_force_drives,
        ..
    } = plant;
    let v_c = options.coulomb_velocity;
    let nominal_force_drives: Vec<[f64; 3]> = layout
        .force_drives
        .iter()
        .map(|&i| {
            drives
                .model(i)
                .map_or([0.0; 3], |m| m.friction_parameters())
        })
        .collect();
    let residual_rms =
        prediction_error::<M, N, A, P>(motion, layout, drives, theta, identified_force_drives)?
            .joint_rms;
    let noise_sigma = noise_sigma::<M, N, A, P>(motion)?;
    let fit_theta = full_parameters(layout, identified, nominal_theta)?;
    let fit_residual_rms = prediction_error::<M, N, A, P>(
        motion,
        layout,
        drives,
        &fit_theta,
        identified_force_drives,
    )?
    .joint_rms;

    // Validation: a second trajectory, a random one of the same family (not optimised).
    let validation_options = ExcitationOptions {
        seed: options.excitation.seed ^ 0x5a5a,
        candidates: 1,
        sweeps: 0,
        ..options.excitation
    };
    let second = excitation::design::<M, N, A, P>(layout, drives, &validation_options, v_c)?;
    let second_record = record::<M, N, A, P, R>(
        &second.trajectory,
        scenario,
        &Options {
            seed: options.seed + 1,
            ..*options
        },
    )?;
    let second_guess = second.trajectory.sample(second_record.first).q;
    let second_motion =
        estimate_motion::<M, N, A, P>(&second_record, drives, &second_guess, options)?;
    let validation = prediction_error::<M, N, A, P>(
        &second_motion,
        layout,
        drives,
        theta,
        identified_force_drives,
    )?;
    let validation_nominal = prediction_error::<M, N, A, P>(
        &second_motion,
        layout,
        drives,
        nominal_theta,
        &nominal_force_drives,
    )?;

    let validation_forces =
        ForceComparison::new::<M, N, A, P>(&second_motion, layout, drives, theta, nominal_theta)?;

    // The plant's own values: for the report, never used above.
    let truth = truth::<M, N, A, P>(scenario)?;
    let true_theta = column_values(layout, &truth.parameters, &truth.drives);
    let true_base = layout.base_values(&true_theta)?;
    let fit = &identified.base;
    let base_parameters: Vec<Estimate> = fit
        .values
        .iter()
        .zip(&fit.standard_deviations)
        .zip(&true_base)
        .enumerate()
        .map(|(b, ((&value, &standard_deviation), &truth))| {
            Ok(Estimate {
                name: layout.base_name(b)?,
                value,
                standard_deviation,
                truth,
            })
        })
        .collect::<Result<_, IdentificationError>>()?;
    let mut friction = Vec::new();
    let what = ["rotor_inertia", "viscous_damping", "coulomb_friction"];
    for (slot, &i) in layout.friction_drives.iter().enumerate() {
        for (k, w) in what.iter().enumerate() {
            let column = layout.inertial + 3 * slot + k;
            let absorbs = |k: &[f64]| k.iter().any(|c| c.abs() >= 1e-12);
            if let Some(b) = layout.base.iter().position(|&c| c == column)
                && let (Some(k), Some(estimate)) =
                    (layout.combination.get(b), base_parameters.get(b))
                && !absorbs(k)
            {
                friction.push(Estimate {
                    name: format!("#{}.{w}", i + 1),
                    ..estimate.clone()
                });
            }
        }
    }
    for (i, fit) in &identified.force_drive_friction {
        let true_values = truth
            .drives
            .model(*i)
            .map_or([0.0; 3], |m| m.friction_parameters());
        let values = fit
            .values
            .iter()
            .zip(&fit.standard_deviations)
            .zip(true_values);
        for (w, ((&value, &standard_deviation), truth)) in what.iter().zip(values) {
            friction.push(Estimate {
                name: format!("#{}.{w}", i + 1),
                value,
                standard_deviation,
                truth,
            });
        }
    }
    friction.sort_by(|a, b| a.name.cmp(&b.name));
    let worst = |v: &[Estimate], f: &dyn Fn(&Estimate) -> f64| v.iter().map(f).fold(0.0, f64::max);
    // Relative to |β_true|, floored at 1e-3·max|β_true|: a combination can be 0 in truth
    // (l5.upper.mu0 − l6.upper.mu0 of two equal links).
    let floor = 1e-3 * true_base.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let base_relative = |e: &Estimate| (e.value - e.truth).abs() / e.truth.abs().max(floor);
    Ok(Report {
        mechanism: M::NAME.to_string(),
        scenario: scenario.name,
        parameters: layout
            .names
            .iter()
            .cloned()
            .zip(theta.iter().copied())
            .collect(),
        truth_error_base: worst(&base_parameters, &base_relative),
        truth_error_sigmas: worst(&base_parameters, &Estimate::sigmas),
        truth_error_friction: worst(&friction, &Estimate::relative_error),
        base_parameters,
        friction,
        excitation_condition_number: excitation.condition_number,
        condition_number: identified.base.condition_number,
        residual_rms,
        fit_residual_rms,
        noise_sigma,
        cutoff: motion.cutoff,
        consistency: plant.consistency.clone(),
        validation,
        validation_nominal,
        validation_forces,
        rows: motion.times.len() * N,
        samples: plant.samples,
        saturated_samples: plant.saturated_samples,
        identification_seconds: plant.identification_seconds,
        design_seconds: plant.design_seconds,
    })
}

/// [`run`] for the compiled reference robot.
#[cfg(feature = "host")]
pub fn run_reference(
    scenario: &Scenario,
    options: &Options,
) -> Result<Report, IdentificationError> {
    use parakin_generated::three_platform::{ACTUATORS, DOF, PARAMETERS, ThreePlatform};
    run::<ThreePlatform, DOF, ACTUATORS, PARAMETERS, { ACTUATORS - DOF }>(scenario, options)
}
