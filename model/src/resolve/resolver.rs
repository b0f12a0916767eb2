//! The resolver ([`Resolver`]): the state every step of resolution shares — the source for
//! spans, the diagnostics, the parameters' values. The steps (`super`'s submodules) each
//! add their methods to it, and `super` walks the spec with them; this module knows none.

use std::collections::HashMap;

use crate::diagnostic::{Diags, Source};

pub(super) struct Resolver<'s, 't> {
    pub(super) source: &'s Source<'t>,
    pub(super) diags: Diags,
    /// Parameter values; `None` for a parameter whose definition is in error.
    pub(super) params: HashMap<String, Option<f64>>,
    pub(super) param_names: Vec<String>,
}
