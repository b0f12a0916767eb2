//! One interface to a mechanism's kernels, whether compiled into the binary (the generated
//! crate) or interpreted at run time from any spec (the symbolic graph's tape).
//!
//! The command line uses it so that `--spec FILE` works for any mechanism without a
//! rebuild; the tests use it to check the compiled kernels against the interpreter.

use nalgebra::{DMatrix, DVector};
use parakin_codegen::derive::{KernelSet, kernel_set};
use parakin_codegen::naming::identifier;
use parakin_codegen::symbolic::{Inputs, Tape};
use parakin_kernel::{Mechanism as Kernels, Role};
use parakin_model::Mechanism;

/// The kernels of one mechanism, with dynamic sizes. `q`, `qd`, `qdd` have length
/// [`Evaluator::dof`]; inertial parameters are the spec's nominal ones unless given.
pub trait Evaluator {
    /// The mechanism's name.
    fn name(&self) -> &str;
    /// Number of coordinates.
    fn dof(&self) -> usize;
    /// Number of actuators.
    fn actuator_count(&self) -> usize;
    /// The home configuration.
    fn home(&self) -> Vec<f64>;
    /// Which actuators are force-controlled (redundant).
    fn force_controlled(&self) -> Vec<bool>;
    /// The indices of the position and of the force actuators, in actuator order.
    fn role_indices(&self) -> (Vec<usize>, Vec<usize>) {
        let roles = self.force_controlled();
        let with_role = |force: bool| {
            roles
                .iter()
                .enumerate()
                .filter(|&(_, &r)| r == force)
                .map(|(i, _)| i)
                .collect()
        };
        (with_role(false), with_role(true))
    }
    /// Actuator limits.
    fn limits(&self) -> Vec<f64>;
    /// Actuator strokes `[min, max]` of L; `[−∞, +∞]` where the spec gives none.
    fn strokes(&self) -> Vec<[f64; 2]>;
    /// Which actuator coordinates are angles in (−π, π] (dyad cranks).
    fn wrapped(&self) -> Vec<bool>;
    /// The reach margin of every dyad at q (negative out of reach, 0 at the fold; see
    /// `parakin_kernel::Mechanism::dyad_pose`), in the spec's order of dyads.
    fn dyad_margins(&self, q: &[f64]) -> Vec<f64>;
    /// Body names; body 0 is the fixed base.
    fn body_names(&self) -> Vec<String>;
    /// Gravitational acceleration in the base frame, m/s².
    fn gravity(&self) -> [f64; 3];
    /// Jacobian of body `body` at its origin (6×dof: rows 0–2 the origin's velocity, rows
    /// 3–5 the angular velocity, base frame); zero for the base, `None` past the end.
    fn body_jacobian(&self, q: &[f64], body: usize) -> Option<DMatrix<f64>>;
    /// The nominal inertial parameters.
    fn nominal_parameters(&self) -> Vec<f64>;
    /// L(q).
    fn actuator_coordinates(&self, q: &[f64]) -> DVector<f64>;
    /// J_r(q), actuators × dof.
    fn actuator_jacobian(&self, q: &[f64]) -> DMatrix<f64>;
    /// J̇_r·q̇.
    fn actuator_jacobian_rate_times_qd(&self, q: &[f64], qd: &[f64]) -> DVector<f64>;
    /// M(q, π).
    fn mass_matrix(&self, q: &[f64], params: &[f64]) -> DMatrix<f64>;
    /// c(q, q̇, π).
    fn coriolis_forces(&self, q: &[f64], qd: &[f64], params: &[f64]) -> DVector<f64>;
    /// G(q, π).
    fn gravity_forces(&self, q: &[f64], params: &[f64]) -> DVector<f64>;
    /// M·q̈ + c + G.
    fn inverse_dynamics(&self, q: &[f64], qd: &[f64], qdd: &[f64], params: &[f64]) -> DVector<f64>;
    /// The inverse-dynamics regressor Y(q, q̇, q̈), dof × parameters: τ = Y·π.
    fn inverse_dynamics_regressor(&self, q: &[f64], qd: &[f64], qdd: &[f64]) -> DMatrix<f64>;
}

