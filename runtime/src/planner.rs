//! The planner ([`Planner`]): what the controllers believe of mechanism `M` — its
//! distribution (the roles and the singularity threshold), its inertial parameters and the
//! weights of K_sync. The kernel cycle ([`crate::kernel_cycle`]) runs with these, and the
//! plan ([`Planner::plan`], in [`crate::plan`]) is built on that cycle; this module knows
//! neither.

use parakin_distribution::{DistributionError, Distributor};
use parakin_kernel::{Mechanism, Role};

/// Evaluates plans for mechanism `M`.
#[derive(Debug, Clone, Copy)]
pub struct Planner<M, const N: usize, const A: usize, const P: usize, const R: usize> {
    /// The distribution (roles, singularity threshold).
    pub distributor: Distributor<N, A, R>,
    /// The controller's inertial parameters (what it believes).
    pub parameters: [f64; P],
    /// We (N), the weights of the drive errors in K_sync.
    pub we: [f64; N],
    /// Wu (R), the weights of the corrections in K_sync.
    pub wu: [f64; R],
    pub(crate) mechanism: core::marker::PhantomData<M>,
}

impl<M: Mechanism<N, A, P>, const N: usize, const A: usize, const P: usize, const R: usize>
    Planner<M, N, A, P, R>
{
    /// A planner with the spec's roles and nominal parameters, We = I, Wu = 1e-3·I, and
    /// J_nr's pivot order of the home configuration.
    pub fn new() -> Result<Self, DistributionError> {
        let roles = M::ROLES.map(|r| r == Role::Force);
        let mut home = [[0.0; N]; A];
        M::actuator_jacobian(&M::HOME, &mut home);
        Ok(Self {
            distributor: Distributor::new(&roles, Default::default())?.with_pivots_at(&home),
            parameters: M::NOMINAL_PARAMETERS,
            we: [1.0; N],
            wu: [1e-3; R],
            mechanism: core::marker::PhantomData,
        })
    }

    /// Wu = w·diag(K_cᵀ·We·K_c) of K_c at `q`: each redundant drive's correction weighed
    /// against its own image in the position drives. With one redundant drive, K_c = k,
    /// K_sync·e₀ = kᵀ·We·e₀/((1 + w)·kᵀ·We·k): the share 1/(1 + w) of the least-squares
    /// correction, whatever the units of its force and however strongly the geometry
    /// couples it (an absolute Wu weighs N against N·m, and a drive that K_c maps onto the
    /// position drives by |k|² = 6.3, as on the reference robot, takes 76 % of the
    /// least-squares correction at Wu = 2, one with |k|² = 0.47, as on the hexapod, 19 %).
    /// Where a column of K_c vanishes (a redundant drive the position drives do not see),
    /// its weight is w.
    pub fn relative_coordination_weights(
        &self,
        q: &[f64; N],
        w: f64,
    ) -> Result<[f64; R], DistributionError> {
        let mut jr = [[0.0; N]; A];
        M::actuator_jacobian(q, &mut jr);
        let kc = self.distributor.coordination(&jr)?;
        Ok(core::array::from_fn(|j| {
            let image: f64 = kc
                .iter()
                .zip(&self.we)
                .map(|(row, we)| we * row.get(j).map_or(0.0, |k| k * k))
                .sum();
            if image > 0.0 { w * image } else { w }
        }))
    }
}
