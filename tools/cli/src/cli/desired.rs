//! The desired trajectory of a command: the paper's swing for the reference robot's
//! coordinates, a trajectory file (`--trajectory FILE`), or the spec's default trajectory.

use super::shared::CliError;
use parakin_model::trajectory::{self, Sample};
use parakin_model::{Mechanism, TrajectoryDescription};
use parakin_sim::trajectory::{SwingTrajectory, Trajectory};
use std::path::Path;

/// The reference robot's coordinates, by name and in order: the ones the swing moves.
pub const SWING_COORDINATES: [&str; 5] = ["beta", "phi", "s", "psi", "theta"];

/// A trajectory in a mechanism's coordinates, run over t ∈ [0, duration].
#[derive(Debug, Clone, PartialEq)]
pub enum Desired {
    /// The paper's swing (the reference robot's coordinates).
    Swing(SwingTrajectory),
    /// A trajectory description, with what to call it.
    Described {
        /// The trajectory.
        trajectory: TrajectoryDescription,
        /// `the default trajectory` or `trajectory FILE`.
        label: String,
    },
}

impl Desired {
    /// The trajectory for `mechanism`: the file's when given (parsed and checked against
    /// the mechanism, located diagnostics on failure), else the swing when the mechanism
    /// has the reference robot's coordinates, else its default trajectory.
    pub fn choose(mechanism: &Mechanism, file: Option<&Path>) -> Result<Desired, CliError> {
        if let Some(path) = file {
            let trajectory = trajectory::load(path, mechanism)?;
            let label = format!("trajectory {}", path.display());
            return Ok(Desired::Described { trajectory, label });
        }
        let names: Vec<&str> = mechanism
            .coordinates
            .iter()
            .map(|c| c.name.as_str())
            .collect();
        if names == SWING_COORDINATES {
            return Ok(Desired::Swing(SwingTrajectory::default()));
        }
        Ok(Desired::Described {
            trajectory: TrajectoryDescription::default_for(mechanism),
            label: "the default trajectory".to_string(),
        })
    }

    /// How long the trajectory is run, s: the swing's period, or the description's
    /// duration.
    pub fn duration(&self) -> f64 {
        match self {
            Desired::Swing(swing) => swing.period,
            Desired::Described { trajectory, .. } => trajectory.duration(),
        }
    }

    /// The number of coordinates it moves.
    pub fn dof(&self) -> usize {
        match self {
            Desired::Swing(_) => SwingTrajectory::DOF,
            Desired::Described { trajectory, .. } => trajectory.dof(),
        }
    }

    /// q, q̇, q̈ at time `t`.
    pub fn sample(&self, t: f64) -> Sample {
        match self {
            Desired::Swing(swing) => {
                let s = swing.sample(t);
                Sample {
                    q: s.q.to_vec(),
                    qd: s.qd.to_vec(),
                    qdd: s.qdd.to_vec(),
                }
            }
            Desired::Described { trajectory, .. } => trajectory.sample(t),
        }
    }

    /// What a plot title calls it: `the swing`, `the default trajectory`, `trajectory FILE`.
    pub fn label(&self) -> &str {
        match self {
            Desired::Swing(_) => "the swing",
            Desired::Described { label, .. } => label,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_reference_robot_gets_the_swing_and_others_the_default() {
        let reference = parakin_model::reference();
        let swing = Desired::choose(&reference, None).expect("reference");
        assert_eq!(swing, Desired::Swing(SwingTrajectory::default()));
        assert_eq!(
            swing.sample(3.0).q,
            SwingTrajectory::default().sample(3.0).q
        );
        let mut renamed = reference.clone();
        renamed.coordinates[0].name = "tilt".to_string();
        let Ok(Desired::Described { trajectory, label }) = Desired::choose(&renamed, None) else {
            panic!("not the default trajectory");
        };
        assert_eq!(trajectory, TrajectoryDescription::default_for(&renamed));
        assert_eq!(label, "the default trajectory");
    }
}