/// The compiled kernels of a generated mechanism `K` (`PhantomData<fn() -> K>`: the
/// kernels are functions, so the evaluator is `Send` and `Sync` for any `K`).
pub struct CompiledEvaluator<K, const N: usize, const A: usize, const P: usize>(
    std::marker::PhantomData<fn() -> K>,
);

impl<K, const N: usize, const A: usize, const P: usize> Default for CompiledEvaluator<K, N, A, P> {
    fn default() -> Self {
        Self(std::marker::PhantomData)
    }
}

fn array<const N: usize>(v: &[f64]) -> [f64; N] {
    let mut a = [0.0; N];
    for (o, x) in a.iter_mut().zip(v) {
        *o = *x;
    }
    a
}

impl<K: Kernels<N, A, P>, const N: usize, const A: usize, const P: usize> Evaluator
    for CompiledEvaluator<K, N, A, P>
{
    fn name(&self) -> &str {
        K::NAME
    }
    fn dof(&self) -> usize {
        N
    }
    fn actuator_count(&self) -> usize {
        A
    }
    fn home(&self) -> Vec<f64> {
        K::HOME.to_vec()
    }
    fn force_controlled(&self) -> Vec<bool> {
        K::ROLES.iter().map(|r| *r == Role::Force).collect()
    }
    fn limits(&self) -> Vec<f64> {
        K::LIMITS.to_vec()
    }
    fn strokes(&self) -> Vec<[f64; 2]> {
        K::STROKES.to_vec()
    }
    fn wrapped(&self) -> Vec<bool> {
        K::WRAPPED.to_vec()
    }
    fn dyad_margins(&self, q: &[f64]) -> Vec<f64> {
        let q = array::<N>(q);
        (0..K::DYAD_NAMES.len())
            .map(|d| K::dyad_pose(&q, d).map_or(f64::NAN, |(_, margin)| margin))
            .collect()
    }
    fn body_names(&self) -> Vec<String> {
        K::BODY_NAMES.iter().map(|b| b.to_string()).collect()
    }
    fn gravity(&self) -> [f64; 3] {
        K::GRAVITY
    }
    fn body_jacobian(&self, q: &[f64], body: usize) -> Option<DMatrix<f64>> {
        let rows = K::body_jacobian(&array(q), body)?;
        Some(DMatrix::from_row_iterator(
            6,
            N,
            rows.iter().flatten().copied(),
        ))
    }
    fn nominal_parameters(&self) -> Vec<f64> {
        K::NOMINAL_PARAMETERS.to_vec()
    }
    fn actuator_coordinates(&self, q: &[f64]) -> DVector<f64> {
        let mut out = [0.0; A];
        K::actuator_coordinates(&array(q), &mut out);
        DVector::from_row_slice(&out)
    }
    fn actuator_jacobian(&self, q: &[f64]) -> DMatrix<f64> {
        let mut out = [[0.0; N]; A];
        K::actuator_jacobian(&array(q), &mut out);
        DMatrix::from_row_iterator(A, N, out.iter().flatten().copied())
    }
    fn actuator_jacobian_rate_times_qd(&self, q: &[f64], qd: &[f64]) -> DVector<f64> {
        let mut out = [0.0; A];
        K::actuator_jacobian_rate_times_qd(&array(q), &array(qd), &mut out);
        DVector::from_row_slice(&out)
    }
    fn mass_matrix(&self, q: &[f64], params: &[f64]) -> DMatrix<f64> {
        let mut out = [[0.0; N]; N];
        K::mass_matrix(&array(q), &array(params), &mut out);
        DMatrix::from_row_iterator(N, N, out.iter().flatten().copied())
    }
    fn coriolis_forces(&self, q: &[f64], qd: &[f64], params: &[f64]) -> DVector<f64> {
        let mut out = [0.0; N];
        K::coriolis_forces(&array(q), &array(qd), &array(params), &mut out);
        DVector::from_row_slice(&out)
    }
    fn gravity_forces(&self, q: &[f64], params: &[f64]) -> DVector<f64> {
        let mut out = [0.0; N];
        K::gravity_forces(&array(q), &array(params), &mut out);
        DVector::from_row_slice(&out)
    }
    fn inverse_dynamics(&self, q: &[f64], qd: &[f64], qdd: &[f64], params: &[f64]) -> DVector<f64> {
        let mut out = [0.0; N];
        K::inverse_dynamics(&array(q), &array(qd), &array(qdd), &array(params), &mut out);
        DVector::from_row_slice(&out)
    }
    fn inverse_dynamics_regressor(&self, q: &[f64], qd: &[f64], qdd: &[f64]) -> DMatrix<f64> {
        let mut out = [[0.0; P]; N];
        K::inverse_dynamics_regressor(&array(q), &array(qd), &array(qdd), &mut out);
        DMatrix::from_row_iterator(N, P, out.iter().flatten().copied())
    }
}

