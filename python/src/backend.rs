//! The kernels of one mechanism behind one interface for the bindings: compiled (the
//! generated crate's, allocation-free, for a spec matched by the hash of its text) or
//! interpreted (any spec, through `parakin_sim::evaluator::Interpreted`).
//!
//! Every method works on a chunk of states laid out row-major (`q` is K×N) and writes
//! row-major outputs; [`crate::batch`] splits a batch into chunks over the cores.

use parakin::cli::CliError;
use parakin::cli::eval::evaluation;
use parakin::cli::fk::{EvaluatorKinematics, solve};
use parakin_kernel::{Mechanism, MechanismVisitor};
use parakin_runtime::distribution::{self, DistributionError};
use parakin_runtime::forward_kinematics::{FkOptions, ForwardKinematics};
use parakin_runtime::{KernelCycle, Planner, State, kernel_cycle};
use parakin_sim::evaluator::{Evaluator, Interpreted};
use serde_json::{Value, json};

/// The outputs of `evaluate` beside the state, in this order.
pub const EVALUATE_KEYS: [&str; 10] = [
    "actuators",
    "J_r",
    "M",
    "c",
    "G",
    "tau_req",
    "f_nr",
    "f_r",
    "Kc",
    "Ksync",
];

/// The sizes of one mechanism: N coordinates, A actuators, R = A − N redundant ones.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Dims {
    /// N.
    pub dof: usize,
    /// A.
    pub actuators: usize,
    /// R.
    pub redundant: usize,
}

impl Dims {
    /// The shape of one state's value of each of [`EVALUATE_KEYS`].
    pub fn evaluate_shapes(&self) -> [Vec<usize>; 10] {
        let (n, a, r) = (self.dof, self.actuators, self.redundant);
        [
            vec![a],
            vec![a, n],
            vec![n, n],
            vec![n],
            vec![n],
            vec![n],
            vec![n],
            vec![a],
            vec![n, r],
            vec![r, n],
        ]
    }
}

/// A single-output kernel.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Single {
    /// L(q), A values.
    Actuators,
    /// J_r(q), A×N.
    Jacobian,
    /// M(q) at the nominal parameters, N×N.
    MassMatrix,
}

impl Single {
    /// What `evaluate` calls it.
    pub fn key(self) -> &'static str {
        match self {
            Single::Actuators => "actuators",
            Single::Jacobian => "J_r",
            Single::MassMatrix => "M",
        }
    }

    /// The shape of one state's value.
    pub fn shape(self, dims: Dims) -> Vec<usize> {
        match self {
            Single::Actuators => vec![dims.actuators],
            Single::Jacobian => vec![dims.actuators, dims.dof],
            Single::MassMatrix => vec![dims.dof, dims.dof],
        }
    }
}

/// Why the kernels failed at a state of a chunk (its index within the chunk).
#[derive(Debug, Clone, PartialEq)]
pub enum StateError {
    /// The force distribution is singular there (J_nr or J_r).
    Singular(usize, String),
    /// A kernel value is not finite there (the pose is out of the mechanism's reach).
    NonFinite(usize, &'static str),
    /// Another failure of the distribution.
    Other(usize, String),
}

impl StateError {
    fn of_distribution(state: usize, what: &str, e: DistributionError) -> Self {
        match e {
            DistributionError::SingularNonRedundant { .. }
            | DistributionError::SingularRedundant { .. } => {
                StateError::Singular(state, format!("{what}: {e}"))
            }
            other => StateError::Other(state, format!("{what}: {other}")),
        }
    }

    /// The same error at state `offset + i` of a batch.
    pub fn shifted(self, offset: usize) -> Self {
        match self {
            StateError::Singular(i, m) => StateError::Singular(i + offset, m),
            StateError::NonFinite(i, m) => StateError::NonFinite(i + offset, m),
            StateError::Other(i, m) => StateError::Other(i + offset, m),
        }
    }
}

/// The kernels of one mechanism.
pub trait Kernels: Send + Sync {
    /// N, A, R.
    fn dims(&self) -> Dims;

