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
    /// A planner with the spec's roles and nominal parameters, We = I, Wu = 1e-3·I.
    pub fn new() -> Result<Self, DistributionError> {
        let roles = M::ROLES.map(|r| r == Role::Force);
        Ok(Self {
            distributor: Distributor::new(&roles, Default::default())?,
            parameters: M::NOMINAL_PARAMETERS,
            we: [1.0; N],
            wu: [1e-3; R],
            mechanism: core::marker::PhantomData,
        })
    }
}
