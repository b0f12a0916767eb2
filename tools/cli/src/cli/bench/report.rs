//! Everything a `parakin bench` run measured, as one value ([`BenchReport`]): what was
//! timed, the kernel and control tables, the whole-program timings and the machine, which
//! [`super::markdown`] and [`super::json`] render.

use super::control::Control;
use super::machine::Machine;
use super::rows::{KernelTable, KernelTimes};
use super::timer::Timer;

/// The figures of one run and what they are of.
#[derive(Debug, Clone)]
pub(super) struct BenchReport {
    /// The mechanism's name.
    pub(super) mechanism: String,
    /// The spec it was read from, as reported.
    pub(super) spec: String,
    /// Whether the compiled reference kernels were timed (else the spec's interpreted
    /// tapes stand for them).
    pub(super) compiled: bool,
    /// Whether the budget was the short one (no experiment run or identification).
    pub(super) quick: bool,
    /// The timer's budget.
    pub(super) timer: Timer,
    /// The kernel table.
    pub(super) kernels: KernelTable,
    /// The control table (compiled only).
    pub(super) control: Option<Control>,
    /// The CasADi baselines timed (`--casadi`).
    pub(super) casadi: Vec<CasadiFigure>,
    /// Spec → formatted source, s.
    pub(super) codegen_s: f64,
    /// One workspace slice, s.
    pub(super) workspace_slice_s: f64,
    /// Where and when.
    pub(super) machine: Machine,
}

/// One CasADi baseline's figure.
#[derive(Debug, Clone)]
pub(super) struct CasadiFigure {
    /// The library's file stem (`lagrange`, `graph`).
    pub(super) name: String,
    /// The library.
    pub(super) path: std::path::PathBuf,
    /// Its kernel cycle (J̇_r·q̇ included), ns.
    pub(super) ns: f64,
    /// Its outputs' largest relative deviation from the kernel cycle's.
    pub(super) deviation: f64,
}

impl BenchReport {
    /// The figure that stands for a row: the compiled kernels' where they were timed, else
    /// the interpreted tapes'.
    pub(super) fn primary(&self, row: &KernelTimes) -> Option<f64> {
        if self.compiled {
            row.generated
        } else {
            row.interpreted
        }
    }

    /// The implementation the primary figures are of.
    pub(super) fn implementation(&self) -> &'static str {
        if self.compiled {
            "compiled"
        } else {
            "interpreted"
        }
    }
}
