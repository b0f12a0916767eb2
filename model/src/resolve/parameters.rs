//! The `[parameters]`: each a number or an expression of the others, evaluated in
//! dependency order (declaration order does not matter); names that are not identifiers or
//! are reserved, unknown names and cycles are errors.
//!
//! The indices are those of the entries, into vectors of their length (`defs`, `deps`,
//! `values`, `state`, ...), and the depth-first search's own stack positions: an invariant
//! of the algorithm, whatever the spec says.

use std::collections::HashMap;

use super::resolver::Resolver;
use super::values::map_span;
use crate::diagnostic::Span;
use crate::expr::{self, Expr};
use crate::raw::{self, SStr, SVal, Value};
use crate::suggest;

/// A parameter definition while the parameters are resolved.
enum ParamDef {
    Number(f64),
    Expr(Expr, Option<usize>),
    Failed,
}

/// What each parameter's expression reads: (the parameter read, the span of its name).
type Dependencies = Vec<Vec<(usize, Span)>>;

impl Resolver<'_, '_> {
    /// The parameters' values in spec order, every definition checked; `None` when one is
    /// in error. Records each value (or its failure) for the expressions of the items.
    #[allow(clippy::indexing_slicing)]
    pub(super) fn parameters(
        &mut self,
        entries: &raw::Entries<SVal>,
    ) -> Option<Vec<(String, f64)>> {
        let entries = &entries.0;
        let (mut defs, index) = self.parameter_definitions(entries);
        let deps = self.parameter_dependencies(entries, &mut defs, &index);
        let values = self.parameter_values(entries, &defs, &deps, &index);
        for (i, (key, _)) in entries.iter().enumerate() {
            // The first definition of a name wins; TOML rejects duplicate keys anyway.
            self.params
                .entry(key.get_ref().clone())
                .or_insert(values[i]);
        }
        let resolved: Option<Vec<(String, f64)>> = entries
            .iter()
            .zip(&values)
            .map(|((key, _), v)| v.map(|v| (key.get_ref().clone(), v)))
            .collect();
        resolved
    }

