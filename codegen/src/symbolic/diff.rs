//! Symbolic differentiation over the graph.
//!
//! Forward-mode on the DAG: the derivative of every node reachable from `f` with respect
//! to one variable is computed once, in id order (children before parents), so shared
//! subexpressions are differentiated once and their derivatives are shared nodes too.

use super::graph::{Graph, Id, Node, Var};
use std::collections::HashMap;

/// Derivatives with respect to one variable, memoised across calls so that differentiating
/// many outputs (the rows of a Jacobian) shares work.
pub struct Differentiator {
    var: Var,
    memo: HashMap<Id, Id>,
}

impl Differentiator {
    /// A differentiator with respect to `var`.
    pub fn new(var: Var) -> Self {
        Self {
            var,
            memo: HashMap::new(),
        }
    }

    /// ∂f/∂var.
    pub fn derivative(&mut self, g: &mut Graph, f: Id) -> Id {
        if let Some(&d) = self.memo.get(&f) {
            return d;
        }
        // Iterative post-order so that deep graphs cannot overflow the stack.
        let mut stack = vec![(f, false)];
        while let Some((id, expanded)) = stack.pop() {
            if self.memo.contains_key(&id) {
                continue;
            }
            if !expanded {
                stack.push((id, true));
                for c in g.node(id).children() {
                    if !self.memo.contains_key(&c) {
                        stack.push((c, false));
                    }
                }
                continue;
            }
            let d = self.rule(g, id);
            self.memo.insert(id, d);
        }
        self.memo[&f]
    }

    /// The chain rule for one node whose children's derivatives are known.
    fn rule(&self, g: &mut Graph, id: Id) -> Id {
        let d = |c: Id| self.memo[&c];
        match g.node(id) {
            Node::Const(_) => g.zero(),
            Node::Var(v) => {
                if v == self.var {
                    g.one()
                } else {
                    g.zero()
                }
            }
            Node::Add(a, b) => g.add(d(a), d(b)),
            Node::Sub(a, b) => g.sub(d(a), d(b)),
            Node::Mul(a, b) => {
                let l = g.mul(d(a), b);
                let r = g.mul(a, d(b));
                g.add(l, r)
            }
            Node::Div(a, b) => {
                // (a/b)' = a'/b − a·b'/b²  =  (a' − (a/b)·b') / b
                let q = id;
                let t = g.mul(q, d(b));
                let n = g.sub(d(a), t);
                g.div(n, b)
            }
            Node::Neg(a) => g.neg(d(a)),
            Node::Sin(a) => {
                let c = g.cos(a);
                g.mul(c, d(a))
            }
            Node::Cos(a) => {
                let s = g.sin(a);
                let m = g.mul(s, d(a));
                g.neg(m)
            }
            Node::Sqrt(a) => {
                // (√a)' = a' / (2√a)
                let two = g.constant(2.0);
                let den = g.mul(two, id);
                g.div(d(a), den)
            }
            Node::Atan2(y, x) => {
                // atan2(y, x)' = (x·y' − y·x') / (x² + y²)
                let xy = g.mul(x, d(y));
                let yx = g.mul(y, d(x));
                let num = g.sub(xy, yx);
                let xx = g.mul(x, x);
                let yy = g.mul(y, y);
                let den = g.add(xx, yy);
                g.div(num, den)
            }
        }
    }
}

/// ∂f/∂var for a single expression.
pub fn derivative(g: &mut Graph, f: Id, var: Var) -> Id {
    Differentiator::new(var).derivative(g, f)
}

/// The directional derivative Σₖ ∂f/∂xₖ · ẋₖ: the time derivative of `f` along a motion in
/// which variable `vars[k]` moves with rate `rates[k]`.
pub fn time_derivative(g: &mut Graph, diffs: &mut [Differentiator], rates: &[Id], f: Id) -> Id {
    let mut acc = g.zero();
    for (dk, &rate) in diffs.iter_mut().zip(rates) {
        let partial = dk.derivative(g, f);
        let term = g.mul(partial, rate);
        acc = g.add(acc, term);
    }
    acc
}
