//! parakin's runtime: the kernels behind one interface, the redundant force distribution
//! and coordination, controllers, the plant simulation, the paper's experiment, and the
//! `parakin` command line.
#![deny(missing_docs)]
// Index loops mirror the matrix equations they implement.
#![allow(clippy::needless_range_loop)]
// `!(x >= threshold)` is deliberate: it is true for NaN, which must fail the check.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod cli;
pub mod control;
pub mod cycle;
pub use parakin_distribution as distribution;
pub mod evaluator;
pub mod experiment;
pub mod export;
pub use parakin_distribution::linalg;
pub mod plant;
pub mod plot;
pub mod trajectory;
