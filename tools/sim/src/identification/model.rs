//! The plant identified end to end (excitation, record, motion, solve) and the controllers'
//! model built from it: the planner's π and the feed-forward's drives.

use super::consistency::{self, Consistency, consistent_parameters};
use super::estimate::{Identified, column_values, identify};
use super::excitation::{self, Excitation};
use super::motion::{EstimatedMotion, estimate_motion};
use super::options::Options;
use super::recording::record;
use super::regression::{self, ColumnLayout};
use crate::error::IdentificationError;
use crate::plant::PlantError;
use crate::scenario::{ControllerModel, Scenario};
use crate::trajectory::Trajectory;
use parakin_kernel::{Drive, Mechanism};
use parakin_runtime::DriveSet;

/// An identification of the plant of one scenario, from its sensors only.
#[derive(Debug, Clone, PartialEq)]
pub struct PlantIdentification<const N: usize, const A: usize> {
    /// The spec's drives (what the controller knew before).
    pub drives: DriveSet<A>,
    /// The regressor's columns and base parameters.
    pub layout: ColumnLayout,
    /// The optimised excitation.
    pub excitation: Excitation<N>,
    /// Number of recorded samples.
    pub samples: usize,
    /// Samples of the record at which some drive's command was at its saturation: the
    /// closed loop rang against the limits (a limit cycle), and the data carry content
    /// the rigid rows reproduce only in part.
    pub saturated_samples: usize,
    /// The estimated motion the solve used.
    pub motion: EstimatedMotion<N, A>,
    /// The fits.
    pub identified: Identified,
    /// The spec's column values (π, then the position drives' friction columns).
    pub nominal_theta: Vec<f64>,
    /// Column values with the identified base parameters, nearest the spec's and physically
    /// consistent ([`consistent_parameters`]): what the controllers' model is made of.
    pub theta: Vec<f64>,
    /// What the consistency of `theta` needed.
    pub consistency: Consistency,
    /// (J_m, B_m, F_c) identified for each force drive, in `layout.force_drives` order.
    pub force_drive_values: Vec<[f64; 3]>,
    /// Time of the excitation design, s.
    pub design_seconds: f64,
    /// Time of motion estimation and solve, s.
    pub identification_seconds: f64,
}

/// Designs the excitation, runs it on the plant of `scenario` under the baseline
/// controller, estimates the motion from the sensors and solves (the module doc of
/// [`super`]).
pub fn identify_plant<M, const N: usize, const A: usize, const P: usize, const R: usize>(
    scenario: &Scenario,
    options: &Options,
) -> Result<PlantIdentification<N, A>, IdentificationError>
where
    M: Mechanism<N, A, P>,
{
    let drives = DriveSet::<A>::of::<M, N, P>().map_err(PlantError::from)?;
    let v_c = options.coulomb_velocity;
    let clock = std::time::Instant::now();
    let layout = regression::layout::<M, N, A, P>(&drives, v_c, options.layout_states, 0x1a70)?;
    let excitation = excitation::design::<M, N, A, P>(&layout, &drives, &options.excitation, v_c)?;
    let design_seconds = clock.elapsed().as_secs_f64();
    let recorded = record::<M, N, A, P, R>(&excitation.trajectory, scenario, options)?;

    let limits = drives.torque_limits();
    let saturated_samples = recorded
        .torques
        .iter()
        .filter(|t| {
            t.iter()
                .zip(&limits)
                .any(|(t, m)| t.abs() >= m * (1.0 - 1e-9))
        })
        .count();
    let clock = std::time::Instant::now();
    let guess = excitation.trajectory.sample(recorded.first).q;
    let motion = estimate_motion::<M, N, A, P>(&recorded, &drives, &guess, options)?;
    let nominal_theta = column_values(&layout, &M::NOMINAL_PARAMETERS, &drives);
    let prior = layout.base_values(&nominal_theta)?;
    let identified = identify::<M, N, A, P>(&motion, &layout, &drives, &prior, options)?;
    let identification_seconds = clock.elapsed().as_secs_f64();

    let (theta, mut consistency) = consistent_parameters(
        &layout,
        &identified.base.values,
        &nominal_theta,
        &identified.information,
    )?;
    let mut force_drive_values = Vec::new();
    for (i, f) in &identified.force_drive_friction {
        let value = |k: usize| f.values.get(k).copied().unwrap_or(f64::NAN);
        let values = [value(0), value(1), value(2)];
        let nominal = drives.model(*i).map_or(0.0, |m| m.drive.rotor_inertia);
        let (values, problem) = consistency::consistent_drive(values, nominal);
        if let Some(problem) = problem {
            consistency
                .violations
                .push(format!("drive #{}: {problem}", i + 1));
        }
        force_drive_values.push(values);
    }
    Ok(PlantIdentification {
        drives,
        layout,
        excitation,
        samples: recorded.measurements.len(),
        saturated_samples,
        motion,
        identified,
        nominal_theta,
        theta,
        consistency,
        force_drive_values,
        design_seconds,
        identification_seconds,
    })
}

