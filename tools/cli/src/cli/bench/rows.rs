//! The kernel table's rows as types: what a row times ([`KernelRow`]: its key in the JSON
//! report, its label, the kernels of the set it evaluates), the implementations timed for
//! it ([`Column`]) and the figures measured ([`KernelTimes`], gathered in a
//! [`KernelTable`]).

use parakin_codegen::symbolic::OperationCount;

/// What a row of the kernel table times.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum KernelRow {
    /// Every body_pose and limb_pose kernel.
    Poses,
    /// L.
    ActuatorCoordinates,
    /// J_r.
    ActuatorJacobian,
    /// J̇_r·q̇.
    JacobianRateTimesQd,
    /// M.
    MassMatrix,
    /// c.
    CoriolisForces,
    /// G.
    GravityForces,
    /// τ = M·q̈ + c + G.
    InverseDynamics,
    /// L, J_r, M, c, G and τ in one call.
    DynamicsCycle,
    /// L, J_r, M and c + G, the plant's RK4 stage.
    ForwardDynamicsTerms,
    /// f_nr + K_c, f_r and K_sync from J_r and τ_req on the mechanism's fixed sizes, as
    /// the kernel cycle computes them (no kernel of the set).
    Distribution,
    /// The same by the general slice functions (any size known at run time), the
    /// baseline of the fixed-size one.
    DistributionGeneral,
    /// The kernel cycle: L, J_r, J̇_r·q̇, M, c, G, τ_req, f_nr, f_r, K_c, K_sync (the set
    /// of the CasADi comparison).
    KernelCycle,
}

impl KernelRow {
    /// The rows above the kernel cycle, in the table's order.
    pub(super) const PARTS: [Self; 12] = [
        Self::Poses,
        Self::ActuatorCoordinates,
        Self::ActuatorJacobian,
        Self::JacobianRateTimesQd,
        Self::MassMatrix,
        Self::CoriolisForces,
        Self::GravityForces,
        Self::InverseDynamics,
        Self::DynamicsCycle,
        Self::ForwardDynamicsTerms,
        Self::Distribution,
        Self::DistributionGeneral,
    ];

    /// Every row in the table's order: the parts, then the kernel cycle.
    pub(super) fn all() -> impl Iterator<Item = Self> {
        Self::PARTS.into_iter().chain([Self::KernelCycle])
    }

    /// The row's key in the JSON report.
    pub(super) const fn key(self) -> &'static str {
        match self {
            Self::Poses => "poses",
            Self::ActuatorCoordinates => "L",
            Self::ActuatorJacobian => "J_r",
            Self::JacobianRateTimesQd => "Jdot_qd",
            Self::MassMatrix => "M",
            Self::CoriolisForces => "c",
            Self::GravityForces => "G",
            Self::InverseDynamics => "inverse_dynamics",
            Self::DynamicsCycle => "dynamics_cycle",
            Self::ForwardDynamicsTerms => "forward_dynamics_terms",
            Self::Distribution => "distribution",
            Self::DistributionGeneral => "distribution_general",
            Self::KernelCycle => "kernel_cycle",
        }
    }

    /// What the row times, as the Markdown table labels it.
    pub(super) const fn label(self) -> &'static str {
        match self {
            Self::Poses => "poses (every body_pose + limb_pose)",
            Self::ActuatorCoordinates => "L — actuator_coordinates",
            Self::ActuatorJacobian => "J_r — actuator_jacobian",
            Self::JacobianRateTimesQd => "J̇_r·q̇ — actuator_jacobian_rate_times_qd",
            Self::MassMatrix => "M — mass_matrix",
            Self::CoriolisForces => "c — coriolis_forces",
            Self::GravityForces => "G — gravity_forces",
            Self::InverseDynamics => "τ = M·q̈ + c + G — inverse_dynamics",
            Self::DynamicsCycle => "L, J_r, J̇_r·q̇, M, c, G, τ in one call — dynamics_cycle",
            Self::ForwardDynamicsTerms => {
                "L, J_r, M, c + G for the plant's RK4 stages — forward_dynamics_terms"
            }
            Self::Distribution => {
                "distribution, fixed sizes (the kernel cycle's): f_nr + K_c, f_r, K_sync from J_r, τ_req"
            }
            Self::DistributionGeneral => "distribution, general slice code: the same",
            Self::KernelCycle => {
                "**kernel cycle** (the CasADi comparison's set): L, J_r, J̇_r·q̇, M, c, G, τ_req, f_nr, f_r, K_c, K_sync"
            }
        }
    }

    /// The one kernel a row of a single kernel evaluates.
    const fn kernel(self) -> Option<&'static str> {
        match self {
            Self::ActuatorCoordinates => Some("actuator_coordinates"),
            Self::ActuatorJacobian => Some("actuator_jacobian"),
            Self::JacobianRateTimesQd => Some("actuator_jacobian_rate_times_qd"),
            Self::MassMatrix => Some("mass_matrix"),
            Self::CoriolisForces => Some("coriolis_forces"),
            Self::GravityForces => Some("gravity_forces"),
            Self::InverseDynamics => Some("inverse_dynamics"),
            Self::DynamicsCycle => Some("dynamics_cycle"),
            Self::ForwardDynamicsTerms => Some("forward_dynamics_terms"),
            Self::Poses | Self::Distribution | Self::DistributionGeneral | Self::KernelCycle => {
                None
            }
        }
    }

    /// The kernels the row evaluates, by their names in a set whose kernels are `names`
    /// (none for the distribution).
    pub(super) fn kernels(self, names: &[String]) -> Vec<String> {
        match self {
            Self::Poses => names
                .iter()
                .filter(|n| n.starts_with("body_pose_") || n.starts_with("limb_pose_"))
                .cloned()
                .collect(),
            // The combined kernel where the set has one, else the five separate ones.
            Self::KernelCycle if names.iter().any(|n| n == "dynamics_cycle") => {
                vec!["dynamics_cycle".into()]
            }
            Self::KernelCycle => [
                "actuator_coordinates",
                "actuator_jacobian",
                "actuator_jacobian_rate_times_qd",
                "mass_matrix",
                "coriolis_forces",
                "gravity_forces",
            ]
            .map(String::from)
            .to_vec(),
            _ => self.kernel().map(String::from).into_iter().collect(),
        }
    }

    /// The operations after CSE of the row's kernels, from a module's `counts` (none for a
    /// row without kernels).
    pub(super) fn operations(self, counts: &[(String, OperationCount)]) -> Option<usize> {
        let names: Vec<String> = counts.iter().map(|(n, _)| n.clone()).collect();
        let wanted = self.kernels(&names);
        if wanted.is_empty() {
            return None;
        }
        Some(
            counts
                .iter()
                .filter(|(n, _)| wanted.contains(n))
                .map(|(_, c)| c.total())
                .sum(),
        )
    }
}

