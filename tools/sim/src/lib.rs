//! parakin's simulation tools, on top of the embeddable path (`parakin-runtime`):
//!
//! * [`plant`]: the rigid mechanism with its drives and sensors, generic over any generated
//!   mechanism, integrated with RK4;
//! * [`trajectory`]: reference trajectories, the paper's swing among them;
//! * [`experiment`]: the paper's closed loop, a strategy of `parakin-runtime` on the plant;
//! * [`identification`]: the plant's parameters and drive friction from its sensors, which
//!   the experiment's identified-model strategy runs first; both build on the plant run of
//!   a scenario and on the errors (the private `scenario` and `error`, re-exported by
//!   them);
//! * [`faults`]: the `faults` scenario's injections between the plant and the controller;
//! * [`evaluator`] and [`cycle`]: the kernels and the kernel cycle behind one interface,
//!   compiled, interpreted from any spec at run time, or naive (nalgebra and finite
//!   differences) — the baselines and the `--spec` path of the command line.
//!
//! These use `std` and allocate where they are set up; the plant step itself allocates
//! nothing.
//!
//! **Features.** `host` (default) adds what only the installed tools need: the evaluators
//! and cycles (the symbolic engine), trajectory descriptions (the spec model), the
//! reference robot's runs, and the [`dense`] backend on faer and nalgebra. Without it
//! the crate is the generic code alone — plant, trajectories, experiment, faults,
//! identification — on the embeddable crates, nalgebra and `std`: what `parakin simulate` compiles
//! for a spec at run time, with the dense solves left to the program that loads it.
#![deny(missing_docs)]
// No panics on user input: no unwrap, expect or unchecked index outside tests.
#![cfg_attr(
    not(test),
    warn(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)
)]
// `!(x >= threshold)` is deliberate: it is true for NaN, which must fail the check.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

#[cfg(feature = "host")]
pub mod cycle;
pub mod dense;
mod error;
#[cfg(feature = "host")]
pub mod evaluator;
pub mod experiment;
pub mod faults;
pub mod identification;
pub mod plant;
mod scenario;
pub mod trajectory;
