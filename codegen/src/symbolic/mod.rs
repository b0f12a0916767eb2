//! The symbolic engine: a hash-consed expression graph with folding, differentiation,
//! scheduling (CSE and operation counts) and an interpreter.

pub mod diff;
pub mod graph;
pub mod linalg;
pub mod schedule;
pub mod tape;

pub use diff::{Differentiator, derivative, time_derivative};
pub use graph::{Graph, Id, Input, Node, Var};
pub use schedule::{OperationCount, Schedule};
pub use tape::{Inputs, Tape};
