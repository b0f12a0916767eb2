//! The hash-consed expression graph.
//!
//! Every expression is a node in one vector; a node's children always have smaller ids than
//! the node itself (children before parents), so the id order is a topological order. Nodes
//! are interned through a memo map: building the same expression twice returns the same
//! [`Id`], which makes common-subexpression elimination structural — a shared subexpression
//! *is* a shared node. The constructors fold constants and apply the trivial identities
//! (x·0, x·1, x+0, −(−x), x−x, …) so that zeros of the spec's structure (constant axes,
//! points in a plane) disappear before anything is emitted.

use std::collections::HashMap;

/// Handle of a node in a [`Graph`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Id(pub u32);

impl Id {
    /// The index of the node in [`Graph::nodes`].
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// The arrays a kernel reads its inputs from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Input {
    /// Generalised coordinates q.
    Q,
    /// Generalised velocities q̇.
    Qd,
    /// Generalised accelerations q̈.
    Qdd,
    /// Inertial parameters π (linear in the dynamics).
    Param,
}

/// A scalar input: element `index` of array `input`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Var {
    /// Which input array.
    pub input: Input,
    /// Index in that array.
    pub index: u16,
}

/// One node of the graph. Binary commutative nodes keep their children sorted by id.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Node {
    /// A constant, stored as its bit pattern so that nodes can be hashed (−0.0 is
    /// normalised to 0.0 on construction).
    Const(u64),
    /// An input scalar.
    Var(Var),
    /// a + b
    Add(Id, Id),
    /// a − b
    Sub(Id, Id),
    /// a · b
    Mul(Id, Id),
    /// a / b
    Div(Id, Id),
    /// −a
    Neg(Id),
    /// sin a
    Sin(Id),
    /// cos a
    Cos(Id),
    /// √a
    Sqrt(Id),
    /// atan2(a, b) = the angle of the point (b, a)
    Atan2(Id, Id),
}

impl Node {
    /// The children of the node, in order.
    pub fn children(&self) -> impl Iterator<Item = Id> {
        let (a, b) = match *self {
            Node::Const(_) | Node::Var(_) => (None, None),
            Node::Add(a, b)
            | Node::Sub(a, b)
            | Node::Mul(a, b)
            | Node::Div(a, b)
            | Node::Atan2(a, b) => (Some(a), Some(b)),
            Node::Neg(a) | Node::Sin(a) | Node::Cos(a) | Node::Sqrt(a) => (Some(a), None),
        };
        a.into_iter().chain(b)
    }

    /// The constant value, if the node is a constant.
    pub fn constant(&self) -> Option<f64> {
        match *self {
            Node::Const(bits) => Some(f64::from_bits(bits)),
            _ => None,
        }
    }
}

/// The expression graph.
#[derive(Debug, Clone, Default)]
pub struct Graph {
    nodes: Vec<Node>,
    memo: HashMap<Node, Id>,
}

impl Graph {
    /// An empty graph.
    pub fn new() -> Self {
        Self::default()
    }

    /// All nodes; `nodes()[id.index()]` is the node of `id`.
    pub fn nodes(&self) -> &[Node] {
        &self.nodes
    }

