//! The kernel cycle: what every controller needs from the generated kernels each period,
//! evaluated at the *desired* state (q, q̇, q̈) of the trajectory with the controller's own
//! (nominal) inertial parameters — the plan is a feed-forward, independent of the noisy
//! measurements.

use crate::distribution::{DistributionError, Distributor, clip_to_limits};
use crate::trajectory::State;
use parakin_generated::{Mechanism, Role};

/// The plan of one control period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plan<const N: usize, const A: usize, const R: usize> {
    /// Desired q, q̇, q̈.
    pub state: State<N>,
    /// Desired actuator coordinates L(q) (m or rad).
    pub position: [f64; A],
    /// Desired actuator rates L̇ = J_r·q̇.
    pub rate: [f64; A],
    /// Desired actuator accelerations L̈ = J_r·q̈ + J̇_r·q̇.
    pub acceleration: [f64; A],
    /// τ_req = M·q̈ + c + G.
    pub tau_req: [f64; N],
    /// f_nr = J_nr⁻ᵀ·τ_req (position actuators alone).
    pub non_redundant: [f64; N],
    /// The desired forces: the minimum-norm distribution f_r clipped to the limits (the
    /// paper's force protection).
    pub forces: [f64; A],
    /// K_c (N×R).
    pub kc: [[f64; R]; N],
    /// K_sync (R×N).
    pub ksync: [[f64; N]; R],
}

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
    mechanism: core::marker::PhantomData<M>,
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

    /// The kernel cycle: L, J_r, J̇_r·q̇, τ_req, f_nr, f_r, K_c and K_sync at `state`.
    pub fn plan(&self, state: &State<N>) -> Result<Plan<N, A, R>, DistributionError> {
        let mut position = [0.0; A];
        M::actuator_coordinates(&state.q, &mut position);
        let mut jr = [[0.0; N]; A];
        M::actuator_jacobian(&state.q, &mut jr);
        let mut bias = [0.0; A];
        M::actuator_jacobian_rate_times_qd(&state.q, &state.qd, &mut bias);
        let mut tau_req = [0.0; N];
        M::inverse_dynamics(
            &state.q,
            &state.qd,
            &state.qdd,
            &self.parameters,
            &mut tau_req,
        );
        let rate = core::array::from_fn(|i| dot(&jr[i], &state.qd));
        let acceleration = core::array::from_fn(|i| dot(&jr[i], &state.qdd) + bias[i]);
        let non_redundant = self.distributor.non_redundant(&jr, &tau_req)?;
        let mut forces = self.distributor.minimum_norm(&jr, &tau_req)?;
        clip_to_limits(&mut forces, &M::LIMITS);
        let kc = self.distributor.coordination(&jr)?;
        let ksync = Distributor::<N, A, R>::synchronous(&kc, &self.we, &self.wu)?;
        Ok(Plan {
            state: *state,
            position,
            rate,
            acceleration,
            tau_req,
            non_redundant,
            forces,
            kc,
            ksync,
        })
    }
}

fn dot<const N: usize>(a: &[f64; N], b: &[f64; N]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}
