//! The interpreter: a schedule flattened into a tape of instructions over registers.
//!
//! This evaluates the same expressions the emitter compiles, at run time, for any spec:
//! `parakin eval --spec` uses it, the tests use it as a cross-check of the generated code,
//! and the benchmarks use it as the interpreted baseline.

use super::graph::{Graph, Id, Input, Node};
use super::schedule::Schedule;

#[derive(Debug, Clone, Copy)]
enum Op {
    Const(f64),
    Var(Input, usize),
    Add(usize, usize),
    Sub(usize, usize),
    Mul(usize, usize),
    Div(usize, usize),
    Neg(usize),
    Sin(usize),
    Cos(usize),
    Sqrt(usize),
    Atan2(usize, usize),
}

/// A compiled list of instructions computing a fixed set of outputs.
#[derive(Debug, Clone)]
pub struct Tape {
    ops: Vec<Op>,
    outputs: Vec<usize>,
}

/// The input arrays of one evaluation. Arrays a tape does not read may be empty.
#[derive(Debug, Clone, Copy, Default)]
pub struct Inputs<'a> {
    /// q
    pub q: &'a [f64],
    /// q̇
    pub qd: &'a [f64],
    /// q̈
    pub qdd: &'a [f64],
    /// π
    pub params: &'a [f64],
}

impl Inputs<'_> {
    fn get(&self, input: Input, index: usize) -> f64 {
        let array = match input {
            Input::Q => self.q,
            Input::Qd => self.qd,
            Input::Qdd => self.qdd,
            Input::Param => self.params,
        };
        array.get(index).copied().unwrap_or(f64::NAN)
    }
}

impl Tape {
    /// Compiles the expressions `outputs` of `g`.
    pub fn new(g: &Graph, outputs: &[Id]) -> Self {
        let schedule = Schedule::new(g, outputs);
        let mut register = vec![usize::MAX; g.len()];
        let mut ops = Vec::with_capacity(schedule.order.len());
        for (slot, &id) in schedule.order.iter().enumerate() {
            register[id.index()] = slot;
            let r = |c: Id| register[c.index()];
            ops.push(match g.node(id) {
                Node::Const(bits) => Op::Const(f64::from_bits(bits)),
                Node::Var(v) => Op::Var(v.input, v.index as usize),
                Node::Add(a, b) => Op::Add(r(a), r(b)),
                Node::Sub(a, b) => Op::Sub(r(a), r(b)),
                Node::Mul(a, b) => Op::Mul(r(a), r(b)),
                Node::Div(a, b) => Op::Div(r(a), r(b)),
                Node::Neg(a) => Op::Neg(r(a)),
                Node::Sin(a) => Op::Sin(r(a)),
                Node::Cos(a) => Op::Cos(r(a)),
                Node::Sqrt(a) => Op::Sqrt(r(a)),
                Node::Atan2(a, b) => Op::Atan2(r(a), r(b)),
            });
        }
        let outputs = outputs.iter().map(|o| register[o.index()]).collect();
        Self { ops, outputs }
    }

    /// Number of outputs.
    pub fn output_len(&self) -> usize {
        self.outputs.len()
    }

    /// Number of registers a evaluation needs.
    pub fn register_len(&self) -> usize {
        self.ops.len()
    }

    /// Evaluates into `out` (length [`Tape::output_len`]) using `registers` (length
    /// [`Tape::register_len`]) as scratch. A missing input reads as NaN.
    pub fn eval_with(&self, inputs: &Inputs<'_>, registers: &mut [f64], out: &mut [f64]) {
        for (i, op) in self.ops.iter().enumerate() {
            registers[i] = match *op {
                Op::Const(c) => c,
                Op::Var(input, index) => inputs.get(input, index),
                Op::Add(a, b) => registers[a] + registers[b],
                Op::Sub(a, b) => registers[a] - registers[b],
                Op::Mul(a, b) => registers[a] * registers[b],
                Op::Div(a, b) => registers[a] / registers[b],
                Op::Neg(a) => -registers[a],
                Op::Sin(a) => registers[a].sin(),
                Op::Cos(a) => registers[a].cos(),
                Op::Sqrt(a) => registers[a].sqrt(),
                Op::Atan2(a, b) => registers[a].atan2(registers[b]),
            };
        }
        for (o, &r) in out.iter_mut().zip(&self.outputs) {
            *o = registers[r];
        }
    }

    /// Evaluates and returns the outputs (allocates; use [`Tape::eval_with`] in loops).
    pub fn eval(&self, inputs: &Inputs<'_>) -> Vec<f64> {
        let mut registers = vec![0.0; self.ops.len()];
        let mut out = vec![0.0; self.outputs.len()];
        self.eval_with(inputs, &mut registers, &mut out);
        out
    }
}
