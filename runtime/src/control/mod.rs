//! Controllers: the kernel cycle ([`plan`]), the force–position hybrid controller with its
//! five strategies ([`hybrid`]) and the back-propagation networks ([`network`]).

pub mod hybrid;
pub mod network;
pub mod plan;

pub use hybrid::{ControlConfig, Controller, HybridController, Strategy};
pub use network::Network;
pub use plan::{Plan, Planner};
