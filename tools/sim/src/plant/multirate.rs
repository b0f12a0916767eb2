//! The multirate integrator's rigid terms ([`super::Integrator::Multirate`]): J_r, M and
//! c + G evaluated at the start of each control period and extrapolated linearly over it
//! from the previous period's evaluation,
//!
//! ```text
//!     X(t) = X_n + (t − t_n)·(X_n − X_{n−1})/(t_n − t_{n−1}).
//! ```

/// The rigid terms at one instant (or, as a slope, their rates of change per second).
#[derive(Debug, Clone, Copy)]
pub(super) struct RigidNode<const N: usize, const A: usize> {
    /// Plant time of the evaluation, s.
    pub(super) time: f64,
    /// J_r(q) (A×N).
    pub(super) jacobian: [[f64; N]; A],
    /// M(q) (N×N).
    pub(super) mass: [[f64; N]; N],
    /// c(q, q̇) + G(q).
    pub(super) bias: [f64; N],
}

impl<const N: usize, const A: usize> RigidNode<N, A> {
    /// Zero terms at `time`, to be filled by `forward_dynamics_terms`.
    pub(super) fn zero(time: f64) -> Self {
        Self {
            time,
            jacobian: [[0.0; N]; A],
            mass: [[0.0; N]; N],
            bias: [0.0; N],
        }
    }

    /// (self − previous)/(self.time − previous.time), entrywise: the slope of the line
    /// through the two evaluations, or `None` when `previous` is not earlier.
    pub(super) fn slope_from(&self, previous: &Self) -> Option<Self> {
        if !(self.time > previous.time) {
            return None;
        }
        let rate = 1.0 / (self.time - previous.time);
        let mut slope = Self::zero(self.time);
        combine(&mut slope, self, previous, |a, b| (a - b) * rate);
        Some(slope)
    }

    /// self + dt·slope, entrywise: the terms extrapolated to `self.time + dt`.
    #[inline]
    pub(super) fn extrapolated(&self, slope: &Self, dt: f64) -> Self {
        let mut out = Self::zero(self.time + dt);
        combine(&mut out, self, slope, |a, b| a + dt * b);
        out
    }
}

/// out = op(a, b) entrywise over the three arrays of a [`RigidNode`].
#[inline(always)]
fn combine<const N: usize, const A: usize>(
    out: &mut RigidNode<N, A>,
    a: &RigidNode<N, A>,
    b: &RigidNode<N, A>,
    op: impl Fn(f64, f64) -> f64,
) {
    let rows = out
        .jacobian
        .iter_mut()
        .zip(a.jacobian.iter().zip(&b.jacobian))
        .map(|(o, (x, y))| (o.as_mut_slice(), x.as_slice(), y.as_slice()))
        .chain(
            out.mass
                .iter_mut()
                .zip(a.mass.iter().zip(&b.mass))
                .map(|(o, (x, y))| (o.as_mut_slice(), x.as_slice(), y.as_slice())),
        )
        .chain(core::iter::once((
            out.bias.as_mut_slice(),
            a.bias.as_slice(),
            b.bias.as_slice(),
        )));
    for (o, x, y) in rows {
        for (o, (x, y)) in o.iter_mut().zip(x.iter().zip(y)) {
            *o = op(*x, *y);
        }
    }
}