impl<const N: usize, const A: usize> PlantIdentification<N, A> {
    /// (J_m, B_m, F_c) of actuator `i` as identified: from the joint-space columns for a
    /// position drive, from its own motor equation for a force drive; `None` without a
    /// drive.
    pub fn drive_values(&self, i: usize) -> Option<[f64; 3]> {
        let layout = &self.layout;
        if let Some(slot) = layout.friction_drives.iter().position(|&d| d == i) {
            let first = layout.inertial + 3 * slot;
            let column = |k: usize| self.theta.get(first + k).copied();
            return Some([column(0)?, column(1)?, column(2)?]);
        }
        let slot = layout.force_drives.iter().position(|&d| d == i)?;
        self.force_drive_values.get(slot).copied()
    }

    /// The controllers' model: π for the planner, and the spec's drives with the
    /// identified rotor inertia, viscous and Coulomb friction for the feed-forward, the
    /// Coulomb friction known. Both come from `theta`, the split of the base parameters of
    /// [`consistent_parameters`]: its feed-forward's joint-space image is the identified
    /// model's at every motion (the equation in [`super::consistency`]), and nothing in it
    /// is clamped — a rotor inertia that shares its base parameter with a crank is the
    /// share of the identified sum that the split gives it.
    pub fn controller_model<const P: usize>(
        &self,
    ) -> Result<ControllerModel<A, P>, IdentificationError> {
        let parameters: [f64; P] = self.theta.get(..P).and_then(|p| p.try_into().ok()).ok_or(
            IdentificationError::Signal {
                reason: "the identified columns do not hold the P inertial parameters",
            },
        )?;
        let mut identified: [Option<Drive>; A] = [None; A];
        for (i, slot) in identified.iter_mut().enumerate() {
            let Some(model) = self.drives.model(i) else {
                continue;
            };
            let Some([rotor_inertia, viscous, coulomb]) = self.drive_values(i) else {
                continue;
            };
            *slot = Some(Drive {
                rotor_inertia,
                viscous_damping: viscous,
                coulomb_friction: coulomb,
                ..model.drive
            });
        }
        let drives = self
            .drives
            .with_drives(&identified)
            .map_err(PlantError::from)?;
        Ok(ControllerModel {
            parameters,
            drives,
            known_friction: true,
        })
    }
}

/// The controllers' model identified on the plant of `scenario`
/// ([`identify_plant`], then [`PlantIdentification::controller_model`]).
pub fn identified_model<M, const N: usize, const A: usize, const P: usize, const R: usize>(
    scenario: &Scenario,
    options: &Options,
) -> Result<ControllerModel<A, P>, IdentificationError>
where
    M: Mechanism<N, A, P>,
{
    identify_plant::<M, N, A, P, R>(scenario, options)?.controller_model()
}
