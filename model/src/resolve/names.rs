//! The names of the items: one namespace per kind, each name declared once and looked up
//! with a suggestion when it is unknown; and the fixed choices (`kind`, `role`, ...).

use std::collections::HashMap;

use super::draft::{Named, Ref};
use super::resolver::Resolver;
use crate::diagnostic::Span;
use crate::expr;
use crate::raw::SStr;
use crate::suggest;

/// A namespace of declared names (`bodies`).
pub(super) struct Namespace {
    singular: &'static str,
    plural: &'static str,
    index: HashMap<String, (usize, Span)>,
    names: Vec<String>,
}

impl Namespace {
    pub(super) fn new(singular: &'static str, plural: &'static str) -> Self {
        Namespace {
            singular,
            plural,
            index: HashMap::new(),
            names: Vec::new(),
        }
    }

    fn get(&self, name: &str) -> Option<usize> {
        self.index.get(name).map(|(i, _)| *i)
    }
}

impl Resolver<'_, '_> {
    /// Declares `name` in `ns`; reports a duplicate or a name that is not an identifier.
    pub(super) fn declare(&mut self, ns: &mut Namespace, name: &SStr, index: usize) {
        let text = name.get_ref();
        let span = name.span();
        if !expr::is_identifier(text) {
            self.diags.error_hint(
                span.clone(),
                format!("{} name `{text}` is not an identifier", ns.singular),
                "names are ASCII letters, digits and `_`, not starting with a digit",
            );
        }
        if let Some((_, first)) = ns.index.get(text) {
            let line = self.source.line(first.start);
            self.diags.error_hint(
                span,
                format!("duplicate {} name `{text}`", ns.singular),
                format!("the first {} `{text}` is at line {line}", ns.singular),
            );
            return;
        }
        ns.index.insert(text.clone(), (index, span));
        ns.names.push(text.clone());
    }

    /// Looks a reference up in `ns`, reporting an unknown name.
    pub(super) fn lookup(&mut self, ns: &Namespace, name: &SStr) -> Option<Ref> {
        match ns.get(name.get_ref()) {
            Some(index) => Some(Ref {
                index,
                span: name.span(),
            }),
            None => {
                let known: Vec<&str> = ns.names.iter().map(String::as_str).collect();
                self.diags.error_hint(
                    name.span(),
                    format!("unknown {} `{}`", ns.singular, name.get_ref()),
                    suggest::unknown_hint(name.get_ref(), ns.plural, &known),
                );
                None
            }
        }
    }

    /// Checks a string against a fixed set of choices.
    pub(super) fn choice<T: Copy>(
        &mut self,
        what: &str,
        value: &SStr,
        choices: &[(&str, T)],
    ) -> Option<T> {
        if let Some((_, v)) = choices.iter().find(|(n, _)| n == value.get_ref()) {
            return Some(*v);
        }
        let names: Vec<String> = choices.iter().map(|(n, _)| format!("\"{n}\"")).collect();
        self.diags.error_hint(
            value.span(),
            format!("unknown {what} `{}`", value.get_ref()),
            format!("{what} is one of {}", names.join(", ")),
        );
        None
    }
}

/// A name as written, with its span.
pub(super) fn named(s: &SStr) -> Named {
    Named {
        name: s.get_ref().clone(),
        span: s.span(),
    }
}
