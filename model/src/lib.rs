//! parakin's mechanism description.
//!
//! A spec file (TOML, see `specs/three_platform.toml`) goes through fixed phases:
//! parse → resolve names and parameters → validate → [`Mechanism`]. The first phase that
//! finds a problem stops there and reports every problem it found as a [`SpecError`].
//!
//! # The spec format
//!
//! - `[mechanism]`: `name` (a snake_case Rust identifier: it names the generated module),
//!   optional `description`, `gravity = [x, y, z]`, optional `end_effector` (the body that
//!   carries the tool or payload; default the deepest body of the tree).
//! - Wherever a number is expected, a TOML number or a string holding an expression of
//!   parameters: `+ - * / ^`, parentheses, `sqrt sin cos tan atan atan2(y, x) abs`, `pi`.
//!   A non-finite result (`1/0`) is an error.
//! - `[parameters]`: `name = value`, in any order; cycles are errors.
//! - `[[coordinate]]`: `name`, `home`, optional `range = [min, max]` (default home ± 0.2).
//! - `[[body]]`: `name` and either `fixed = true` (exactly one; it becomes body 0) or `mass`
//!   (≥ 0: a massless carriage is allowed; the code generator then checks that M(q) at home
//!   is positive definite, naming the coordinates that carry no inertia),
//!   `com` and `inertia` (`[Ixx, Iyy, Izz]` or `[Ixx, Iyy, Izz, Ixy, Ixz, Iyz]`, about the
//!   centre of mass, body axes).
//! - `[[joint]]`: `name`, `type` (`revolute`, `prismatic`: `axis` + `coordinate`;
//!   `universal`: `axes` + 2 `coordinates`; `free`: 6 `coordinates`), `parent`, `child`,
//!   optional `parent_point` and `child_point` (default the origin). The joints must form a
//!   tree rooted at the fixed body, each coordinate used by exactly one joint.
//! - `[points]`: `name = { body, at = [x, y, z] }`.
//! - `[limb_links]`: optional default `lower` and `upper` links
//!   (`{ mass, com, inertia_perpendicular }`); `[[limb]]`: `name`, `from`, `to` (points on two
//!   different bodies), `joints` (two of `revolute`, `universal`, `spherical`), optional
//!   `lower_link` and `upper_link`.
//! - `[drives.NAME]`: `transmission` (`ball_screw` with `lead`, or `gear` with `ratio`),
//!   `efficiency`, `rotor_inertia`, `viscous_damping`, `coulomb_friction`, `stiffness`,
//!   `damping`.
//! - `[[actuator]]`: `number` (1..=n, each once), optional `name` (default: what it drives),
//!   `limb` or `coordinate`, `role` (`position` or `force`), `limit`, optional `drive`,
//!   optional `stroke = [min, max]` (the range of the actuator coordinate: m for a limb's
//!   length, m or rad for a coordinate; min < max, both finite). At least one actuator per
//!   coordinate. Whether home lies within a stroke needs L(q), so it is checked by the
//!   tools that evaluate the kinematics (`parakin workspace`), not by the model.
//!
//! Every name is an identifier (`[A-Za-z_][A-Za-z0-9_]*`), unique within its kind.
//!
//! Trajectories in a mechanism's coordinates have a TOML description of their own, parsed
//! against a mechanism with the same diagnostics: see [`trajectory`].
//!
//! ```
//! let m = parakin_model::reference();
//! assert_eq!(m.name, "three_platform");
//! assert_eq!(m.dof(), 5);
//! ```
#![deny(missing_docs)]

mod diagnostic;
mod expr;
pub mod mechanism;
mod raw;
mod resolve;
mod suggest;
pub mod trajectory;
mod validate;

pub use diagnostic::{Diagnostic, SpecError};
pub use mechanism::*;
pub use trajectory::Trajectory;

use diagnostic::{Diags, Source};

/// The reference robot's spec, embedded so that every command has a default.
pub const REFERENCE_SPEC: &str = include_str!("../specs/three_platform.toml");
/// The file name the embedded reference spec is reported under.
pub const REFERENCE_SPEC_NAME: &str = "model/specs/three_platform.toml";

/// Parses, resolves and validates a spec; `file_name` is what diagnostics call the file.
pub fn parse(source: &str, file_name: &str) -> Result<Mechanism, SpecError> {
    let src = Source::new(source, file_name);
    let mut diags = Diags::default();
    let Some(spec) = raw::parse(source, &mut diags) else {
        return Err(diags.into_error(&src));
    };
    let draft = resolve::resolve(&spec, &src).map_err(|d| d.into_error(&src))?;
    validate::validate(draft, &src).map_err(|d| d.into_error(&src))
}

/// Reads and parses a spec file; an unreadable file is a [`SpecError`] naming the path.
pub fn load(path: &std::path::Path) -> Result<Mechanism, SpecError> {
    let text = std::fs::read_to_string(path).map_err(|e| SpecError::unreadable(path, &e))?;
    parse(&text, &path.display().to_string())
}

/// The reference mechanism, from the embedded [`REFERENCE_SPEC`].
pub fn reference() -> Mechanism {
    // Invariant: the embedded reference spec parses (tested by `tests/reference.rs`).
    parse(REFERENCE_SPEC, REFERENCE_SPEC_NAME).expect("the embedded reference spec is valid")
}
