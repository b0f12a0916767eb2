//! The CasADi baseline of `parakin bench`: the kernel cycle's expression graph written out
//! for `tools/bench-casadi/cycle.py` (which rebuilds it as CasADi SX expressions, adds the
//! distribution with CasADi's own `solve`, generates C and compiles it), and the compiled
//! CasADi function loaded back ([`Baseline`], by `libloading`) and timed beside the
//! generated kernels, in the same round-robin.
//!
//! The set is the kernel cycle: L, J_r, J̇_r·q̇, M, c, G, τ_req, f_nr, f_r, K_c, K_sync.
//! The graph is the one the Rust kernels are emitted from (after the symbolic engine's
//! folding and CSE), with the energies T(q, q̇, π) and V(q, π) beside it; the
//! script builds two CasADi functions from it: `lagrange` derives J_r, J̇_r·q̇, M, c and G
//! from L, T and V with CasADi's own AD (the way a CasADi user writes a model), `graph`
//! takes every kernel node for node (so that comparison is of the evaluation only).

use crate::cli::CliError;
use parakin_codegen::derive::KernelSet;
use parakin_codegen::symbolic::{Input, Node, Schedule};
use parakin_generated::three_platform::{ACTUATORS, DOF};
use parakin_sim::cycle::{ReferenceCycle, ReferencePlanner, kernel_cycle};
use parakin_sim::trajectory::State;
use serde_json::{Value, json};
use std::path::{Path, PathBuf};

/// The outputs of the CasADi function, in order: (name, rows, columns).
pub(super) const OUTPUTS: [(&str, usize, usize); 11] = [
    ("L", ACTUATORS, 1),
    ("J_r", ACTUATORS, DOF),
    ("Jdot_qd", ACTUATORS, 1),
    ("M", DOF, DOF),
    ("c", DOF, 1),
    ("G", DOF, 1),
    ("tau_req", DOF, 1),
    ("f_nr", DOF, 1),
    ("f_r", ACTUATORS, 1),
    ("K_c", DOF, ACTUATORS - DOF),
    ("K_sync", ACTUATORS - DOF, DOF),
];

/// The kernel cycle's outputs at one state, row-major per output, in [`OUTPUTS`] order.
pub(super) fn reference_outputs(cycle: &ReferenceCycle) -> Vec<Vec<f64>> {
    vec![
        cycle.l.to_vec(),
        cycle.jr.as_flattened().to_vec(),
        cycle.jdot_qd.to_vec(),
        cycle.m.as_flattened().to_vec(),
        cycle.c.to_vec(),
        cycle.g.to_vec(),
        cycle.tau_req.to_vec(),
        cycle.f_nr.to_vec(),
        cycle.f_r.to_vec(),
        cycle.kc.as_flattened().to_vec(),
        cycle.ksync.as_flattened().to_vec(),
    ]
}

