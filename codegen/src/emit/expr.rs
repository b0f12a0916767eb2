//! One kernel's body as Rust tokens: named inputs, a `let` for every node used more than
//! once (the CSE temporaries), each sin/cos pair computed by one `sin_cos`, and the
//! assignments of the outputs.

use crate::derive::{Kernel, Shape};
use crate::symbolic::{Graph, Id, Input, Node, Schedule};
use proc_macro2::{Ident, Literal, TokenStream};
use quote::{format_ident, quote};
use std::collections::HashMap;

/// Names of the scalar inputs, per input array.
pub struct InputNames {
    /// q, q̇, q̈, π element names (valid Rust identifiers).
    pub names: HashMap<Input, Vec<String>>,
}

impl InputNames {
    fn ident(&self, input: Input, index: usize) -> Ident {
        let name = self.names.get(&input).and_then(|n| n.get(index));
        format_ident!("{}", name.map_or("unnamed", String::as_str))
    }
}

/// The array argument name of an input.
pub fn argument_name(input: Input) -> &'static str {
    match input {
        Input::Q => "q",
        Input::Qd => "qd",
        Input::Qdd => "qdd",
        Input::Param => "params",
    }
}

/// Operator precedence for minimal parenthesisation.
fn precedence(node: &Node) -> u8 {
    match node {
        Node::Add(..) | Node::Sub(..) => 1,
        Node::Mul(..) | Node::Div(..) => 2,
        Node::Neg(_) => 3,
        Node::Const(bits) if f64::from_bits(*bits) < 0.0 => 3,
        _ => 4,
    }
}

