//! What a solve gives: [`FkReport`] (how it ended) and [`FkSolution`] (q with its report).

/// How a solve ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FkReport {
    /// ‖L(q) − L_meas‖₂ at the returned q (Euclidean norm, units of L).
    pub residual: f64,
    /// Trial steps taken (evaluations of L after the one at the start).
    pub iterations: usize,
    /// Whether the iteration stopped on a tolerance (always true in `Ok`; false in
    /// [`FkError::NoConvergence`](super::FkError::NoConvergence)).
    pub converged: bool,
}

/// A solution of the fixed-size wrapper.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FkSolution<const N: usize> {
    /// The generalised coordinates.
    pub q: [f64; N],
    /// Residual, iterations, convergence.
    pub report: FkReport,
}