/// Writes the graph of `dynamics_cycle` and `actuator_jacobian_rate_times_qd`, the
/// partition, the weights, the benchmark states and the kernel cycle's values there (the
/// check of the rebuilt function) to `path` as JSON.
pub(super) fn export_graph(
    set: &KernelSet,
    planner: &ReferencePlanner,
    states: &[State<DOF>],
    path: &Path,
) -> Result<(), CliError> {
    let kernel = |name: &str| {
        set.kernel(name)
            .ok_or_else(|| CliError::Message(format!("the kernel set has no {name}")))
    };
    let cycle = kernel("dynamics_cycle")?;
    let rate = kernel("actuator_jacobian_rate_times_qd")?;
    let kinetic = kernel("kinetic_energy")?;
    let potential = kernel("potential_energy")?;
    let mut roots = cycle.exprs();
    roots.extend(rate.exprs());
    roots.extend(kinetic.exprs());
    roots.extend(potential.exprs());
    let schedule = Schedule::new(&set.graph, &roots);
    let input = |i: Input| match i {
        Input::Q => "q",
        Input::Qd => "qd",
        Input::Qdd => "qdd",
        Input::Param => "p",
    };
    let nodes: Vec<Value> = schedule
        .order
        .iter()
        .map(|&id| {
            let n = id.0;
            match set.graph.node(id) {
                Node::Const(bits) => json!([n, "const", f64::from_bits(bits)]),
                Node::Var(v) => json!([n, input(v.input), v.index]),
                Node::Add(a, b) => json!([n, "add", a.0, b.0]),
                Node::Sub(a, b) => json!([n, "sub", a.0, b.0]),
                Node::Mul(a, b) => json!([n, "mul", a.0, b.0]),
                Node::Div(a, b) => json!([n, "div", a.0, b.0]),
                Node::Neg(a) => json!([n, "neg", a.0]),
                Node::Sin(a) => json!([n, "sin", a.0]),
                Node::Cos(a) => json!([n, "cos", a.0]),
                Node::Sqrt(a) => json!([n, "sqrt", a.0]),
                Node::Atan2(a, b) => json!([n, "atan2", a.0, b.0]),
            }
        })
        .collect();
    let ids = |o: &parakin_codegen::derive::Output| -> Vec<u32> {
        o.exprs.iter().map(|id| id.0).collect()
    };
    let mut outputs = serde_json::Map::new();
    for o in cycle.outputs.iter().chain(&rate.outputs) {
        outputs.insert(o.name.clone(), json!(ids(o)));
    }
    // Both energies' outputs are called `energy`: named by kernel here.
    for (name, k) in [("kinetic_energy", kinetic), ("potential_energy", potential)] {
        let o = k
            .outputs
            .first()
            .ok_or_else(|| CliError::Message(format!("{name} has no output")))?;
        outputs.insert(name.into(), json!(ids(o)));
    }
    let mut expected = Vec::new();
    for s in states {
        let mut c = ReferenceCycle::zeros();
        kernel_cycle(planner, s, &mut c)
            .map_err(|e| CliError::Message(format!("kernel cycle: {e}")))?;
        expected.push(reference_outputs(&c));
    }
    let value = json!({
        "dof": DOF,
        "actuators": ACTUATORS,
        "nodes": nodes,
        "outputs": outputs,
        "parameters": planner.parameters.to_vec(),
        "position": planner.distributor.partition.position.to_vec(),
        "force": planner.distributor.partition.force.to_vec(),
        "we": planner.we.to_vec(),
        "wu": planner.wu.to_vec(),
        "output_order": OUTPUTS.iter().map(|(n, r, c)| json!([n, r, c])).collect::<Vec<_>>(),
        "states": states.iter().map(|s| json!({"q": s.q, "qd": s.qd, "qdd": s.qdd})).collect::<Vec<_>>(),
        "expected": expected,
    });
    let text = serde_json::to_string(&value).map_err(|e| CliError::Message(e.to_string()))?;
    std::fs::write(path, text)
        .map_err(|e| CliError::Message(format!("cannot write {}: {e}", path.display())))
}

/// `int cycle(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w,
/// int mem)` (casadi_int is `long long int`, CasADi's default).
type Eval =
    unsafe extern "C" fn(*const *const f64, *const *mut f64, *mut i64, *mut f64, i32) -> i32;

/// `int cycle_work(casadi_int* sz_arg, casadi_int* sz_res, casadi_int* sz_iw, casadi_int* sz_w)`.
type Work = unsafe extern "C" fn(*mut i64, *mut i64, *mut i64, *mut i64) -> i32;

/// CasADi's generated C function `cycle`, loaded from a shared library: its work arrays
/// are allocated once, so a call allocates nothing.
pub(super) struct CasadiCycle {
    eval: Eval,
    arg: Vec<*const f64>,
    res: Vec<*mut f64>,
    iw: Vec<i64>,
    w: Vec<f64>,
    inputs: [Vec<f64>; 4],
    outputs: Vec<Vec<f64>>,
    /// Kept open for as long as `eval` may be called; dropped last.
    _library: libloading::Library,
}

impl CasadiCycle {
    /// Loads `cycle` from the shared library at `path` (built by
    /// `tools/bench-casadi/cycle.py`) with the inertial parameters `parameters`.
    pub(super) fn load(path: &Path, parameters: &[f64]) -> Result<Self, CliError> {
        let failed = |what: &str| CliError::Message(format!("{}: {what}", path.display()));
        // SAFETY: loading runs the library's initialisers; the library is CasADi's generated
        // C, which has none beyond the C runtime's.
        let library = unsafe { libloading::Library::new(path) }.map_err(|e| {
            failed(&format!(
                "cannot load ({e}); build it with tools/bench-casadi/cycle.py"
            ))
        })?;
        // SAFETY: the symbols are CasADi's generated functions of these signatures
        // (`cycle.py` generates them so), and they are used only while `library` lives.
        let (eval, work) = unsafe {
            let eval = *library
                .get::<Eval>(b"cycle\0")
                .map_err(|e| failed(&format!("no symbol cycle: {e}")))?;
            let work = *library
                .get::<Work>(b"cycle_work\0")
                .map_err(|e| failed(&format!("no symbol cycle_work: {e}")))?;
            (eval, work)
        };
        let (mut sz_arg, mut sz_res, mut sz_iw, mut sz_w) = (0i64, 0i64, 0i64, 0i64);
        // SAFETY: four valid out-pointers.
        if unsafe { work(&mut sz_arg, &mut sz_res, &mut sz_iw, &mut sz_w) } != 0 {
            return Err(failed("cycle_work failed"));
        }
        let size = |v: i64| usize::try_from(v).map_err(|_| failed("negative work size"));
        let mut cycle = Self {
            eval,
            arg: vec![std::ptr::null(); size(sz_arg)?.max(4)],
            res: vec![std::ptr::null_mut(); size(sz_res)?.max(OUTPUTS.len())],
            iw: vec![0; size(sz_iw)?],
            w: vec![0.0; size(sz_w)?],
            inputs: [
                vec![0.0; DOF],
                vec![0.0; DOF],
                vec![0.0; DOF],
                parameters.to_vec(),
            ],
            outputs: OUTPUTS.iter().map(|(_, r, c)| vec![0.0; r * c]).collect(),
            _library: library,
        };
        for (a, input) in cycle.arg.iter_mut().zip(&cycle.inputs) {
            *a = input.as_ptr();
        }
        for (r, output) in cycle.res.iter_mut().zip(&mut cycle.outputs) {
            *r = output.as_mut_ptr();
        }
        Ok(cycle)
    }

