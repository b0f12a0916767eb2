//! The items of a spec, one module per kind, in the order they are resolved: the
//! [`coordinates`], the [`bodies`] and the points on them, the [`joints`], the [`limbs`]
//! (length limbs and dyads), the [`drives`] and the [`actuators`]. An item that refers to
//! one in error is skipped silently; the first error is reported where it is.

mod actuators;
mod bodies;
mod coordinates;
mod drives;
mod joints;
mod limbs;
