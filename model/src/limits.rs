//! The limits parakin puts on what it reads: the size of a spec or trajectory file
//! ([`MAX_SPEC_BYTES`], checked on the text) and the counts of a mechanism
//! ([`MAX_ACTUATORS`], [`MAX_COORDINATES`], [`MAX_LIMBS`], checked by validation). Re-exported
//! at the crate's root; below everything that checks them.

/// The largest spec (or trajectory) file parakin reads, in bytes (1 MiB: the largest
/// built-in spec is 10 kB). A larger file is refused before it is parsed, at the byte where
/// it crosses the limit.
pub const MAX_SPEC_BYTES: usize = 1 << 20;

/// The most actuators a mechanism may have: the embeddable path's limit. The redundant
/// force distribution and the coordination solve in stack scratch of at most 16 rows
/// (`parakin_distribution::linalg::MAX_DIM`), so a spec with more actuators could be
/// derived but never controlled; validation refuses it instead.
pub const MAX_ACTUATORS: usize = 16;

/// The most generalised coordinates (degrees of freedom): at most one per actuator, since
/// every coordinate needs a position actuator, so [`MAX_ACTUATORS`].
pub const MAX_COORDINATES: usize = MAX_ACTUATORS;

/// The most limbs, passive ones included. Each adds a constraint to the derivation, whose
/// size grows with the limbs times the coordinates; four per actuator is far beyond any
/// mechanism of our field and keeps a hand-typed spec from stalling the code generator.
pub const MAX_LIMBS: usize = 4 * MAX_ACTUATORS;