/// A mechanism's kernels interpreted from its symbolic graph.
pub struct Interpreted {
    mechanism: Mechanism,
    set: KernelSet,
    tapes: std::collections::HashMap<String, Tape>,
}

impl Interpreted {
    /// Derives the kernels of `mechanism` and compiles them to tapes.
    pub fn new(mechanism: Mechanism) -> Self {
        let set = kernel_set(&mechanism);
        let tapes = set
            .kernels
            .iter()
            .map(|k| (k.name.clone(), Tape::new(&set.graph, &k.exprs())))
            .collect();
        Self {
            mechanism,
            set,
            tapes,
        }
    }

    /// The derived kernel set.
    pub fn kernel_set(&self) -> &KernelSet {
        &self.set
    }

    /// The mechanism.
    pub fn mechanism(&self) -> &Mechanism {
        &self.mechanism
    }

    /// Evaluates the kernel `name`; empty if the set has no such kernel (never for the
    /// names used below, which the derivation always produces: the vectors would come out
    /// empty and the matrices NaN, see [`matrix`]).
    fn run(&self, name: &str, inputs: Inputs<'_>) -> Vec<f64> {
        self.tapes
            .get(name)
            .map_or_else(Vec::new, |tape| tape.eval(&inputs))
    }
}

/// The rows × cols matrix of the row-major `values`; NaN where `values` is too short (a
/// tape's outputs have the kernel's sizes, so it never is).
fn matrix(rows: usize, cols: usize, values: &[f64]) -> DMatrix<f64> {
    DMatrix::from_fn(rows, cols, |i, j| {
        values.get(i * cols + j).copied().unwrap_or(f64::NAN)
    })
}