    /// Whether these are compiled kernels.
    fn compiled(&self) -> bool;

    /// [`EVALUATE_KEYS`] at the states of `q`, `qd`, `qdd` (each K×N) into `out` (one
    /// slice per key, K values of its shape each).
    fn evaluate(
        &self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        out: &mut [&mut [f64]],
    ) -> Result<(), StateError>;

    /// `which` at the states of `q` (K×N) into `out`.
    fn single(&self, which: Single, q: &[f64], out: &mut [f64]) -> Result<(), StateError>;

    /// `parakin fk`'s JSON: q with L(q) = `measured`, from `guess`.
    fn forward_kinematics(
        &self,
        measured: &[f64],
        guess: Vec<f64>,
        options: &FkOptions,
    ) -> Result<Value, String>;
}

/// The first non-finite value's check: `Err` naming `what` at `state`.
fn finite(values: &[f64], state: usize, what: &'static str) -> Result<(), StateError> {
    if values.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(StateError::NonFinite(state, what))
    }
}

/// Copies `value` into the `state`-th block of its size in `out`.
fn put(out: &mut [f64], state: usize, value: &[f64]) {
    let size = value.len();
    if let Some(block) = out.get_mut(state * size..(state + 1) * size) {
        block.copy_from_slice(value);
    }
}

/// The `state`-th row of N values of `x`, as an array (zeros past the end).
fn row<const N: usize>(x: &[f64], state: usize) -> [f64; N] {
    let mut a = [0.0; N];
    if let Some(r) = x.get(state * N..(state + 1) * N) {
        a.copy_from_slice(r);
    }
    a
}

/// The compiled kernels of `M` (a function pointer marker, so `Send` and `Sync` for any
/// `M`).
pub struct CompiledKernels<M, const N: usize, const A: usize, const P: usize, const R: usize>(
    core::marker::PhantomData<fn() -> M>,
);

