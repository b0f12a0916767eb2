//! Forward kinematics of a generated [`Mechanism`]: [`MechanismKinematics`] (its kernels
//! behind [`Kinematics`]), the fixed-size [`ForwardKinematics`], and its guard in a control
//! loop ([`FkGuard`], [`GuardedFk`]).

use parakin_kernel::Mechanism;

use super::error::{FkError, Quantity};
use super::kinematics::Kinematics;
use super::options::FkOptions;
use super::report::{FkReport, FkSolution};
use super::solve::{Workspace, solve_in_place};

/// The generated kernels of `M` behind [`Kinematics`].
#[derive(Debug, Clone, Copy, Default)]
pub struct MechanismKinematics<M, const N: usize, const A: usize, const P: usize>(
    core::marker::PhantomData<M>,
);

impl<M: Mechanism<N, A, P>, const N: usize, const A: usize, const P: usize> Kinematics
    for MechanismKinematics<M, N, A, P>
{
    fn dof(&self) -> usize {
        N
    }
    fn actuator_count(&self) -> usize {
        A
    }
    /// Slices of the wrong length give NaN (which the solver reports), never a panic.
    fn actuator_coordinates(&self, q: &[f64], coordinates: &mut [f64]) {
        match (
            <&[f64; N]>::try_from(q),
            <&mut [f64; A]>::try_from(&mut *coordinates),
        ) {
            (Ok(q), Ok(out)) => M::actuator_coordinates(q, out),
            _ => coordinates.fill(f64::NAN),
        }
    }
    fn wrapped(&self, i: usize) -> bool {
        M::WRAPPED.get(i).copied().unwrap_or(false)
    }
    fn actuator_jacobian(&self, q: &[f64], jacobian: &mut [f64]) {
        let mut j = [[0.0; N]; A];
        match <&[f64; N]>::try_from(q) {
            Ok(q) if jacobian.len() == N * A => {
                M::actuator_jacobian(q, &mut j);
                jacobian.copy_from_slice(j.as_flattened());
            }
            _ => jacobian.fill(f64::NAN),
        }
    }
}

/// Forward kinematics of a generated mechanism `M`: fixed sizes, the workspace on the
/// stack, allocation-free. A plain value: keep one beside the controller.
#[derive(Debug, Clone, Copy)]
pub struct ForwardKinematics<M, const N: usize, const A: usize, const P: usize> {
    /// Tolerances, limits, damping.
    pub options: FkOptions,
    kinematics: MechanismKinematics<M, N, A, P>,
}

impl<M: Mechanism<N, A, P>, const N: usize, const A: usize, const P: usize>
    ForwardKinematics<M, N, A, P>
{
    /// A solver with `options` (checked).
    pub fn new(options: FkOptions) -> Result<Self, FkError> {
        options.validate()?;
        Ok(Self {
            options,
            kinematics: MechanismKinematics(core::marker::PhantomData),
        })
    }

    /// q with L(q) = `measured`, from `start` (the previous period's q in a control loop,
    /// `M::HOME` without one).
    pub fn solve(&self, measured: &[f64; A], start: &[f64; N]) -> Result<FkSolution<N>, FkError> {
        let mut q = *start;
        let report = self.solve_in_place(measured, &mut q)?;
        Ok(FkSolution { q, report })
    }

    /// As [`ForwardKinematics::solve`], from and into `q` (see [`solve_in_place`] for what
    /// `q` holds after an error).
    pub fn solve_in_place(
        &self,
        measured: &[f64; A],
        q: &mut [f64; N],
    ) -> Result<FkReport, FkError> {
        let mut residual = [0.0; A];
        let mut trial_residual = [0.0; A];
        let mut jacobian = [[0.0; N]; A];
        let mut normal = [[0.0; N]; N];
        let mut factor = [[0.0; N]; N];
        let mut gradient = [0.0; N];
        let mut step = [0.0; N];
        let mut trial = [0.0; N];
        let mut workspace = Workspace {
            residual: &mut residual,
            trial_residual: &mut trial_residual,
            jacobian: jacobian.as_flattened_mut(),
            normal: normal.as_flattened_mut(),
            factor: factor.as_flattened_mut(),
            gradient: &mut gradient,
            step: &mut step,
            trial: &mut trial,
        };
        solve_in_place(&self.kinematics, measured, q, &self.options, &mut workspace)
    }
}

