//! Common-subexpression elimination and operation counts.
//!
//! Hash-consing already merged equal subexpressions into single nodes; what remains is to
//! decide, for a set of outputs, which reachable nodes are computed and which of them are
//! worth a named temporary (those used more than once). The schedule lists the reachable
//! nodes in id order, which is a valid evaluation order.

use super::graph::{Graph, Id, Node};

/// The nodes a set of outputs needs, in evaluation order, with their use counts.
#[derive(Debug, Clone)]
pub struct Schedule {
    /// Reachable nodes in evaluation order (children first).
    pub order: Vec<Id>,
    /// `uses[id]`: how many reachable parents (plus outputs) refer to the node; 0 for nodes
    /// not reachable.
    pub uses: Vec<u32>,
}

/// Arithmetic cost of a schedule after CSE.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct OperationCount {
    /// Additions and subtractions.
    pub additions: usize,
    /// Multiplications.
    pub multiplications: usize,
    /// Divisions.
    pub divisions: usize,
    /// Negations.
    pub negations: usize,
    /// sin, cos, sqrt, atan2.
    pub functions: usize,
}

impl OperationCount {
    /// All arithmetic operations and function calls together.
    pub fn total(&self) -> usize {
        self.additions + self.multiplications + self.divisions + self.negations + self.functions
    }
}

impl std::fmt::Display for OperationCount {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} ops ({} add/sub, {} mul, {} div, {} neg, {} sin/cos/sqrt/atan2)",
            self.total(),
            self.additions,
            self.multiplications,
            self.divisions,
            self.negations,
            self.functions
        )
    }
}

impl Schedule {
    /// The schedule of everything `outputs` depends on, in node order — a valid evaluation
    /// order because every node's children come before it, which debug builds check first
    /// ([`Graph::check_invariants`]).
    pub fn new(g: &Graph, outputs: &[Id]) -> Self {
        debug_assert_eq!(
            g.check_invariants(),
            Ok(()),
            "the symbolic graph's invariants"
        );
        let mut reachable = vec![false; g.len()];
        let mut stack: Vec<Id> = outputs.to_vec();
        while let Some(id) = stack.pop() {
            if std::mem::replace(&mut reachable[id.index()], true) {
                continue;
            }
            stack.extend(g.node(id).children());
        }
        let mut uses = vec![0u32; g.len()];
        let mut order = Vec::new();
        for (i, &r) in reachable.iter().enumerate() {
            if r {
                let id = Id(i as u32);
                order.push(id);
                for c in g.node(id).children() {
                    uses[c.index()] += 1;
                }
            }
        }
        for o in outputs {
            uses[o.index()] += 1;
        }
        Self { order, uses }
    }

    /// The operation count of the scheduled nodes (each computed once).
    pub fn operation_count(&self, g: &Graph) -> OperationCount {
        let mut n = OperationCount::default();
        for &id in &self.order {
            match g.node(id) {
                Node::Const(_) | Node::Var(_) => {}
                Node::Add(..) | Node::Sub(..) => n.additions += 1,
                Node::Mul(..) => n.multiplications += 1,
                Node::Div(..) => n.divisions += 1,
                Node::Neg(_) => n.negations += 1,
                Node::Sin(_) | Node::Cos(_) | Node::Sqrt(_) | Node::Atan2(..) => n.functions += 1,
            }
        }
        n
    }
}
