//! [`Distributor`]: the distribution and coordination on fixed-size arrays, over the
//! slice functions and [`fixed::cycle_forces`].

use crate::bounded::bounded_forces;
use crate::dims::Dims;
use crate::error::DistributionError;
use crate::fixed;
use crate::minimum_norm::minimum_norm_forces;
use crate::non_redundant::{
    coordination_matrix, non_redundant_and_coordination, non_redundant_forces,
};
use crate::partition::Partition;
use crate::settings::DistributionSettings;
use crate::synchronous::synchronous_gain;

/// The distribution and coordination of one mechanism with N coordinates, A actuators
/// and R = A − N redundant ones, on fixed-size arrays (the control cycle's form).
#[derive(Debug, Clone, Copy)]
pub struct Distributor<const N: usize, const A: usize, const R: usize> {
    /// Which actuators are position and force controlled.
    pub partition: Partition<N, R>,
    /// Singularity threshold.
    pub settings: DistributionSettings,
    /// The order in which the kernel cycle's distribution takes J_nr's rows as pivots
    /// ([`fixed::cycle_forces`]): the natural order from [`Distributor::new`], partial
    /// pivoting's at a configuration from [`Distributor::with_pivots_at`].
    pub pivots: [usize; N],
}

impl<const N: usize, const A: usize, const R: usize> Distributor<N, A, R> {
    /// A distributor for actuators whose roles are `force_controlled`.
    pub fn new(
        force_controlled: &[bool; A],
        settings: DistributionSettings,
    ) -> Result<Self, DistributionError> {
        Ok(Self {
            partition: Partition::from_roles(force_controlled)?,
            settings,
            pivots: core::array::from_fn(|r| r),
        })
    }

    /// The same distributor with the pivot order partial pivoting takes at `jr`
    /// ([`fixed::pivot_order`]): the kernel cycle then factorises J_nr without row
    /// exchanges wherever that order stands (near that configuration).
    pub fn with_pivots_at(self, jr: &[[f64; N]; A]) -> Self {
        Self {
            pivots: fixed::pivot_order(jr, &self.partition.position),
            ..self
        }
    }

    pub(crate) fn dims(&self) -> Dims<'_> {
        Dims {
            actuators: A,
            dof: N,
            position: &self.partition.position,
            force: &self.partition.force,
        }
    }

    /// f_nr = J_nr⁻ᵀ·τ_req.
    pub fn non_redundant(
        &self,
        jr: &[[f64; N]; A],
        tau: &[f64; N],
    ) -> Result<[f64; N], DistributionError> {
        let mut f = [0.0; N];
        non_redundant_forces(jr.as_flattened(), &self.dims(), tau, &self.settings, &mut f)?;
        Ok(f)
    }

    /// f_r = J_r·(J_rᵀ·J_r)⁻¹·τ_req.
    pub fn minimum_norm(
        &self,
        jr: &[[f64; N]; A],
        tau: &[f64; N],
    ) -> Result<[f64; A], DistributionError> {
        let mut f = [0.0; A];
        minimum_norm_forces(jr.as_flattened(), &self.dims(), tau, &self.settings, &mut f)?;
        Ok(f)
    }

    /// The least-norm forces within ±limits with J_rᵀ·f = τ_req.
    pub fn bounded(
        &self,
        jr: &[[f64; N]; A],
        tau: &[f64; N],
        limits: &[f64; A],
    ) -> Result<[f64; A], DistributionError> {
        let mut f = [0.0; A];
        bounded_forces(
            jr.as_flattened(),
            &self.dims(),
            tau,
            limits,
            &self.settings,
            &mut f,
        )?;
        Ok(f)
    }

    /// K_c = J_d⁻ᵀ·J_Rᵀ (N×R).
    pub fn coordination(&self, jr: &[[f64; N]; A]) -> Result<[[f64; R]; N], DistributionError> {
        let mut kc = [[0.0; R]; N];
        coordination_matrix(
            jr.as_flattened(),
            &self.dims(),
            &self.settings,
            kc.as_flattened_mut(),
        )?;
        Ok(kc)
    }

    /// f_nr and K_c from one factorisation of J_nr (the same values as
    /// [`Distributor::non_redundant`] and [`Distributor::coordination`]).
    #[allow(clippy::type_complexity)]
    pub fn non_redundant_and_coordination(
        &self,
        jr: &[[f64; N]; A],
        tau: &[f64; N],
    ) -> Result<([f64; N], [[f64; R]; N]), DistributionError> {
        let mut f = [0.0; N];
        let mut kc = [[0.0; R]; N];
        non_redundant_and_coordination(
            jr.as_flattened(),
            &self.dims(),
            tau,
            &self.settings,
            &mut f,
            kc.as_flattened_mut(),
        )?;
        Ok((f, kc))
    }

    /// f_nr, K_c, f_r and K_sync in one call on fixed-size arrays
    /// ([`fixed::cycle_forces`]): the kernel cycle's distribution, equal to
    /// [`Distributor::non_redundant_and_coordination`], [`Distributor::minimum_norm`] and
    /// [`Distributor::synchronous`] to rounding.
    #[allow(clippy::type_complexity)]
    pub fn cycle_forces(
        &self,
        jr: &[[f64; N]; A],
        tau: &[f64; N],
        we: &[f64; N],
        wu: &[f64; R],
    ) -> Result<([f64; N], [[f64; R]; N], [f64; A], [[f64; N]; R]), DistributionError> {
        let (mut f_nr, mut kc, mut f_r, mut ksync) =
            ([0.0; N], [[0.0; R]; N], [0.0; A], [[0.0; N]; R]);
        fixed::cycle_forces(
            jr,
            tau,
            &self.partition,
            &self.pivots,
            &self.settings,
            we,
            wu,
            &mut f_nr,
            &mut kc,
            &mut f_r,
            &mut ksync,
        )?;
        Ok((f_nr, kc, f_r, ksync))
    }

    /// K_sync = (K_cᵀ·We·K_c + Wu)⁻¹·K_cᵀ·We (R×N).
    pub fn synchronous(
        kc: &[[f64; R]; N],
        we: &[f64; N],
        wu: &[f64; R],
    ) -> Result<[[f64; N]; R], DistributionError> {
        let mut k = [[0.0; N]; R];
        synchronous_gain(kc.as_flattened(), we, wu, k.as_flattened_mut())?;
        Ok(k)
    }
}