/// The guard of forward kinematics in a control loop ([`ForwardKinematics::solve_guarded`]):
/// the last safe q, the bounds, and the counts of what it refused.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FkGuard<const N: usize, const A: usize> {
    /// Largest plausible change of each measured actuator coordinate from one call to the
    /// next (m or rad); a larger jump is a spike. Default infinite (no check).
    pub max_jump: [f64; A],
    /// σ_min(J_r) under which the pose counts as too close to a singularity and is
    /// refused (raises [`FkOptions::singular_threshold`] when larger). Default 1e-3.
    pub singular_threshold: f64,
    last_q: Option<[f64; N]>,
    last_measured: Option<[f64; A]>,
    counts: crate::guard::GuardCounts,
}

impl<const N: usize, const A: usize> Default for FkGuard<N, A> {
    fn default() -> Self {
        Self {
            max_jump: [f64::INFINITY; A],
            singular_threshold: 1e-3,
            last_q: None,
            last_measured: None,
            counts: crate::guard::GuardCounts::default(),
        }
    }
}

impl<const N: usize, const A: usize> FkGuard<N, A> {
    /// The counts (`non_finite_measurement`, `spike`, `singular_pose`, `fk_rejected`).
    pub fn counts(&self) -> crate::guard::GuardCounts {
        self.counts
    }

    /// The last safe q, if any.
    pub fn last_safe(&self) -> Option<[f64; N]> {
        self.last_q
    }
}

/// What [`ForwardKinematics::solve_guarded`] gives: a q to use, and whether it is new.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GuardedFk<const N: usize> {
    /// The fresh solution, or the last safe q when `refused` is set.
    pub q: [f64; N],
    /// Why this call's measurement was refused (`None`: `q` is fresh).
    pub refused: Option<FkError>,
}

impl<M: Mechanism<N, A, P>, const N: usize, const A: usize, const P: usize>
    ForwardKinematics<M, N, A, P>
{
    /// [`ForwardKinematics::solve`] behind `guard`: from the last safe q (or `start` the
    /// first time), a non-finite measurement, a jump beyond `guard.max_jump`, a pose with
    /// σ_min(J_r) under the guard's threshold, an inconsistent or unconverged solve are
    /// refused and counted, and the last safe q is returned. Errors only while no q has
    /// been safe yet.
    pub fn solve_guarded(
        &self,
        measured: &[f64; A],
        start: &[f64; N],
        guard: &mut FkGuard<N, A>,
    ) -> Result<GuardedFk<N>, FkError> {
        use crate::guard::bump;
        let refusal = if let Some(index) = measured.iter().position(|x| !x.is_finite()) {
            bump(&mut guard.counts.non_finite_measurement);
            FkError::NonFinite {
                what: Quantity::Measured,
                index,
            }
        } else if let Some((index, jump)) = guard.last_measured.and_then(|last| {
            let changes = measured.iter().zip(&last).zip(&guard.max_jump);
            changes.enumerate().find_map(|(i, ((x, previous), max))| {
                let jump = x - previous;
                (!(jump.abs() <= *max)).then_some((i, jump))
            })
        }) {
            bump(&mut guard.counts.spike);
            FkError::Jump { index, jump }
        } else {
            let mut options = self.options;
            if guard.singular_threshold > options.singular_threshold {
                options.singular_threshold = guard.singular_threshold;
            }
            let solver = Self {
                options,
                kinematics: MechanismKinematics(core::marker::PhantomData),
            };
            let mut q = guard.last_q.unwrap_or(*start);
            match solver.solve_in_place(measured, &mut q) {
                Ok(_) => {
                    guard.last_q = Some(q);
                    guard.last_measured = Some(*measured);
                    return Ok(GuardedFk { q, refused: None });
                }
                Err(e @ FkError::Singular { .. }) => {
                    bump(&mut guard.counts.singular_pose);
                    e
                }
                Err(e @ (FkError::Inconsistent { .. } | FkError::NoConvergence { .. })) => {
                    bump(&mut guard.counts.fk_rejected);
                    e
                }
                Err(e) => return Err(e),
            }
        };
        match guard.last_q {
            Some(q) => Ok(GuardedFk {
                q,
                refused: Some(refusal),
            }),
            None => Err(refusal),
        }
    }
}
