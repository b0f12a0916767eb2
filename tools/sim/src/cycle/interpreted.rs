//! The kernel cycle of any spec, interpreted at run time: the same expression graph the
//! emitter compiles, flattened to tapes ([`parakin_codegen::symbolic::Tape`]) and evaluated
//! with preallocated registers, then the slice form of the distribution.

use parakin_codegen::derive::KernelSet;
use parakin_codegen::symbolic::{Inputs, Tape};
use parakin_model::{Mechanism, Role};
use parakin_runtime::distribution::{
    Dims, DistributionError, DistributionSettings, minimum_norm_forces,
    non_redundant_and_coordination, synchronous_gain,
};

/// One kernel of a [`KernelSet`] as a tape with its own registers and outputs, so that an
/// evaluation allocates nothing.
#[derive(Debug, Clone)]
pub struct TapeKernel {
    tape: Tape,
    registers: Vec<f64>,
    out: Vec<f64>,
}

impl TapeKernel {
    /// The kernel `name` of `set`; `None` if the set has no such kernel.
    pub fn new(set: &KernelSet, name: &str) -> Option<Self> {
        let kernel = set.kernel(name)?;
        let tape = Tape::new(&set.graph, &kernel.exprs());
        Some(Self {
            registers: vec![0.0; tape.register_len()],
            out: vec![0.0; tape.output_len()],
            tape,
        })
    }

    /// Evaluates the kernel; the outputs in emission order (row-major matrices).
    #[inline]
    pub fn eval(&mut self, inputs: &Inputs<'_>) -> &[f64] {
        self.tape
            .eval_with(inputs, &mut self.registers, &mut self.out);
        &self.out
    }

    /// The outputs of the last evaluation.
    pub fn output(&self) -> &[f64] {
        &self.out
    }

    /// Number of instructions of the tape.
    pub fn instructions(&self) -> usize {
        self.registers.len()
    }
}

/// The kernel cycle of [`super::kernel_cycle`] for any mechanism, interpreted: the tape of
/// `dynamics_cycle` (L, J_r, M, c, G, τ_req), then f_nr, f_r, K_c, K_sync at the spec's
/// nominal parameters with We = I, Wu = 1e-3·I. [`InterpretedCycle::run`] allocates
/// nothing.
#[derive(Debug, Clone)]
pub struct InterpretedCycle {
    dynamics: TapeKernel,
    dof: usize,
    actuators: usize,
    position: Vec<usize>,
    force: Vec<usize>,
    params: Vec<f64>,
    we: Vec<f64>,
    wu: Vec<f64>,
    settings: DistributionSettings,
    f_nr: Vec<f64>,
    f_r: Vec<f64>,
    kc: Vec<f64>,
    ksync: Vec<f64>,
}

impl InterpretedCycle {
    /// The cycle of `mechanism` from its derived kernel set `set`.
    pub fn new(mechanism: &Mechanism, set: &KernelSet) -> Self {
        let kernel = |name: &str| {
            TapeKernel::new(set, name)
                .unwrap_or_else(|| panic!("kernel `{name}` is always derived"))
        };
        let n = mechanism.dof();
        let a = mechanism.actuators.len();
        let position: Vec<usize> = (0..a)
            .filter(|&i| mechanism.actuators[i].role == Role::Position)
            .collect();
        let force: Vec<usize> = (0..a)
            .filter(|&i| mechanism.actuators[i].role == Role::Force)
            .collect();
        let r = force.len();
        Self {
            dynamics: kernel("dynamics_cycle"),
            dof: n,
            actuators: a,
            position,
            force,
            params: set.parameters.iter().map(|p| p.nominal).collect(),
            we: vec![1.0; n],
            wu: vec![1e-3; r],
            settings: DistributionSettings::default(),
            f_nr: vec![0.0; n],
            f_r: vec![0.0; a],
            kc: vec![0.0; n * r],
            ksync: vec![0.0; r * n],
        }
    }

    /// Evaluates the cycle at (q, q̇, q̈) (each of length dof).
    pub fn run(&mut self, q: &[f64], qd: &[f64], qdd: &[f64]) -> Result<(), DistributionError> {
        let n = self.dof;
        let inputs = Inputs {
            q,
            qd,
            qdd,
            params: &self.params,
        };
        self.dynamics.eval(&inputs);
        let dims = Dims {
            actuators: self.actuators,
            dof: n,
            position: &self.position,
            force: &self.force,
        };
        let jr = part(self.dynamics.output(), n, self.actuators, 1);
        let tau = part(self.dynamics.output(), n, self.actuators, 5);
        non_redundant_and_coordination(
            jr,
            &dims,
            tau,
            &self.settings,
            &mut self.f_nr,
            &mut self.kc,
        )?;
        minimum_norm_forces(jr, &dims, tau, &self.settings, &mut self.f_r)?;
        synchronous_gain(&self.kc, &self.we, &self.wu, &mut self.ksync)
    }

    /// L of the last run.
    pub fn l(&self) -> &[f64] {
        part(self.dynamics.output(), self.dof, self.actuators, 0)
    }
    /// J_r (row-major, actuators × dof).
    pub fn jr(&self) -> &[f64] {
        part(self.dynamics.output(), self.dof, self.actuators, 1)
    }
    /// M (row-major).
    pub fn m(&self) -> &[f64] {
        part(self.dynamics.output(), self.dof, self.actuators, 2)
    }
    /// c.
    pub fn c(&self) -> &[f64] {
        part(self.dynamics.output(), self.dof, self.actuators, 3)
    }
    /// G.
    pub fn g(&self) -> &[f64] {
        part(self.dynamics.output(), self.dof, self.actuators, 4)
    }
    /// τ_req.
    pub fn tau_req(&self) -> &[f64] {
        part(self.dynamics.output(), self.dof, self.actuators, 5)
    }
    /// f_nr.
    pub fn f_nr(&self) -> &[f64] {
        &self.f_nr
    }
    /// f_r.
    pub fn f_r(&self) -> &[f64] {
        &self.f_r
    }
    /// K_c (row-major, dof × redundant).
    pub fn kc(&self) -> &[f64] {
        &self.kc
    }
    /// K_sync (row-major, redundant × dof).
    pub fn ksync(&self) -> &[f64] {
        &self.ksync
    }
}

/// Output `index` (L, J_r, M, c, G, τ_req in that order) of the outputs of
/// `dynamics_cycle`, for n coordinates and a actuators.
fn part(outputs: &[f64], n: usize, a: usize, index: usize) -> &[f64] {
    let sizes = [a, a * n, n * n, n, n, n];
    let start: usize = sizes[..index].iter().sum();
    &outputs[start..start + sizes[index]]
}