    /// One evaluation at `state`; the outputs stay in the function's buffers. CasADi's
    /// return value: 0 on success.
    #[inline]
    pub(super) fn run(&mut self, state: &State<DOF>) -> i32 {
        let [q, qd, qdd, _] = &mut self.inputs;
        q.copy_from_slice(&state.q);
        qd.copy_from_slice(&state.qd);
        qdd.copy_from_slice(&state.qdd);
        // SAFETY: `arg` points at the four input buffers and `res` at the eleven output
        // buffers of the sizes the function was generated for (copying into them does not
        // move them); `iw` and `w` have the sizes `cycle_work` asked for.
        unsafe {
            (self.eval)(
                self.arg.as_ptr(),
                self.res.as_ptr(),
                self.iw.as_mut_ptr(),
                self.w.as_mut_ptr(),
                0,
            )
        }
    }

    /// The largest difference from `expected` (row-major, [`OUTPUTS`] order) relative to
    /// each output's largest entry; CasADi's dense outputs are column-major.
    pub(super) fn deviation(&self, expected: &[Vec<f64>]) -> f64 {
        let mut worst = 0.0f64;
        for (((_, rows, cols), got), want) in OUTPUTS.iter().zip(&self.outputs).zip(expected) {
            let scale = want.iter().fold(1.0f64, |m, v| m.max(v.abs()));
            for i in 0..*rows {
                for j in 0..*cols {
                    let (Some(g), Some(w)) = (got.get(j * rows + i), want.get(i * cols + j)) else {
                        return f64::INFINITY;
                    };
                    worst = worst.max((g - w).abs() / scale);
                }
            }
        }
        worst
    }
}

/// A CasADi baseline of the kernel cycle (J̇_r·q̇ included): the loaded function, where it
/// came from and how far its outputs are from the kernel cycle's.
pub(super) struct Baseline {
    /// The library's file stem (`lagrange`, `graph`).
    pub(super) name: String,
    /// The library.
    pub(super) path: PathBuf,
    /// The loaded function.
    pub(super) function: CasadiCycle,
    /// Its largest relative deviation from the kernel cycle at the benchmark states.
    pub(super) deviation: f64,
}

/// The CasADi function of `path`, checked against the kernel cycle at every benchmark
/// state (`cycles` at `states`): an error above 1e-9 relative.
pub(super) fn baseline(
    path: &Path,
    planner: &ReferencePlanner,
    states: &[State<DOF>],
    cycles: &[ReferenceCycle],
) -> Result<Baseline, CliError> {
    let mut function = CasadiCycle::load(path, &planner.parameters)?;
    let mut worst = 0.0f64;
    for (s, c) in states.iter().zip(cycles) {
        if function.run(s) != 0 {
            return Err(CliError::Message(format!(
                "{}: cycle failed",
                path.display()
            )));
        }
        worst = worst.max(function.deviation(&reference_outputs(c)));
    }
    if !(worst <= 1e-9) {
        return Err(CliError::Message(format!(
            "{}: CasADi's outputs differ from the kernel cycle's by {worst:e} (relative)",
            path.display()
        )));
    }
    let name = path.file_stem().map_or_else(
        || path.display().to_string(),
        |s| s.to_string_lossy().into_owned(),
    );
    Ok(Baseline {
        name,
        path: path.to_path_buf(),
        function,
        deviation: worst,
    })
}