impl<M: Mechanism<N, A, P>, const N: usize, const A: usize, const P: usize, const R: usize> Kernels
    for CompiledKernels<M, N, A, P, R>
{
    fn dims(&self) -> Dims {
        Dims {
            dof: N,
            actuators: A,
            redundant: R,
        }
    }

    fn compiled(&self) -> bool {
        true
    }

    /// The runtime's kernel cycle (one `dynamics_cycle` call and the distribution) at
    /// each state, with the planner's nominal parameters, We = I and Wu = 1e-3·I.
    fn evaluate(
        &self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        out: &mut [&mut [f64]],
    ) -> Result<(), StateError> {
        let planner = Planner::<M, N, A, P, R>::new()
            .map_err(|e| StateError::of_distribution(0, "roles", e))?;
        let mut cycle = KernelCycle::<N, A, R>::zeros();
        for i in 0..q.len() / N.max(1) {
            let state = State {
                q: row(q, i),
                qd: row(qd, i),
                qdd: row(qdd, i),
            };
            let solved = kernel_cycle(&planner, &state, &mut cycle);
            let kernels: [(&[f64], &'static str); 6] = [
                (&cycle.l, "actuators"),
                (cycle.jr.as_flattened(), "J_r"),
                (cycle.m.as_flattened(), "M"),
                (&cycle.c, "c"),
                (&cycle.g, "G"),
                (&cycle.tau_req, "tau_req"),
            ];
            // A kernel's non-finite value is the pose's fault, whatever the distribution
            // made of it.
            for (value, key) in kernels {
                finite(value, i, key)?;
            }
            solved.map_err(|e| StateError::of_distribution(i, "distribution", e))?;
            let values: [&[f64]; 10] = [
                &cycle.l,
                cycle.jr.as_flattened(),
                cycle.m.as_flattened(),
                &cycle.c,
                &cycle.g,
                &cycle.tau_req,
                &cycle.f_nr,
                &cycle.f_r,
                cycle.kc.as_flattened(),
                cycle.ksync.as_flattened(),
            ];
            for ((value, key), slot) in values.iter().zip(EVALUATE_KEYS).zip(out.iter_mut()) {
                finite(value, i, key)?;
                put(slot, i, value);
            }
        }
        Ok(())
    }

    fn single(&self, which: Single, q: &[f64], out: &mut [f64]) -> Result<(), StateError> {
        for i in 0..q.len() / N.max(1) {
            let at = row::<N>(q, i);
            match which {
                Single::Actuators => {
                    let mut l = [0.0; A];
                    M::actuator_coordinates(&at, &mut l);
                    finite(&l, i, which.key())?;
                    put(out, i, &l);
                }
                Single::Jacobian => {
                    let mut j = [[0.0; N]; A];
                    M::actuator_jacobian(&at, &mut j);
                    finite(j.as_flattened(), i, which.key())?;
                    put(out, i, j.as_flattened());
                }
                Single::MassMatrix => {
                    let mut m = [[0.0; N]; N];
                    M::mass_matrix(&at, &M::NOMINAL_PARAMETERS, &mut m);
                    finite(m.as_flattened(), i, which.key())?;
                    put(out, i, m.as_flattened());
                }
            }
        }
        Ok(())
    }

    fn forward_kinematics(
        &self,
        measured: &[f64],
        guess: Vec<f64>,
        options: &FkOptions,
    ) -> Result<Value, String> {
        let failed = |e: &dyn std::fmt::Display| format!("forward kinematics: {e}");
        if measured.len() != A || guess.len() != N {
            return Err(failed(&format!(
                "{A} actuator coordinates and {N} start values needed, got {} and {}",
                measured.len(),
                guess.len()
            )));
        }
        let solver = ForwardKinematics::<M, N, A, P>::new(*options).map_err(|e| failed(&e))?;
        let solution = solver
            .solve(&row(measured, 0), &row(&guess, 0))
            .map_err(|e| failed(&e))?;
        // The keys and meanings of `parakin fk` (`parakin::cli::fk::solve`).
        Ok(json!({
            "q": solution.q.as_slice(),
            "residual": solution.report.residual,
            "iterations": solution.report.iterations,
            "converged": solution.report.converged,
        }))
    }
}

/// Hands over the compiled kernels of the mechanism the registry visits with.
pub struct CompiledVisitor;

impl MechanismVisitor for CompiledVisitor {
    type Output = Box<dyn Kernels>;

    fn visit<
        M: Mechanism<N, A, P>,
        const N: usize,
        const A: usize,
        const P: usize,
        const R: usize,
    >(
        self,
    ) -> Self::Output {
        Box::new(CompiledKernels::<M, N, A, P, R>(core::marker::PhantomData))
    }
}

/// The interpreted kernels of any spec, with `parakin eval`'s own evaluation.
pub struct Tapes {
    evaluator: Interpreted,
    redundant: usize,
}

impl Tapes {
    /// The kernels of `mechanism`, derived and compiled to tapes.
    pub fn new(mechanism: parakin_model::Mechanism) -> Self {
        let evaluator = Interpreted::new(mechanism);
        let redundant = evaluator.role_indices().1.len();
        Self {
            evaluator,
            redundant,
        }
    }
}

impl Tapes {
    /// What made `parakin eval`'s evaluation fail at state `i`: a kernel's non-finite value
    /// (out of reach), else the distribution's error (singular), else `error`.
    fn why(&self, i: usize, q: &[f64], qd: &[f64], qdd: &[f64], error: CliError) -> StateError {
        let e = &self.evaluator;
        let params = e.nominal_parameters();
        let jr = row_major(&e.actuator_jacobian(q));
        let tau = e.inverse_dynamics(q, qd, qdd, &params);
        let kernels: [(Vec<f64>, &'static str); 3] = [
            (e.actuator_coordinates(q).as_slice().to_vec(), "actuators"),
            (jr.clone(), "J_r"),
            (tau.as_slice().to_vec(), "tau_req"),
        ];
        for (value, key) in &kernels {
            if let Err(err) = finite(value, i, key) {
                return err;
            }
        }
        let (position, force) = e.role_indices();
        let dims = distribution::Dims {
            actuators: e.actuator_count(),
            dof: e.dof(),
            position: &position,
            force: &force,
        };
        let settings = distribution::DistributionSettings::default();
        let mut f_nr = vec![0.0; e.dof()];
        let mut f_r = vec![0.0; e.actuator_count()];
        let checks = [
            (
                "f_nr",
                distribution::non_redundant_forces(
                    &jr,
                    &dims,
                    tau.as_slice(),
                    &settings,
                    &mut f_nr,
                ),
            ),
            (
                "f_r",
                distribution::minimum_norm_forces(&jr, &dims, tau.as_slice(), &settings, &mut f_r),
            ),
        ];
        for (what, check) in checks {
            if let Err(err) = check {
                return StateError::of_distribution(i, what, err);
            }
        }
        StateError::Other(
            i,
            match error {
                CliError::Message(m) | CliError::Diverged(m) => m,
                CliError::Spec(s) => s.to_string(),
            },
        )
    }
}

/// A matrix's entries row by row.
fn row_major(m: &nalgebra::DMatrix<f64>) -> Vec<f64> {
    m.transpose().as_slice().to_vec()
}

impl Kernels for Tapes {
    fn dims(&self) -> Dims {
        Dims {
            dof: self.evaluator.dof(),
            actuators: self.evaluator.actuator_count(),
            redundant: self.redundant,
        }
    }

    fn compiled(&self) -> bool {
        false
    }

    /// `parakin eval`'s evaluation (`parakin::cli::eval::evaluation`) at each state.
    fn evaluate(
        &self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        out: &mut [&mut [f64]],
    ) -> Result<(), StateError> {
        let n = self.evaluator.dof().max(1);
        for i in 0..q.len() / n {
            let at = |x: &[f64]| x.get(i * n..(i + 1) * n).map(<[f64]>::to_vec);
            let (Some(qi), Some(qdi), Some(qddi)) = (at(q), at(qd), at(qdd)) else {
                break;
            };
            let v = evaluation(&self.evaluator, &qi, &qdi, &qddi)
                .map_err(|e| self.why(i, &qi, &qdi, &qddi, e))?;
            let values: [Vec<f64>; 10] = [
                v.actuators.as_slice().to_vec(),
                row_major(&v.jr),
                row_major(&v.mass),
                v.coriolis.as_slice().to_vec(),
                v.gravity.as_slice().to_vec(),
                v.tau_req.as_slice().to_vec(),
                v.f_nr,
                v.f_r,
                row_major(&v.kc),
                row_major(&v.ksync),
            ];
            for ((value, key), slot) in values.iter().zip(EVALUATE_KEYS).zip(out.iter_mut()) {
                finite(value, i, key)?;
                put(slot, i, value);
            }
        }
        Ok(())
    }

    fn single(&self, which: Single, q: &[f64], out: &mut [f64]) -> Result<(), StateError> {
        let e = &self.evaluator;
        let n = e.dof().max(1);
        for (i, qi) in q.chunks_exact(n).enumerate() {
            let value = match which {
                Single::Actuators => e.actuator_coordinates(qi).as_slice().to_vec(),
                Single::Jacobian => row_major(&e.actuator_jacobian(qi)),
                Single::MassMatrix => row_major(&e.mass_matrix(qi, &e.nominal_parameters())),
            };
            finite(&value, i, which.key())?;
            put(out, i, &value);
        }
        Ok(())
    }

    fn forward_kinematics(
        &self,
        measured: &[f64],
        guess: Vec<f64>,
        options: &FkOptions,
    ) -> Result<Value, String> {
        solve(
            &EvaluatorKinematics(&self.evaluator),
            measured,
            guess,
            options,
        )
        .map_err(|e| match e {
            CliError::Message(m) | CliError::Diverged(m) => m,
            CliError::Spec(s) => s.to_string(),
        })
    }
}
