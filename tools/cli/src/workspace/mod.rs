//! Workspace maps (`parakin workspace`): over slices of the coordinate ranges, two
//! coordinates at a time and the others at home, where the mechanism can go (every drive
//! within its stroke, J_nr and J_r regular, the forces holding a payload within the
//! limits), how well conditioned J_nr and J_r are there, and the largest drive force.
//!
//! [`slice`](mod@slice) chooses the pairs and their grids, [`point`] evaluates one configuration,
//! [`map`] a whole slice in parallel, [`output`] writes the CSV and the heat maps.

pub mod map;
pub mod output;
pub mod point;
pub mod slice;

pub use map::{SliceMap, SliceSummary};
pub use point::{Blocker, Conditioning, Holding, Payload, PointReport, Probe};
pub use slice::{Pair, default_pairs, parse_pair};
