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
        Some(Self::of_tape(Tape::new(&set.graph, &kernel.exprs())))
    }

    /// `tape` with its registers and outputs.
    fn of_tape(tape: Tape) -> Self {
        Self {
            registers: vec![0.0; tape.register_len()],
            out: vec![0.0; tape.output_len()],
            tape,
        }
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
/// `dynamics_cycle` (L, J_r, J̇_r·q̇, M, c, G, τ_req), then f_nr, f_r, K_c, K_sync at the spec's
/// nominal parameters with We = I, Wu = 1e-3·I. [`InterpretedCycle::run`] allocates
/// nothing.
#[derive(Debug, Clone)]
pub struct InterpretedCycle {
    /// The tape of `dynamics_cycle` (an empty one if the set has none).
    dynamics: TapeKernel,
    /// Why that tape does not fit the mechanism, if it does not: every run fails with it.
    unfit: Option<DistributionError>,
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
    /// The cycle of `mechanism` from its derived kernel set `set`. A set without a
    /// `dynamics_cycle` of `mechanism`'s sizes (one derived from another mechanism) gives a
    /// cycle whose every [`InterpretedCycle::run`] fails with
    /// [`DistributionError::Length`] (`what`: `"dynamics_cycle"`, the outputs needed and
    /// found).
    pub fn new(mechanism: &Mechanism, set: &KernelSet) -> Self {
        let n = mechanism.dof();
        let a = mechanism.actuators.len();
        let with_role = |role: Role| -> Vec<usize> {
            mechanism
                .actuators
                .iter()
                .enumerate()
                .filter_map(|(i, actuator)| (actuator.role == role).then_some(i))
                .collect()
        };
        let position = with_role(Role::Position);
        let force = with_role(Role::Force);
        let r = force.len();
        let dynamics = TapeKernel::new(set, "dynamics_cycle")
            .unwrap_or_else(|| TapeKernel::of_tape(Tape::new(&set.graph, &[])));
        let needed = output_len(n, a);
        let len = dynamics.output().len();
        let unfit = (len != needed).then_some(DistributionError::Length {
            what: "dynamics_cycle",
            needed,
            len,
        });
        Self {
            dynamics,
            unfit,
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

    /// Evaluates the cycle at (q, q̇, q̈) (each of length dof; a shorter one is
    /// [`DistributionError::Length`] with `what` `"q"`, `"qd"` or `"qdd"`).
    pub fn run(&mut self, q: &[f64], qd: &[f64], qdd: &[f64]) -> Result<(), DistributionError> {
        let n = self.dof;
        if let Some(e) = self.unfit {
            return Err(e);
        }
        for (what, v) in [("q", q), ("qd", qd), ("qdd", qdd)] {
            if v.len() < n {
                return Err(DistributionError::Length {
                    what,
                    needed: n,
                    len: v.len(),
                });
            }
        }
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
        let jr = part(self.dynamics.output(), n, self.actuators, Part::Jacobian);
        let tau = part(self.dynamics.output(), n, self.actuators, Part::Tau);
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

    /// Output `index` of the last run's `dynamics_cycle` (see [`part`]); empty when the
    /// tape does not fit the mechanism.
    fn part(&self, which: Part) -> &[f64] {
        match self.unfit {
            Some(_) => &[],
            None => part(self.dynamics.output(), self.dof, self.actuators, which),
        }
    }

    /// L of the last run.
    pub fn l(&self) -> &[f64] {
        self.part(Part::Coordinates)
    }
    /// J_r (row-major, actuators × dof).
    pub fn jr(&self) -> &[f64] {
        self.part(Part::Jacobian)
    }
    /// J̇_r·q̇.
    pub fn jdot_qd(&self) -> &[f64] {
        self.part(Part::Rate)
    }
    /// M (row-major).
    pub fn m(&self) -> &[f64] {
        self.part(Part::MassMatrix)
    }
    /// c.
    pub fn c(&self) -> &[f64] {
        self.part(Part::Coriolis)
    }
    /// G.
    pub fn g(&self) -> &[f64] {
        self.part(Part::Gravity)
    }
    /// τ_req.
    pub fn tau_req(&self) -> &[f64] {
        self.part(Part::Tau)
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

/// The outputs of `dynamics_cycle`, in their order.
#[derive(Debug, Clone, Copy)]
enum Part {
    Coordinates,
    Jacobian,
    Rate,
    MassMatrix,
    Coriolis,
    Gravity,
    Tau,
}

/// The sizes of the outputs of `dynamics_cycle` (in [`Part`]'s order: L, J_r, J̇_r·q̇, M,
/// c, G, τ_req), for n coordinates and a actuators.
fn output_sizes(n: usize, a: usize) -> [usize; 7] {
    [a, a * n, a, n * n, n, n, n]
}

/// The number of outputs of `dynamics_cycle` for n coordinates and a actuators.
fn output_len(n: usize, a: usize) -> usize {
    output_sizes(n, a).iter().sum()
}

/// Output `which` of the outputs of `dynamics_cycle`, for n coordinates and a actuators;
/// empty where `outputs` is too short.
fn part(outputs: &[f64], n: usize, a: usize, which: Part) -> &[f64] {
    let index = which as usize;
    let sizes = output_sizes(n, a);
    let start: usize = sizes.iter().take(index).sum();
    sizes
        .get(index)
        .and_then(|len| outputs.get(start..start + len))
        .unwrap_or(&[])
}