impl Evaluator for Interpreted {
    fn name(&self) -> &str {
        &self.mechanism.name
    }
    fn dof(&self) -> usize {
        self.mechanism.dof()
    }
    fn actuator_count(&self) -> usize {
        self.mechanism.actuators.len()
    }
    fn home(&self) -> Vec<f64> {
        self.mechanism.home()
    }
    fn force_controlled(&self) -> Vec<bool> {
        self.mechanism
            .actuators
            .iter()
            .map(|a| a.role == parakin_model::Role::Force)
            .collect()
    }
    fn limits(&self) -> Vec<f64> {
        self.mechanism.actuators.iter().map(|a| a.limit).collect()
    }
    fn wrapped(&self) -> Vec<bool> {
        self.mechanism
            .actuators
            .iter()
            .map(|a| matches!(a.driven, parakin_model::Driven::Dyad(_)))
            .collect()
    }
    fn dyad_margins(&self, q: &[f64]) -> Vec<f64> {
        let inputs = Inputs {
            q,
            ..Inputs::default()
        };
        self.mechanism
            .dyads
            .iter()
            .map(|d| {
                let name = format!("dyad_pose_{}", parakin_codegen::naming::identifier(&d.name));
                // The kernel's outputs: B, C, P (9), then the margin.
                self.run(&name, inputs).get(9).copied().unwrap_or(f64::NAN)
            })
            .collect()
    }
    fn strokes(&self) -> Vec<[f64; 2]> {
        self.mechanism
            .actuators
            .iter()
            .map(|a| a.stroke_or_unbounded())
            .collect()
    }
    fn body_names(&self) -> Vec<String> {
        self.mechanism
            .bodies
            .iter()
            .map(|b| b.name.clone())
            .collect()
    }
    fn gravity(&self) -> [f64; 3] {
        self.mechanism.gravity
    }
    fn body_jacobian(&self, q: &[f64], body: usize) -> Option<DMatrix<f64>> {
        let n = self.dof();
        match body {
            0 => Some(DMatrix::zeros(6, n)),
            b => {
                let body = self.mechanism.bodies.get(b)?;
                let name = format!("body_jacobian_{}", identifier(&body.name));
                let v = self.run(
                    &name,
                    Inputs {
                        q,
                        ..Inputs::default()
                    },
                );
                Some(matrix(6, n, &v))
            }
        }
    }
    fn nominal_parameters(&self) -> Vec<f64> {
        self.set.parameters.iter().map(|p| p.nominal).collect()
    }
    fn actuator_coordinates(&self, q: &[f64]) -> DVector<f64> {
        DVector::from_vec(self.run(
            "actuator_coordinates",
            Inputs {
                q,
                ..Inputs::default()
            },
        ))
    }
    fn actuator_jacobian(&self, q: &[f64]) -> DMatrix<f64> {
        let v = self.run(
            "actuator_jacobian",
            Inputs {
                q,
                ..Inputs::default()
            },
        );
        matrix(self.actuator_count(), self.dof(), &v)
    }
    fn actuator_jacobian_rate_times_qd(&self, q: &[f64], qd: &[f64]) -> DVector<f64> {
        DVector::from_vec(self.run(
            "actuator_jacobian_rate_times_qd",
            Inputs {
                q,
                qd,
                ..Inputs::default()
            },
        ))
    }
    fn mass_matrix(&self, q: &[f64], params: &[f64]) -> DMatrix<f64> {
        let v = self.run(
            "mass_matrix",
            Inputs {
                q,
                params,
                ..Inputs::default()
            },
        );
        matrix(self.dof(), self.dof(), &v)
    }
    fn coriolis_forces(&self, q: &[f64], qd: &[f64], params: &[f64]) -> DVector<f64> {
        DVector::from_vec(self.run(
            "coriolis_forces",
            Inputs {
                q,
                qd,
                params,
                ..Inputs::default()
            },
        ))
    }
    fn gravity_forces(&self, q: &[f64], params: &[f64]) -> DVector<f64> {
        DVector::from_vec(self.run(
            "gravity_forces",
            Inputs {
                q,
                params,
                ..Inputs::default()
            },
        ))
    }
    fn inverse_dynamics(&self, q: &[f64], qd: &[f64], qdd: &[f64], params: &[f64]) -> DVector<f64> {
        DVector::from_vec(self.run("inverse_dynamics", Inputs { q, qd, qdd, params }))
    }
    fn inverse_dynamics_regressor(&self, q: &[f64], qd: &[f64], qdd: &[f64]) -> DMatrix<f64> {
        let v = self.run(
            "inverse_dynamics_regressor",
            Inputs {
                q,
                qd,
                qdd,
                ..Inputs::default()
            },
        );
        matrix(self.dof(), self.set.parameters.len(), &v)
    }
}

/// The reference robot's compiled kernels.
pub type Reference = CompiledEvaluator<
    parakin_generated::three_platform::ThreePlatform,
    { parakin_generated::three_platform::DOF },
    { parakin_generated::three_platform::ACTUATORS },
    { parakin_generated::three_platform::PARAMETERS },
>;
