//! The symbolic engine on small exact cases: folding, identities, hash-consing,
//! differentiation, scheduling and the interpreter.

use parakin_codegen::symbolic::{
    Differentiator, Graph, Input, Inputs, Node, Schedule, Tape, Var, derivative, time_derivative,
};

fn q(i: u16) -> Var {
    Var {
        input: Input::Q,
        index: i,
    }
}

#[test]
fn constants_fold() {
    let mut g = Graph::new();
    let a = g.constant(2.0);
    let b = g.constant(3.0);
    let s = g.add(a, b);
    let p = g.mul(s, b);
    let d = g.div(p, a);
    assert_eq!(g.constant_value(d), Some(7.5));
    let nine = g.constant(9.0);
    let sq = g.sqrt(nine);
    assert_eq!(g.constant_value(sq), Some(3.0));
}

/// The kernel graph of every built-in spec and of the oracle's general mechanism holds its
/// invariants, checked here in any build profile (not only where `debug_assertions` are on).
#[test]
fn every_spec_kernel_graph_holds_the_invariants() {
    let codegen = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut specs: Vec<_> = std::fs::read_dir(codegen.join("../model/specs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    specs.sort();
    specs.push(codegen.join("tests/oracle/general.toml"));
    assert!(specs.len() >= 8, "{specs:?}");
    for spec in &specs {
        let m = parakin_model::load(spec).unwrap();
        let set = parakin_codegen::derive::kernel_set(&m);
        assert!(set.graph.len() > 100, "{}", spec.display());
        assert_eq!(set.graph.check_invariants(), Ok(()), "{}", spec.display());
    }
}

#[test]
fn trivial_identities_vanish() {
    let mut g = Graph::new();
    let x = g.var(Input::Q, 0);
    let zero = g.zero();
    let one = g.one();
    assert_eq!(g.mul(x, zero), zero, "x·0 = 0");
    assert_eq!(g.mul(x, one), x, "x·1 = x");
    assert_eq!(g.add(x, zero), x, "x+0 = x");
    let nx = g.neg(x);
    assert_eq!(g.neg(nx), x, "−(−x) = x");
    assert_eq!(g.sub(x, x), zero, "x−x = 0");
    assert_eq!(g.div(x, one), x, "x/1 = x");
    assert_eq!(g.div(x, x), one, "x/x = 1");
    let minus_one = g.constant(-1.0);
    assert_eq!(g.mul(minus_one, x), nx, "(−1)·x = −x");
    g.check_invariants().unwrap();
}

#[test]
fn equal_expressions_are_one_node() {
    let mut g = Graph::new();
    let x = g.var(Input::Q, 0);
    let y = g.var(Input::Q, 1);
    let a = g.mul(x, y);
    let b = g.mul(y, x);
    assert_eq!(a, b, "commutative products share a node");
    let s1 = g.sin(x);
    let s2 = g.sin(x);
    assert_eq!(s1, s2);
    let n = g.len();
    let _ = g.add(a, s1);
    let _ = g.add(s1, b);
    assert_eq!(g.len(), n + 1, "a + sin x built twice adds one node");
    g.check_invariants().unwrap();
}

#[test]
fn signs_are_pulled_out_of_products() {
    let mut g = Graph::new();
    let x = g.var(Input::Q, 0);
    let y = g.var(Input::Q, 1);
    let nx = g.neg(x);
    let ny = g.neg(y);
    let xy = g.mul(x, y);
    assert_eq!(g.mul(nx, ny), xy);
    let m = g.mul(nx, y);
    assert_eq!(g.node(m), Node::Neg(xy));
}

#[test]
fn derivatives_of_elementary_functions() {
    let mut g = Graph::new();
    let x = g.var(Input::Q, 0);
    let y = g.var(Input::Q, 1);
    // f = sin(x)·y + sqrt(x) + atan2(y, x) + x/y
    let s = g.sin(x);
    let sy = g.mul(s, y);
    let r = g.sqrt(x);
    let a = g.atan2(y, x);
    let d = g.div(x, y);
    let f = g.sum([sy, r, a, d]);
    let dfdx = derivative(&mut g, f, q(0));
    let dfdy = derivative(&mut g, f, q(1));
    let tape = Tape::new(&g, &[dfdx, dfdy]);
    let (xv, yv): (f64, f64) = (0.7, 1.3);
    let out = tape.eval(&Inputs {
        q: &[xv, yv],
        ..Inputs::default()
    });
    let r2 = xv * xv + yv * yv;
    let expect_x = xv.cos() * yv + 0.5 / xv.sqrt() - yv / r2 + 1.0 / yv;
    let expect_y = xv.sin() + xv / r2 - xv / (yv * yv);
    assert!(
        (out[0] - expect_x).abs() < 1e-14,
        "{} vs {}",
        out[0],
        expect_x
    );
    assert!(
        (out[1] - expect_y).abs() < 1e-14,
        "{} vs {}",
        out[1],
        expect_y
    );
}

#[test]
fn derivative_of_a_constant_and_of_another_variable_is_zero() {
    let mut g = Graph::new();
    let x = g.var(Input::Q, 0);
    let c = g.constant(4.0);
    let cx = g.mul(c, x);
    assert_eq!(derivative(&mut g, c, q(0)), g.zero());
    assert_eq!(derivative(&mut g, cx, q(1)), g.zero());
    assert_eq!(derivative(&mut g, cx, q(0)), c);
}

#[test]
fn derivative_of_x_squared_is_exact() {
    let mut g = Graph::new();
    let x = g.var(Input::Q, 0);
    let xx = g.mul(x, x);
    let d = derivative(&mut g, xx, q(0));
    // 1·x + x·1 folds to x + x
    assert_eq!(g.node(d), Node::Add(x, x));
}

#[test]
fn time_derivative_is_the_chain_rule() {
    let mut g = Graph::new();
    let x = g.var(Input::Q, 0);
    let xd = g.var(Input::Qd, 0);
    let c = g.cos(x);
    let mut diffs = vec![Differentiator::new(q(0))];
    let dc = time_derivative(&mut g, &mut diffs, &[xd], c);
    let tape = Tape::new(&g, &[dc]);
    let out = tape.eval(&Inputs {
        q: &[0.4],
        qd: &[2.0],
        ..Inputs::default()
    });
    assert!((out[0] + 0.4f64.sin() * 2.0).abs() < 1e-15);
}

#[test]
fn schedule_counts_each_shared_node_once() {
    let mut g = Graph::new();
    let x = g.var(Input::Q, 0);
    let y = g.var(Input::Q, 1);
    let s = g.add(x, y); // shared
    let a = g.mul(s, s);
    let b = g.sin(s);
    let schedule = Schedule::new(&g, &[a, b]);
    let count = schedule.operation_count(&g);
    assert_eq!(count.additions, 1);
    assert_eq!(count.multiplications, 1);
    assert_eq!(count.functions, 1);
    assert_eq!(count.total(), 3);
    assert_eq!(schedule.uses[s.index()], 3);
}

#[test]
fn deep_graphs_differentiate_without_recursion() {
    let mut g = Graph::new();
    let x = g.var(Input::Q, 0);
    let mut acc = x;
    for i in 0..100_000 {
        let c = g.constant(1.0 + i as f64 * 1e-9);
        let t = g.mul(acc, c);
        acc = g.add(t, x);
    }
    let d = derivative(&mut g, acc, q(0));
    let tape = Tape::new(&g, &[d]);
    let v = tape.eval(&Inputs {
        q: &[1.0],
        ..Inputs::default()
    })[0];
    assert!(v.is_finite() && v > 100_000.0);
}

#[test]
fn cross_and_transposed_products_are_exact_and_fold_constant_zeros() {
    use parakin_codegen::symbolic::linalg::{mat3_transpose_vec, mat3_vec, vec3_const, vec3_cross};
    let mut g = Graph::new();
    let a: [_; 3] = std::array::from_fn(|i| g.var(Input::Q, i));
    let b: [_; 3] = std::array::from_fn(|i| g.var(Input::Q, 3 + i));
    let c = vec3_cross(&mut g, a, b);
    // A constant vector with a zero: (a × (2, 0, 0)) has no products with the zero.
    let e = vec3_const(&mut g, [2.0, 0.0, 0.0]);
    let ce = vec3_cross(&mut g, a, e);
    assert_eq!(g.constant_value(ce[0]), Some(0.0));
    let count = Schedule::new(&g, &ce).operation_count(&g);
    assert_eq!(
        count.multiplications, 2,
        "a × (2, 0, 0) = (0, 2·a_z, −2·a_y)"
    );
    // Rᵀ·v against R·v of the transposed matrix.
    let r: [[_; 3]; 3] =
        std::array::from_fn(|i| std::array::from_fn(|j| g.var(Input::Qd, 3 * i + j)));
    let rt: [[_; 3]; 3] = std::array::from_fn(|i| std::array::from_fn(|j| r[j][i]));
    let t1 = mat3_transpose_vec(&mut g, &r, a);
    let t2 = mat3_vec(&mut g, &rt, a);
    assert_eq!(t1, t2, "the same expressions, hence the same nodes");
    let mut outputs = c.to_vec();
    outputs.extend(t1);
    let tape = Tape::new(&g, &outputs);
    let qv = [1.5, -2.0, 0.25, 0.5, 3.0, -1.0];
    let qd: Vec<f64> = (0..9).map(|i| i as f64 - 4.0).collect();
    let out = tape.eval(&Inputs {
        q: &qv,
        qd: &qd,
        ..Inputs::default()
    });
    let (x, y) = (&qv[..3], &qv[3..]);
    let cross = [
        x[1] * y[2] - x[2] * y[1],
        x[2] * y[0] - x[0] * y[2],
        x[0] * y[1] - x[1] * y[0],
    ];
    assert_eq!(&out[..3], &cross);
    for i in 0..3 {
        let expected: f64 = (0..3).map(|j| qd[3 * j + i] * x[j]).sum();
        assert_eq!(out[3 + i], expected);
    }
}