    /// Each entry's definition, its name checked (an identifier, not reserved), and the
    /// index of each name.
    fn parameter_definitions<'e>(
        &mut self,
        entries: &'e [(SStr, SVal)],
    ) -> (Vec<ParamDef>, HashMap<&'e str, usize>) {
        let mut defs: Vec<ParamDef> = Vec::with_capacity(entries.len());
        let mut index: HashMap<&str, usize> = HashMap::new();
        for (i, (key, value)) in entries.iter().enumerate() {
            let name = key.get_ref();
            if !expr::is_identifier(name) {
                self.diags.error_hint(
                    key.span(),
                    format!("parameter name `{name}` is not an identifier"),
                    "expressions can only refer to names of ASCII letters, digits and `_`, \
                     not starting with a digit",
                );
            } else if expr::is_reserved(name) {
                self.diags.error_hint(
                    key.span(),
                    format!("parameter name `{name}` is reserved"),
                    "`pi` and the function names sqrt, sin, cos, tan, atan, atan2, abs cannot \
                     name parameters",
                );
            }
            index.insert(name.as_str(), i);
            self.param_names.push(name.clone());
            let def = match value.get_ref() {
                Value::Number(v) if v.is_finite() => ParamDef::Number(*v),
                Value::Number(v) => {
                    self.diags
                        .error(value.span(), format!("value `{v}` is not finite"));
                    ParamDef::Failed
                }
                Value::Expr(text) => match self.parse_expr(text, &value.span()) {
                    Some((e, base)) => ParamDef::Expr(e, base),
                    None => ParamDef::Failed,
                },
            };
            defs.push(def);
        }
        (defs, index)
    }

    /// What each expression reads, reporting unknown names (the definition then fails).
    #[allow(clippy::indexing_slicing)]
    fn parameter_dependencies(
        &mut self,
        entries: &[(SStr, SVal)],
        defs: &mut [ParamDef],
        index: &HashMap<&str, usize>,
    ) -> Dependencies {
        let known: Vec<&str> = self.param_names.iter().map(String::as_str).collect();
        let mut deps: Vec<Vec<(usize, Span)>> = vec![Vec::new(); defs.len()];
        for (i, def) in defs.iter_mut().enumerate() {
            let ParamDef::Expr(e, base) = def else {
                continue;
            };
            let span = entries[i].1.span();
            let mut ok = true;
            for (name, inner) in e.names() {
                let at = map_span(*base, &span, &inner);
                match index.get(name) {
                    Some(&d) => deps[i].push((d, at)),
                    None => {
                        self.diags.error_hint(
                            at,
                            format!("unknown parameter `{name}`"),
                            suggest::unknown_hint(name, "parameters", &known),
                        );
                        ok = false;
                    }
                }
            }
            if !ok {
                *def = ParamDef::Failed;
            }
        }
        deps
    }

    /// The values, by a depth-first search of the dependencies, iteratively: each cycle is
    /// reported where it closes, and each value computed after those it reads; `None` for a
    /// parameter in error or one that reads such a parameter.
    #[allow(clippy::indexing_slicing)]
    fn parameter_values(
        &mut self,
        entries: &[(SStr, SVal)],
        defs: &[ParamDef],
        deps: &Dependencies,
        index: &HashMap<&str, usize>,
    ) -> Vec<Option<f64>> {
        const NEW: u8 = 0;
        const ACTIVE: u8 = 1;
        const DONE: u8 = 2;
        let n = defs.len();
        let mut state = vec![NEW; n];
        let mut stack_pos = vec![usize::MAX; n];
        let mut failed: Vec<bool> = defs.iter().map(|d| matches!(d, ParamDef::Failed)).collect();
        let mut values: Vec<Option<f64>> = vec![None; n];
        for root in 0..n {
            if state[root] != NEW {
                continue;
            }
            let mut stack: Vec<(usize, usize)> = vec![(root, 0)];
            state[root] = ACTIVE;
            stack_pos[root] = 0;
            while let Some(top) = stack.last_mut() {
                let (node, next) = *top;
                if next < deps[node].len() {
                    top.1 += 1;
                    let (d, ref at) = deps[node][next];
                    match state[d] {
                        NEW => {
                            state[d] = ACTIVE;
                            stack_pos[d] = stack.len();
                            stack.push((d, 0));
                        }
                        ACTIVE => {
                            let cycle: Vec<usize> =
                                stack[stack_pos[d]..].iter().map(|(p, _)| *p).collect();
                            self.report_parameter_cycle(entries, &cycle, d, at);
                            for p in cycle {
                                failed[p] = true;
                            }
                        }
                        _ => {}
                    }
                } else {
                    stack.pop();
                    state[node] = DONE;
                    if failed[node] {
                        continue;
                    }
                    if deps[node].iter().any(|(d, _)| values[*d].is_none()) {
                        failed[node] = true;
                        continue;
                    }
                    values[node] = self.parameter_value(entries, node, &defs[node], index, &values);
                    failed[node] = values[node].is_none();
                }
            }
        }
        values
    }

    /// Reports the cycle of the parameters `cycle` (in the order of the search) that closes
    /// at parameter `d`, read at `at`; a long one is shortened in the middle.
    #[allow(clippy::indexing_slicing)]
    fn report_parameter_cycle(
        &mut self,
        entries: &[(SStr, SVal)],
        cycle: &[usize],
        d: usize,
        at: &Span,
    ) {
        let mut path: Vec<String> = cycle
            .iter()
            .map(|&p| format!("`{}`", entries[p].0.get_ref()))
            .collect();
        path.push(format!("`{}`", entries[d].0.get_ref()));
        if path.len() > 12 {
            let last = path.len() - 1;
            path.splice(10..last, ["...".to_string()]);
        }
        self.diags.error_hint(
            at.clone(),
            format!("parameters form a cycle: {}", path.join(" -> ")),
            "a parameter cannot depend on itself, directly or through others",
        );
    }

    /// The value of parameter `node` from its definition `def`, the parameters it reads
    /// already in `values`; an evaluation error is reported.
    #[allow(clippy::indexing_slicing)]
    fn parameter_value(
        &mut self,
        entries: &[(SStr, SVal)],
        node: usize,
        def: &ParamDef,
        index: &HashMap<&str, usize>,
        values: &[Option<f64>],
    ) -> Option<f64> {
        match def {
            ParamDef::Number(v) => Some(*v),
            ParamDef::Expr(e, base) => {
                let lookup = |name: &str| index.get(name).and_then(|&d| values[d]);
                match e.eval(&lookup) {
                    Ok(v) => Some(v),
                    Err(err) => {
                        let span = entries[node].1.span();
                        self.diags
                            .push(map_span(*base, &span, &err.span), err.message, err.hint);
                        None
                    }
                }
            }
            ParamDef::Failed => None,
        }
    }
}