    /// The node behind an id.
    pub fn node(&self, id: Id) -> Node {
        self.nodes[id.index()]
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Whether the graph has no nodes.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// The constant value of `id`, if it is a constant.
    pub fn constant_value(&self, id: Id) -> Option<f64> {
        self.node(id).constant()
    }

    /// The id of a node if the graph holds it.
    pub fn lookup(&self, node: &Node) -> Option<Id> {
        self.memo.get(node).copied()
    }

    fn intern(&mut self, node: Node) -> Id {
        if let Some(&id) = self.memo.get(&node) {
            return id;
        }
        let id = Id(u32::try_from(self.nodes.len()).expect("expression graph exceeds 2^32 nodes"));
        self.nodes.push(node);
        self.memo.insert(node, id);
        id
    }

    /// A constant. Non-finite constants are kept (they signal a bad spec upstream and are
    /// caught by validation of the generated values), −0.0 becomes 0.0.
    pub fn constant(&mut self, value: f64) -> Id {
        let value = if value == 0.0 { 0.0 } else { value };
        self.intern(Node::Const(value.to_bits()))
    }

    /// The constant 0.
    pub fn zero(&mut self) -> Id {
        self.constant(0.0)
    }

    /// The constant 1.
    pub fn one(&mut self) -> Id {
        self.constant(1.0)
    }

    /// An input scalar.
    pub fn var(&mut self, input: Input, index: usize) -> Id {
        let index = u16::try_from(index).expect("input index exceeds u16");
        self.intern(Node::Var(Var { input, index }))
    }

    /// a + b, folded.
    pub fn add(&mut self, a: Id, b: Id) -> Id {
        match (self.constant_value(a), self.constant_value(b)) {
            (Some(x), Some(y)) => return self.constant(x + y),
            (Some(x), None) if x == 0.0 => return b,
            (None, Some(y)) if y == 0.0 => return a,
            _ => {}
        }
        // a + (−c) = a − c for a negative constant, so that no literal is added negated.
        if let Some(y) = self.constant_value(b)
            && y < 0.0
        {
            let c = self.constant(-y);
            return self.sub(a, c);
        }
        if let Some(x) = self.constant_value(a)
            && x < 0.0
        {
            let c = self.constant(-x);
            return self.sub(b, c);
        }
        // a + (−b) = a − b, (−a) + b = b − a
        if let Node::Neg(nb) = self.node(b) {
            return self.sub(a, nb);
        }
        if let Node::Neg(na) = self.node(a) {
            return self.sub(b, na);
        }
        let (a, b) = if a <= b { (a, b) } else { (b, a) };
        self.intern(Node::Add(a, b))
    }

    /// a − b, folded.
    pub fn sub(&mut self, a: Id, b: Id) -> Id {
        if a == b {
            return self.zero();
        }
        match (self.constant_value(a), self.constant_value(b)) {
            (Some(x), Some(y)) => return self.constant(x - y),
            (None, Some(y)) if y == 0.0 => return a,
            (Some(x), None) if x == 0.0 => return self.neg(b),
            _ => {}
        }
        // a − (−c) = a + c for a negative constant.
        if let Some(y) = self.constant_value(b)
            && y < 0.0
        {
            let c = self.constant(-y);
            return self.add(a, c);
        }
        // a − (−b) = a + b
        if let Node::Neg(nb) = self.node(b) {
            return self.add(a, nb);
        }
        // (−a) − b = −(a + b)
        if let Node::Neg(na) = self.node(a) {
            let s = self.add(na, b);
            return self.neg(s);
        }
        self.intern(Node::Sub(a, b))
    }

    /// a · b, folded; signs are pulled out so that −x·y and x·(−y) share a node.
    pub fn mul(&mut self, a: Id, b: Id) -> Id {
        match (self.constant_value(a), self.constant_value(b)) {
            (Some(x), Some(y)) => return self.constant(x * y),
            (Some(x), _) | (_, Some(x)) if x == 0.0 => return self.zero(),
            (Some(x), None) if x == 1.0 => return b,
            (None, Some(y)) if y == 1.0 => return a,
            (Some(x), None) if x == -1.0 => return self.neg(b),
            (None, Some(y)) if y == -1.0 => return self.neg(a),
            _ => {}
        }
        match (self.node(a), self.node(b)) {
            (Node::Neg(x), Node::Neg(y)) => return self.mul(x, y),
            (Node::Neg(x), _) => {
                let m = self.mul(x, b);
                return self.neg(m);
            }
            (_, Node::Neg(y)) => {
                let m = self.mul(a, y);
                return self.neg(m);
            }
            _ => {}
        }
        // Negative constants become a negation of the positive constant, so that c·x and
        // −c·x share the product.
        if let Some(x) = self.constant_value(a)
            && x < 0.0
        {
            let c = self.constant(-x);
            let m = self.mul(c, b);
            return self.neg(m);
        }
        if let Some(y) = self.constant_value(b)
            && y < 0.0
        {
            let c = self.constant(-y);
            let m = self.mul(a, c);
            return self.neg(m);
        }
        let (a, b) = if a <= b { (a, b) } else { (b, a) };
        self.intern(Node::Mul(a, b))
    }

    /// a / b, folded. Division by the constant zero is left in the graph (it evaluates to a
    /// non-finite value, which the callers' checks report).
    pub fn div(&mut self, a: Id, b: Id) -> Id {
        match (self.constant_value(a), self.constant_value(b)) {
            (Some(x), Some(y)) if y != 0.0 => return self.constant(x / y),
            (Some(x), _) if x == 0.0 => return self.zero(),
            (None, Some(y)) if y == 1.0 => return a,
            (None, Some(y)) if y == -1.0 => return self.neg(a),
            (None, Some(y)) if y != 0.0 => {
                let r = self.constant(1.0 / y);
                return self.mul(a, r);
            }
            _ => {}
        }
        if a == b {
            return self.one();
        }
        if let Node::Neg(x) = self.node(a) {
            let d = self.div(x, b);
            return self.neg(d);
        }
        self.intern(Node::Div(a, b))
    }

    /// −a, folded.
    pub fn neg(&mut self, a: Id) -> Id {
        if let Some(x) = self.constant_value(a) {
            return self.constant(-x);
        }
        match self.node(a) {
            Node::Neg(x) => x,
            Node::Sub(x, y) => self.sub(y, x),
            _ => self.intern(Node::Neg(a)),
        }
    }

    /// sin a, folded.
    pub fn sin(&mut self, a: Id) -> Id {
        if let Some(x) = self.constant_value(a) {
            return self.constant(x.sin());
        }
        if let Node::Neg(x) = self.node(a) {
            let s = self.sin(x);
            return self.neg(s);
        }
        self.intern(Node::Sin(a))
    }

    /// cos a, folded.
    pub fn cos(&mut self, a: Id) -> Id {
        if let Some(x) = self.constant_value(a) {
            return self.constant(x.cos());
        }
        if let Node::Neg(x) = self.node(a) {
            return self.cos(x);
        }
        self.intern(Node::Cos(a))
    }

    /// √a, folded for non-negative constants.
    pub fn sqrt(&mut self, a: Id) -> Id {
        if let Some(x) = self.constant_value(a)
            && x >= 0.0
        {
            return self.constant(x.sqrt());
        }
        self.intern(Node::Sqrt(a))
    }

    /// atan2(a, b), folded for constants.
    pub fn atan2(&mut self, a: Id, b: Id) -> Id {
        if let (Some(x), Some(y)) = (self.constant_value(a), self.constant_value(b)) {
            return self.constant(x.atan2(y));
        }
        self.intern(Node::Atan2(a, b))
    }

    /// The sum of a list (0 for an empty list).
    pub fn sum(&mut self, terms: impl IntoIterator<Item = Id>) -> Id {
        let mut acc = self.zero();
        for t in terms {
            acc = self.add(acc, t);
        }
        acc
    }

    /// The dot product Σ aᵢ·bᵢ.
    pub fn dot(&mut self, a: &[Id], b: &[Id]) -> Id {
        assert_eq!(a.len(), b.len(), "dot product of vectors of unequal length");
        let mut acc = self.zero();
        for (&x, &y) in a.iter().zip(b) {
            let p = self.mul(x, y);
            acc = self.add(acc, p);
        }
        acc
    }

    /// a·x + b with a constant coefficient `a`, folded.
    pub fn scale(&mut self, coefficient: f64, x: Id) -> Id {
        let c = self.constant(coefficient);
        self.mul(c, x)
    }

    /// Checks the graph's invariants: children before parents, commutative children
    /// sorted, the memo map consistent with the node vector. Debug builds run it before
    /// every schedule ([`super::schedule::Schedule::new`]); the tests run it too.
    pub fn check_invariants(&self) -> Result<(), String> {
        if self.memo.len() != self.nodes.len() {
            return Err(format!(
                "memo holds {} entries for {} nodes",
                self.memo.len(),
                self.nodes.len()
            ));
        }
        for (i, node) in self.nodes.iter().enumerate() {
            for child in node.children() {
                if child.index() >= i {
                    return Err(format!("node {i} has child {} not before it", child.0));
                }
            }
            if let Node::Add(a, b) | Node::Mul(a, b) = node
                && a > b
            {
                return Err(format!("commutative node {i} has unsorted children"));
            }
            if self.memo.get(node) != Some(&Id(i as u32)) {
                return Err(format!("node {i} is not interned under its own id"));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small graph holding the invariants: x, y, x·y, sin(x·y).
    fn small() -> Graph {
        let mut g = Graph::new();
        let x = g.var(Input::Q, 0);
        let y = g.var(Input::Q, 1);
        let p = g.mul(x, y);
        g.sin(p);
        g
    }

    #[test]
    fn a_well_formed_graph_passes() {
        assert_eq!(small().check_invariants(), Ok(()));
    }

    #[test]
    fn a_child_after_its_parent_is_found() {
        let mut g = small();
        let last = Id(g.nodes.len() as u32 - 1);
        g.nodes[0] = Node::Neg(last);
        g.memo = g
            .nodes
            .iter()
            .enumerate()
            .map(|(i, n)| (*n, Id(i as u32)))
            .collect();
        let err = g.check_invariants().unwrap_err();
        assert!(err.contains("node 0 has child"), "{err}");
    }

    #[test]
    fn unsorted_commutative_children_are_found() {
        let mut g = small();
        let Node::Mul(a, b) = g.nodes[2] else {
            panic!("node 2 is x·y");
        };
        g.memo.remove(&g.nodes[2]);
        g.nodes[2] = Node::Mul(b, a);
        g.memo.insert(g.nodes[2], Id(2));
        let err = g.check_invariants().unwrap_err();
        assert!(err.contains("commutative node 2"), "{err}");
    }

    #[test]
    fn a_memo_out_of_step_with_the_nodes_is_found() {
        let mut g = small();
        g.memo.remove(&g.nodes[1]);
        let err = g.check_invariants().unwrap_err();
        assert!(err.contains("memo holds 3 entries for 4 nodes"), "{err}");
        let mut g = small();
        let (x, y) = (g.nodes[0], g.nodes[1]);
        g.memo.insert(x, Id(1));
        g.memo.insert(y, Id(0));
        let err = g.check_invariants().unwrap_err();
        assert!(
            err.contains("node 0 is not interned under its own id"),
            "{err}"
        );
    }
}
