//! From a mechanism to symbols: kinematics, dynamics and the kernel set.

pub mod dyads;
pub mod dynamics;
pub mod frames;
pub mod kernels;
pub mod kinematics;
pub mod limbs;
mod parameters;
pub mod spatial;

pub use dynamics::{Dynamics, Parameter};
pub use kernels::{Kernel, KernelSet, Output, Shape, kernel_set};
pub use kinematics::SymbolicKinematics;
