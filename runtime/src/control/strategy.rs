//! The strategies and the laws they run: what each adds to the shared servo layer.

/// The strategies: the paper's five, then the identified model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Strategy {
    /// Force–position hybrid baseline.
    ForcePositionHybrid,
    /// Active internal force regulation (paper 4.1).
    ActiveInternalForce,
    /// BP-network PID tuning of the internal force loop (paper 5.1).
    NnActiveInternalForce,
    /// Synchronous coordination with K_sync (paper 4.2).
    SynchronousCoordination,
    /// Network coordination weights λ_d (paper 5.2).
    NnSynchronousCoordination,
    /// Force loop and coordination on an identified plan and drive model (not in the
    /// paper).
    IdentifiedModel,
}

/// How a strategy closes the force drives' loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ForceLoop {
    /// Open-loop force feed-forward, F_set = F_des.
    Open,
    /// The force PID with fixed gains.
    Fixed,
    /// The force PID with gains from a network per branch.
    Network,
}

/// How a strategy coordinates the redundant drives with the position drives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Coordination {
    /// No coordination.
    Off,
    /// Δτ_R integrated from K_sync·e_d.
    Fixed,
    /// The same, each redundant drive's step weighted by a network's λ_j.
    Network,
}

/// The law a strategy runs on top of the servo layer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Law {
    /// The force loop.
    pub force_loop: ForceLoop,
    /// The coordination.
    pub coordination: Coordination,
}

impl Law {
    /// The safe law the watchdog falls back to: the baseline's open-loop force
    /// feed-forward, no coordination.
    pub const SAFE: Law = Law {
        force_loop: ForceLoop::Open,
        coordination: Coordination::Off,
    };
}

impl Strategy {
    /// The paper's five strategies, in the order of its tables.
    pub const PAPER: [Strategy; 5] = [
        Strategy::ForcePositionHybrid,
        Strategy::ActiveInternalForce,
        Strategy::NnActiveInternalForce,
        Strategy::SynchronousCoordination,
        Strategy::NnSynchronousCoordination,
    ];

    /// Every strategy: the paper's five, then [`Strategy::IdentifiedModel`].
    pub const ALL: [Strategy; 6] = [
        Strategy::ForcePositionHybrid,
        Strategy::ActiveInternalForce,
        Strategy::NnActiveInternalForce,
        Strategy::SynchronousCoordination,
        Strategy::NnSynchronousCoordination,
        Strategy::IdentifiedModel,
    ];

    /// The key used in `paper.json`.
    pub fn key(self) -> &'static str {
        match self {
            Strategy::ForcePositionHybrid => "force_position_hybrid",
            Strategy::ActiveInternalForce => "active_internal_force",
            Strategy::NnActiveInternalForce => "nn_active_internal_force",
            Strategy::SynchronousCoordination => "synchronous_coordination",
            Strategy::NnSynchronousCoordination => "nn_synchronous_coordination",
            Strategy::IdentifiedModel => "identified_model",
        }
    }

    /// The law the strategy runs.
    pub fn law(self) -> Law {
        let (force_loop, coordination) = match self {
            Strategy::ForcePositionHybrid => (ForceLoop::Open, Coordination::Off),
            Strategy::ActiveInternalForce => (ForceLoop::Fixed, Coordination::Off),
            Strategy::NnActiveInternalForce => (ForceLoop::Network, Coordination::Off),
            Strategy::SynchronousCoordination | Strategy::IdentifiedModel => {
                (ForceLoop::Fixed, Coordination::Fixed)
            }
            Strategy::NnSynchronousCoordination => (ForceLoop::Fixed, Coordination::Network),
        };
        Law {
            force_loop,
            coordination,
        }
    }
}
