//! parakin's runtime: the kernels behind one interface, the redundant force distribution
//! and coordination, controllers, the plant simulation, the paper's experiment, and the
//! `parakin` command line.
#![deny(missing_docs)]

pub mod cli;
pub mod distribution;
pub mod evaluator;
pub mod linalg;
