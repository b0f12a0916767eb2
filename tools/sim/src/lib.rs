//! parakin's simulation tools, on top of the embeddable path (`parakin-runtime`):
//!
//! * [`plant`]: the rigid mechanism with its drives and sensors, generic over any generated
//!   mechanism, integrated with RK4;
//! * [`trajectory`]: reference trajectories, the paper's swing among them;
//! * [`experiment`]: the paper's closed loop, a strategy of `parakin-runtime` on the plant;
//! * [`faults`]: the `faults` scenario's injections between the plant and the controller;
//! * [`evaluator`] and [`cycle`]: the kernels and the kernel cycle behind one interface,
//!   compiled, interpreted from any spec at run time, or naive (nalgebra and finite
//!   differences) — the baselines and the `--spec` path of the command line.
//!
//! These use `std` and allocate where they are set up; the plant step itself allocates
//! nothing.
#![deny(missing_docs)]
// No panics on user input: no unwrap, expect or unchecked index outside tests.
#![cfg_attr(
    not(test),
    warn(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)
)]
// `!(x >= threshold)` is deliberate: it is true for NaN, which must fail the check.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod cycle;
pub mod evaluator;
pub mod experiment;
pub mod faults;
pub mod identification;
pub mod plant;
pub mod trajectory;