fn literal(value: f64) -> TokenStream {
    let lit = Literal::f64_unsuffixed(value.abs());
    if value < 0.0 {
        quote!(-#lit)
    } else {
        quote!(#lit)
    }
}

struct Emitter<'a> {
    g: &'a Graph,
    names: &'a InputNames,
    /// Nodes bound to a `let`.
    bound: HashMap<Id, Ident>,
}

impl Emitter<'_> {
    /// The expression for `id` where it is used: its name if bound, else inlined.
    fn operand(&self, id: Id, parent_precedence: u8, right: bool) -> TokenStream {
        if let Some(name) = self.bound.get(&id) {
            return quote!(#name);
        }
        let node = self.g.node(id);
        let inner = self.inline(id);
        let p = precedence(&node);
        if p < parent_precedence || (right && p == parent_precedence && p < 3) {
            quote!((#inner))
        } else {
            inner
        }
    }

    /// The defining expression of `id`.
    fn inline(&self, id: Id) -> TokenStream {
        let node = self.g.node(id);
        let p = precedence(&node);
        match node {
            Node::Const(bits) => literal(f64::from_bits(bits)),
            Node::Var(v) => {
                let name = self.names.ident(v.input, v.index as usize);
                quote!(#name)
            }
            Node::Add(a, b) => {
                let (a, b) = (self.operand(a, p, false), self.operand(b, p, true));
                quote!(#a + #b)
            }
            Node::Sub(a, b) => {
                let (a, b) = (self.operand(a, p, false), self.operand(b, p, true));
                quote!(#a - #b)
            }
            Node::Mul(a, b) => {
                let (a, b) = (self.operand(a, p, false), self.operand(b, p, true));
                quote!(#a * #b)
            }
            Node::Div(a, b) => {
                let (a, b) = (self.operand(a, p, false), self.operand(b, p, true));
                quote!(#a / #b)
            }
            Node::Neg(a) => {
                let a = self.operand(a, 4, false);
                quote!(-#a)
            }
            Node::Sin(a) => {
                let a = self.operand(a, 0, false);
                quote!(::parakin_kernel::math::sin(#a))
            }
            Node::Cos(a) => {
                let a = self.operand(a, 0, false);
                quote!(::parakin_kernel::math::cos(#a))
            }
            Node::Sqrt(a) => {
                let a = self.operand(a, 0, false);
                quote!(::parakin_kernel::math::sqrt(#a))
            }
            Node::Atan2(a, b) => {
                let (a, b) = (self.operand(a, 0, false), self.operand(b, 0, false));
                quote!(::parakin_kernel::math::atan2(#a, #b))
            }
        }
    }
}

/// A readable name for sin/cos of a node: `sin_beta` for a coordinate, `sin_t12` otherwise.
fn trig_names(g: &Graph, names: &InputNames, arg: Id) -> (Ident, Ident) {
    let base = match g.node(arg) {
        Node::Var(v) => names
            .names
            .get(&v.input)
            .and_then(|n| n.get(usize::from(v.index)))
            .cloned()
            .unwrap_or_else(|| format!("t{}", arg.0)),
        _ => format!("t{}", arg.0),
    };
    (format_ident!("sin_{base}"), format_ident!("cos_{base}"))
}

/// The inputs (q, q̇, q̈, π) that `kernel` reads at all.
pub fn inputs_read(g: &Graph, kernel: &Kernel) -> std::collections::HashSet<Input> {
    Schedule::new(g, &kernel.exprs())
        .order
        .iter()
        .filter_map(|&id| match g.node(id) {
            Node::Var(v) => Some(v.input),
            _ => None,
        })
        .collect()
}

/// The statements of a kernel body (input bindings, temporaries, output writes).
pub fn kernel_body(g: &Graph, names: &InputNames, kernel: &Kernel) -> TokenStream {
    let outputs = kernel.exprs();
    let schedule = Schedule::new(g, &outputs);
    let mut statements = Vec::new();
    let mut emitter = Emitter {
        g,
        names,
        bound: HashMap::new(),
    };

    // Inputs: bind each scalar that the kernel reads to its name.
    for &id in &schedule.order {
        if let Node::Var(v) = g.node(id) {
            let name = names.ident(v.input, v.index as usize);
            let array = format_ident!("{}", argument_name(v.input));
            let index = Literal::usize_unsuffixed(v.index as usize);
            statements.push(quote!(let #name = #array[#index];));
        }
    }

    let scheduled: std::collections::HashSet<Id> = schedule.order.iter().copied().collect();
    for &id in &schedule.order {
        let node = g.node(id);
        if emitter.bound.contains_key(&id) {
            continue;
        }
        match node {
            Node::Const(_) | Node::Var(_) => continue,
            Node::Sin(a) | Node::Cos(a) => {
                let (sin_name, cos_name) = trig_names(g, names, a);
                let arg = emitter.operand(a, 0, false);
                let mut sin_id = None;
                let mut cos_id = None;
                for candidate in [Node::Sin(a), Node::Cos(a)] {
                    if let Some(other) = find_node(g, &scheduled, candidate) {
                        match candidate {
                            Node::Sin(_) => sin_id = Some(other),
                            _ => cos_id = Some(other),
                        }
                    }
                }
                match (sin_id, cos_id) {
                    (Some(s), Some(c)) => {
                        statements
                            .push(quote!(let (#sin_name, #cos_name) = ::parakin_kernel::math::sin_cos(#arg);));
                        emitter.bound.insert(s, sin_name);
                        emitter.bound.insert(c, cos_name);
                    }
                    (Some(s), None) => {
                        statements.push(quote!(let #sin_name = ::parakin_kernel::math::sin(#arg);));
                        emitter.bound.insert(s, sin_name);
                    }
                    (None, Some(c)) => {
                        statements.push(quote!(let #cos_name = ::parakin_kernel::math::cos(#arg);));
                        emitter.bound.insert(c, cos_name);
                    }
                    (None, None) => unreachable!("a scheduled sin/cos node is found"),
                }
            }
            _ => {
                if schedule.uses.get(id.index()).is_some_and(|&n| n >= 2) {
                    let name = format_ident!("t{}", id.0);
                    let value = emitter.inline(id);
                    statements.push(quote!(let #name = #value;));
                    emitter.bound.insert(id, name);
                }
            }
        }
    }

    for output in &kernel.outputs {
        let name = format_ident!("{}", output.name);
        match output.shape {
            Shape::Scalar => {
                if let Some(&e) = output.exprs.first() {
                    let value = emitter.operand(e, 0, false);
                    statements.push(quote!(#value));
                }
            }
            Shape::Vector(_) => {
                for (i, &e) in output.exprs.iter().enumerate() {
                    let value = emitter.operand(e, 0, false);
                    let i = Literal::usize_unsuffixed(i);
                    statements.push(quote!(#name[#i] = #value;));
                }
            }
            Shape::Matrix(_, cols) => {
                for (k, &e) in output.exprs.iter().enumerate() {
                    let value = emitter.operand(e, 0, false);
                    let (r, c) = (
                        Literal::usize_unsuffixed(k / cols),
                        Literal::usize_unsuffixed(k % cols),
                    );
                    statements.push(quote!(#name[#r][#c] = #value;));
                }
            }
        }
    }
    quote!(#(#statements)*)
}

fn find_node(g: &Graph, scheduled: &std::collections::HashSet<Id>, candidate: Node) -> Option<Id> {
    g.lookup(&candidate).filter(|id| scheduled.contains(id))
}

/// A literal for the spec's numbers in constants.
pub fn number(value: f64) -> TokenStream {
    literal(value)
}