/// The implementations the kernel table times, one column each.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Column {
    /// The compiled reference kernels.
    Generated,
    /// The interpreted tapes.
    Interpreted,
    /// nalgebra + finite differences.
    Naive,
}

/// The figures of one row of the kernel table (ns per call, where timed).
#[derive(Debug, Clone, Copy)]
pub(super) struct KernelTimes {
    /// What the row times.
    pub(super) row: KernelRow,
    /// Operations after CSE (sum over the row's kernels).
    pub(super) operations: Option<usize>,
    /// The compiled kernels (reference only).
    pub(super) generated: Option<f64>,
    /// The interpreted tapes.
    pub(super) interpreted: Option<f64>,
    /// nalgebra + finite differences.
    pub(super) naive: Option<f64>,
}

impl KernelTimes {
    /// interpreted / generated.
    pub(super) fn interpreted_over_generated(&self) -> Option<f64> {
        ratio(self.interpreted, self.generated)
    }

    /// nalgebra + FD / generated.
    pub(super) fn naive_over_generated(&self) -> Option<f64> {
        ratio(self.naive, self.generated)
    }
}

fn ratio(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    Some(a? / b?)
}

/// The kernel table: the figures of every [`KernelRow`].
#[derive(Debug, Clone)]
pub(super) struct KernelTable {
    /// The rows above the kernel cycle, in the table's order.
    pub(super) parts: [KernelTimes; KernelRow::PARTS.len()],
    /// The kernel cycle's row (the CasADi comparison's set), the table's last.
    pub(super) cycle: KernelTimes,
}

impl KernelTable {
    /// The table of the figures `time` gives each column of each row, with the operation
    /// counts of a module's kernels `counts`.
    pub(super) fn new(
        time: impl Fn(Column, KernelRow) -> Option<f64>,
        counts: &[(String, OperationCount)],
    ) -> Self {
        let times = |row: KernelRow| KernelTimes {
            row,
            operations: row.operations(counts),
            generated: time(Column::Generated, row),
            interpreted: time(Column::Interpreted, row),
            naive: time(Column::Naive, row),
        };
        Self {
            parts: KernelRow::PARTS.map(&times),
            cycle: times(KernelRow::KernelCycle),
        }
    }

    /// Every row in the table's order.
    pub(super) fn rows(&self) -> impl Iterator<Item = &KernelTimes> {
        self.parts.iter().chain([&self.cycle])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_row_has_its_own_key_and_label() {
        let rows: Vec<KernelRow> = KernelRow::all().collect();
        assert_eq!(rows.len(), 13);
        assert_eq!(rows.last(), Some(&KernelRow::KernelCycle));
        for (i, a) in rows.iter().enumerate() {
            for b in &rows[i + 1..] {
                assert_ne!(a.key(), b.key());
                assert_ne!(a.label(), b.label());
            }
        }
    }

    #[test]
    fn rows_pick_their_kernels_from_the_set() {
        let names: Vec<String> = [
            "body_pose_a",
            "limb_pose_b",
            "mass_matrix",
            "dynamics_cycle",
        ]
        .map(String::from)
        .to_vec();
        assert_eq!(
            KernelRow::Poses.kernels(&names),
            ["body_pose_a", "limb_pose_b"]
        );
        assert_eq!(KernelRow::MassMatrix.kernels(&names), ["mass_matrix"]);
        assert_eq!(KernelRow::KernelCycle.kernels(&names), ["dynamics_cycle"]);
        assert_eq!(KernelRow::KernelCycle.kernels(&names[..3]).len(), 6);
        assert!(KernelRow::Distribution.kernels(&names).is_empty());
        assert!(KernelRow::DistributionGeneral.kernels(&names).is_empty());
    }
}
