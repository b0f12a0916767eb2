//! The `parakin` command line: the argument parsing and the commands ([`cli`]), calls
//! into the libraries — the spec model, the code generator, the simulation tools
//! (`parakin-sim`), the plots and pictures (`parakin-plot`), the MuJoCo export
//! (`parakin-export`) — and what only the command line needs: the experiment's tables and
//! files ([`report`]), the warnings on the actuators' limits ([`limits`]), the workspace
//! maps ([`workspace`]), the benchmarks (`parakin bench`) and the run-time specialisation
//! of a spec that is not built in ([`jit`]), and the float format of their CSV ([`floats`]).
//! [`atomic`], [`export`] and [`names`] are
//! libraries re-exported under the paths the specialisation's cache and the Python
//! bindings use.
#![deny(missing_docs)]
// No panics on user input: no unwrap, expect or unchecked index outside tests.
#![cfg_attr(
    not(test),
    warn(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)
)]
// `!(x >= threshold)` is deliberate: it is true for NaN, which must fail the check.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod cli;
pub mod floats;
pub mod jit;
pub mod limits;
pub mod report;
pub mod workspace;

/// Output files written atomically, [`parakin_atomic`] (the path the run-time
/// specialisation's cache writes through).
pub use parakin_atomic as atomic;
/// The exports to other tools' formats, [`parakin_export`] (the path the Python bindings
/// use).
pub use parakin_export as export;
/// The names a mechanism's outputs speak of, [`parakin_model::names`] (the path the Python
/// bindings use).
pub use parakin_model::names;
