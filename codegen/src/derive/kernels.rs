//! The kernel set of a mechanism: every function the generated crate exposes, as named
//! outputs over one shared expression graph.

use super::dyads::DyadFrame;
use super::dynamics::{self, Dynamics, Parameter};
use super::frames::Frames;
use super::kinematics::SymbolicKinematics;
use super::limbs::LimbFrame;
use crate::naming::identifier;
use crate::symbolic::linalg::{Mat3, vec3_const};
use crate::symbolic::{Differentiator, Graph, Id, Input, Var};
use parakin_model::{Driven, Mechanism};

/// The shape of one kernel output.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Shape {
    /// A single value, returned.
    Scalar,
    /// `[f64; n]`
    Vector(usize),
    /// `[[f64; cols]; rows]`, row-major.
    Matrix(usize, usize),
}

impl Shape {
    /// Number of scalars.
    pub fn len(&self) -> usize {
        match *self {
            Shape::Scalar => 1,
            Shape::Vector(n) => n,
            Shape::Matrix(r, c) => r * c,
        }
    }

    /// Whether the shape holds no scalars.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// One output argument of a kernel.
#[derive(Debug, Clone)]
pub struct Output {
    /// Argument name in the generated function.
    pub name: String,
    /// Its shape.
    pub shape: Shape,
    /// Its expressions, row-major.
    pub exprs: Vec<Id>,
}

/// One generated function.
#[derive(Debug, Clone)]
pub struct Kernel {
    /// Function name (`actuator_jacobian`).
    pub name: String,
    /// Doc comment: what it computes, with dimensions, frames and units.
    pub doc: String,
    /// The input arrays it takes, in argument order.
    pub inputs: Vec<Input>,
    /// Its outputs.
    pub outputs: Vec<Output>,
}

impl Kernel {
    /// All output expressions in argument order.
    pub fn exprs(&self) -> Vec<Id> {
        self.outputs.iter().flat_map(|o| o.exprs.clone()).collect()
    }
}

/// Everything generated for one mechanism.
#[derive(Debug, Clone)]
pub struct KernelSet {
    /// The expression graph all kernels share.
    pub graph: Graph,
    /// The kernels.
    pub kernels: Vec<Kernel>,
    /// The inertial parameter vector π with its nominal values.
    pub parameters: Vec<Parameter>,
}

impl KernelSet {
    /// The kernel with the given name.
    pub fn kernel(&self, name: &str) -> Option<&Kernel> {
        self.kernels.iter().find(|k| k.name == name)
    }
}

fn flatten_mat3(m: &Mat3) -> Vec<Id> {
    m.iter().flatten().copied().collect()
}

fn jacobian(g: &mut Graph, diffs: &mut [Differentiator], f: &[Id]) -> Vec<Id> {
    let mut out = Vec::with_capacity(f.len() * diffs.len());
    for &fi in f {
        for d in diffs.iter_mut() {
            out.push(d.derivative(g, fi));
        }
    }
    out
}

/// The regressor of outputs `f` that are linear in the `parameter_count` parameters π:
/// row-major, entry (i, j) = ∂f_i/∂π_j, a symbolic derivative. Because f is linear in π the
/// derivative no longer reads π (every product with π_j folds to its cofactor, every other
/// term to 0), and the forward-mode differentiator shares the kinematics of all columns.
fn regressor(g: &mut Graph, f: &[Id], parameter_count: usize) -> Vec<Id> {
    let mut diffs: Vec<Differentiator> = (0..parameter_count)
        .map(|j| {
            Differentiator::new(Var {
                input: Input::Param,
                index: u16::try_from(j).expect("parameter index exceeds u16"),
            })
        })
        .collect();
    jacobian(g, &mut diffs, f)
}

/// An output argument `name` of shape `shape` holding `exprs`, row-major.
fn output(name: &str, shape: Shape, exprs: Vec<Id>) -> Output {
    Output {
        name: name.into(),
        shape,
        exprs,
    }
}

/// Builds the kernel set of a mechanism: the poses and Jacobians of its bodies, limbs and
/// dyads, the actuator kinematics, the dynamics, the combined kernels and the energies, in
/// that order. Every step adds its expressions to the one graph, and the order of the steps
/// fixes the graph's nodes, hence the emitted code.
pub fn kernel_set(m: &Mechanism) -> KernelSet {
    let mut d = Derivation::new(m);
    let mut kernels = body_pose_kernels(m, &d.k);
    kernels.extend(d.body_jacobian_kernels());
    kernels.extend(limb_pose_kernels(m, &d.k));
    kernels.extend(d.dyad_pose_kernels());
    let actuators = d.actuator_kinematics();
    kernels.extend(actuator_kernels(m, &actuators));
    let dynamics = Dynamics::new(&mut d.g, m, &d.k, &d.frames, &d.limbs, &d.dyads);
    kernels.extend(dynamics_kernels(m, &dynamics));
    kernels.push(d.regressor_kernel(&dynamics));
    kernels.extend(combined_kernels(m, &actuators, &dynamics));
    kernels.extend(energy_kernels(&dynamics));
    KernelSet {
        graph: d.g,
        kernels,
        parameters: dynamics::parameters(m),
    }
}

/// What the kernels are derived from: the mechanism's kinematics, its frame chain, its
/// limbs' and dyads' frames, and ∂/∂qᵢ for each coordinate, over one graph.
struct Derivation<'m> {
    m: &'m Mechanism,
    g: Graph,
    k: SymbolicKinematics,
    frames: Frames,
    limbs: Vec<LimbFrame>,
    dyads: Vec<DyadFrame>,
    /// ∂/∂qᵢ, one per coordinate.
    diffs: Vec<Differentiator>,
}

/// The actuator kinematics every kernel of the actuators shares.
struct ActuatorKinematics {
    /// L(q), in actuator numbering.
    coordinates: Vec<Id>,
    /// J_r(q) = ∂L/∂q, row-major.
    jacobian: Vec<Id>,
    /// J̇_r(q, q̇)·q̇.
    rate_times_qd: Vec<Id>,
}

impl<'m> Derivation<'m> {
    fn new(m: &'m Mechanism) -> Self {
        let mut g = Graph::new();
        let k = SymbolicKinematics::new(&mut g, m);
        let diffs = (0..m.dof())
            .map(|i| {
                Differentiator::new(Var {
                    input: Input::Q,
                    index: i as u16,
                })
            })
            .collect();
        let frames = Frames::new(&mut g, m, &k.q);
        let limbs = LimbFrame::all(&mut g, m, &k, &frames);
        let dyads = DyadFrame::all(&mut g, m, &k, &frames);
        Derivation {
            m,
            g,
            k,
            frames,
            limbs,
            dyads,
            diffs,
        }
    }

    /// `body_jacobian_NAME` of every moving body: ∂(origin)/∂q over the angular Jacobian.
    fn body_jacobian_kernels(&mut self) -> Vec<Kernel> {
        let (m, n) = (self.m, self.m.dof());
        let mut kernels = Vec::new();
        for b in 1..m.bodies.len() {
            let jp = jacobian(&mut self.g, &mut self.diffs, &self.k.origin[b]);
            let mut rows = jp;
            for i in 0..3 {
                for c in 0..n {
                    rows.push(self.k.angular_jacobian[b][c][i]);
                }
            }
            kernels.push(Kernel {
                name: format!("body_jacobian_{}", identifier(&m.bodies[b].name)),
                doc: format!(
                    "Jacobian of body `{}` at its origin, base frame (6×{n}): rows 0–2 map q̇ to \
                     the origin's velocity (m/s), rows 3–5 to the angular velocity (rad/s). The \
                     generalised force of a wrench (f, n) applied at the origin is Jᵀ·(f, n).",
                    m.bodies[b].name
                ),
                inputs: vec![Input::Q],
                outputs: vec![output("jacobian", Shape::Matrix(6, n), rows)],
            });
        }
        kernels
    }

    /// `dyad_pose_NAME` of every dyad: its three joints' centres and its reach margin.
    fn dyad_pose_kernels(&mut self) -> Vec<Kernel> {
        let mut kernels = Vec::new();
        for (d, dyad) in self.m.dyads.iter().enumerate() {
            let mut points = vec3_const(&mut self.g, dyad.from.point).to_vec();
            points.extend(self.dyads[d].tip(&mut self.g));
            points.extend(self.dyads[d].far);
            kernels.push(Kernel {
                name: format!("dyad_pose_{}", identifier(&dyad.name)),
                doc: format!(
                    "Pose of dyad `{}`: `points` (3×3, m, base frame) holds the driven joint's \
                     centre B, the crank tip C and the far joint P; `margin` (1) is its reach \
                     margin (ρ² − k²)/b²: negative where P is out of reach (then C is NaN), 0 at \
                     the fold (crank and distal link aligned), otherwise the squared sine of the \
                     distal link's angle to the plane of the crank and the axis.",
                    dyad.name
                ),
                inputs: vec![Input::Q],
                outputs: vec![
                    output("points", Shape::Matrix(3, 3), points),
                    output("margin", Shape::Vector(1), vec![self.dyads[d].margin]),
                ],
            });
        }
        kernels
    }

    /// L(q), J_r(q) and J̇_r·q̇, each actuator's row from what it drives: a limb's length,
    /// a dyad's crank angle or a coordinate.
    fn actuator_kinematics(&mut self) -> ActuatorKinematics {
        let (m, n) = (self.m, self.m.dof());
        let coordinates = m
            .actuators
            .iter()
            .map(|a| match a.driven {
                Driven::Limb(l) => self.limbs[l].length,
                Driven::Dyad(d) => self.dyads[d].angle,
                Driven::Coordinate(c) => self.k.q[c],
            })
            .collect();
        let g = &mut self.g;
        let mut jacobian = Vec::with_capacity(m.actuators.len() * n);
        for a in &m.actuators {
            match a.driven {
                Driven::Limb(l) => {
                    let (ja, jb) = self.limbs[l].projections(g, &self.frames, n);
                    for (x, y) in jb.into_iter().zip(ja) {
                        jacobian.push(g.sub(x, y));
                    }
                }
                Driven::Dyad(d) => {
                    let dyad = &self.dyads[d];
                    jacobian.extend(dyad.project(g, &self.frames, n, dyad.rate_force));
                }
                Driven::Coordinate(c) => {
                    for j in 0..n {
                        jacobian.push(if j == c { g.one() } else { g.zero() });
                    }
                }
            }
        }
        let zero3 = [g.zero(); 3];
        let bias_motion = self.frames.forward(g, &self.k.qd, None, zero3);
        let rate_times_qd = m
            .actuators
            .iter()
            .map(|a| match a.driven {
                Driven::Limb(l) => {
                    let e = self.limbs[l].end_motion(g, &self.frames, &bias_motion);
                    self.limbs[l].length_bias_acceleration(g, &e)
                }
                Driven::Dyad(d) => self.dyads[d].rate_bias(g, &self.k, &bias_motion),
                Driven::Coordinate(_) => g.zero(),
            })
            .collect();
        ActuatorKinematics {
            coordinates,
            jacobian,
            rate_times_qd,
        }
    }

    /// `inverse_dynamics_regressor`: Y = ∂τ/∂π of the inverse dynamics.
    fn regressor_kernel(&mut self, dynamics: &Dynamics) -> Kernel {
        let n = self.m.dof();
        let parameter_count = dynamics::parameters(self.m).len();
        Kernel {
            name: "inverse_dynamics_regressor".into(),
            doc: format!(
                "The inverse-dynamics regressor Y(q, q̇, q̈) ({n}×{parameter_count}): \
                 τ = M·q̈ + c + G = Y·π, column j the coefficient ∂τ/∂π_j of parameter j \
                 (τ is linear in π). The columns of the parameters that are zero in the spec \
                 are not here: those are structure, not inputs."
            ),
            inputs: vec![Input::Q, Input::Qd, Input::Qdd],
            outputs: vec![output(
                "regressor",
                Shape::Matrix(n, parameter_count),
                regressor(&mut self.g, &dynamics.inverse_dynamics, parameter_count),
            )],
        }
    }
}

/// `body_pose_NAME` of every moving body: its rotation and origin.
fn body_pose_kernels(m: &Mechanism, k: &SymbolicKinematics) -> Vec<Kernel> {
    m.bodies
        .iter()
        .enumerate()
        .skip(1)
        .map(|(b, body)| Kernel {
            name: format!("body_pose_{}", identifier(&body.name)),
            doc: format!(
                "Pose of body `{}`: `rotation` (3×3, base frame ← body frame) and `origin` \
                 (m, base frame).",
                body.name
            ),
            inputs: vec![Input::Q],
            outputs: vec![
                output(
                    "rotation",
                    Shape::Matrix(3, 3),
                    flatten_mat3(&k.rotation[b]),
                ),
                output("origin", Shape::Vector(3), k.origin[b].to_vec()),
            ],
        })
        .collect()
}

/// `limb_pose_NAME` of every length limb: its two ends and its axis.
fn limb_pose_kernels(m: &Mechanism, k: &SymbolicKinematics) -> Vec<Kernel> {
    m.limbs
        .iter()
        .enumerate()
        .map(|(l, limb)| {
            let mut origins = k.limb_from[l].to_vec();
            origins.extend(k.limb_to[l]);
            Kernel {
                name: format!("limb_pose_{}", identifier(&limb.name)),
                doc: format!(
                    "Pose of limb `{}`: `ends` (2×3, m, base frame) holds the lower link's end \
                     (`from`) and the upper link's end (`to`); `axis` is the unit vector from \
                     `from` to `to`. Each link is spin-free and axisymmetric, so its end and the \
                     axis are its whole pose; the centre of mass of the lower link is at \
                     `from + d·axis`, of the upper at `to − d·axis`.",
                    limb.name
                ),
                inputs: vec![Input::Q],
                outputs: vec![
                    output("ends", Shape::Matrix(2, 3), origins),
                    output("axis", Shape::Vector(3), k.limb_axis[l].to_vec()),
                ],
            }
        })
        .collect()
}

/// `actuator_coordinates`, `actuator_jacobian` and `actuator_jacobian_rate_times_qd`.
fn actuator_kernels(m: &Mechanism, a: &ActuatorKinematics) -> Vec<Kernel> {
    let (n, na) = (m.dof(), m.actuators.len());
    vec![
        Kernel {
            name: "actuator_coordinates".into(),
            doc: format!(
                "Actuator coordinates L(q) ({na}), in actuator numbering: limb lengths in m, \
                 dyad crank angles in rad (−π, π], driven joint coordinates in rad or m."
            ),
            inputs: vec![Input::Q],
            outputs: vec![output(
                "coordinates",
                Shape::Vector(na),
                a.coordinates.clone(),
            )],
        },
        Kernel {
            name: "actuator_jacobian".into(),
            doc: format!(
                "Actuator Jacobian J_r(q) = ∂L/∂q ({na}×{n}), row i for actuator #(i+1); the \
                 generalised force of actuator forces f is J_rᵀ·f."
            ),
            inputs: vec![Input::Q],
            outputs: vec![output("jacobian", Shape::Matrix(na, n), a.jacobian.clone())],
        },
        Kernel {
            name: "actuator_jacobian_rate_times_qd".into(),
            doc: format!(
                "Velocity-product term J̇_r(q, q̇)·q̇ ({na}): the actuator accelerations are \
                 L̈ = J_r·q̈ + J̇_r·q̇."
            ),
            inputs: vec![Input::Q, Input::Qd],
            outputs: vec![output("rate", Shape::Vector(na), a.rate_times_qd.clone())],
        },
    ]
}

/// `mass_matrix`, `coriolis_forces`, `gravity_forces` and `inverse_dynamics`.
fn dynamics_kernels(m: &Mechanism, dynamics: &Dynamics) -> Vec<Kernel> {
    let n = m.dof();
    vec![
        Kernel {
            name: "mass_matrix".into(),
            doc: format!(
                "Joint-space mass matrix M(q, π) ({n}×{n}, symmetric positive definite), SI \
                 units of q."
            ),
            inputs: vec![Input::Q, Input::Param],
            outputs: vec![mass_matrix_output(n, dynamics)],
        },
        Kernel {
            name: "coriolis_forces".into(),
            doc: format!("Coriolis and centrifugal forces c(q, q̇, π) = C(q, q̇)·q̇ ({n})."),
            inputs: vec![Input::Q, Input::Qd, Input::Param],
            outputs: vec![output(
                "forces",
                Shape::Vector(n),
                dynamics.coriolis.clone(),
            )],
        },
        Kernel {
            name: "gravity_forces".into(),
            doc: format!("Gravity forces G(q, π) = ∂V/∂q ({n})."),
            inputs: vec![Input::Q, Input::Param],
            outputs: vec![output("forces", Shape::Vector(n), dynamics.gravity.clone())],
        },
        Kernel {
            name: "inverse_dynamics".into(),
            doc: format!(
                "Inverse dynamics τ = M·q̈ + c + G ({n}): the generalised force the actuators \
                 must supply for the motion (q, q̇, q̈)."
            ),
            inputs: vec![Input::Q, Input::Qd, Input::Qdd, Input::Param],
            outputs: vec![output(
                "forces",
                Shape::Vector(n),
                dynamics.inverse_dynamics.clone(),
            )],
        },
    ]
}

/// The `mass_matrix` output (n×n).
fn mass_matrix_output(n: usize, dynamics: &Dynamics) -> Output {
    output(
        "mass_matrix",
        Shape::Matrix(n, n),
        dynamics.mass_matrix.iter().flatten().copied().collect(),
    )
}

/// `dynamics_cycle` and `forward_dynamics_terms`: what a control cycle and a plant step
/// need, each in one pass.
fn combined_kernels(m: &Mechanism, a: &ActuatorKinematics, dynamics: &Dynamics) -> Vec<Kernel> {
    let (n, na) = (m.dof(), m.actuators.len());
    let coordinates = || output("coordinates", Shape::Vector(na), a.coordinates.clone());
    let jacobian = || output("jacobian", Shape::Matrix(na, n), a.jacobian.clone());
    vec![
        Kernel {
            name: "dynamics_cycle".into(),
            doc: format!(
                "The kernel cycle in one pass, sharing every common subexpression: L(q) ({na}), \
                 J_r(q) ({na}×{n}), J̇_r·q̇ ({na}), M(q, π) ({n}×{n}), c(q, q̇, π) ({n}), \
                 G(q, π) ({n}) and τ = M·q̈ + c + G ({n}), each as the kernel of the same name \
                 computes it (τ to rounding: here it is formed from M, c and G). J̇_r·q̇ shares \
                 the velocity pass of c."
            ),
            inputs: vec![Input::Q, Input::Qd, Input::Qdd, Input::Param],
            outputs: vec![
                coordinates(),
                jacobian(),
                output("rate", Shape::Vector(na), a.rate_times_qd.clone()),
                mass_matrix_output(n, dynamics),
                output("coriolis", Shape::Vector(n), dynamics.coriolis.clone()),
                output("gravity", Shape::Vector(n), dynamics.gravity.clone()),
                output(
                    "tau",
                    Shape::Vector(n),
                    dynamics.inverse_dynamics_from_parts.clone(),
                ),
            ],
        },
        Kernel {
            name: "forward_dynamics_terms".into(),
            doc: format!(
                "What forward dynamics needs, in one pass sharing every common subexpression: \
                 L(q) ({na}), J_r(q) ({na}×{n}), M(q, π) ({n}×{n}) as the kernels of the same \
                 name compute them, and the bias c(q, q̇, π) + G(q, π) ({n}) by one Newton–Euler \
                 pass at q̈ = 0 with gravity (equal to c + G to rounding). Then \
                 M·q̈ = J_rᵀ·f + τ_ext − bias."
            ),
            inputs: vec![Input::Q, Input::Qd, Input::Param],
            outputs: vec![
                coordinates(),
                jacobian(),
                mass_matrix_output(n, dynamics),
                output("bias", Shape::Vector(n), dynamics.bias.clone()),
            ],
        },
    ]
}

/// `potential_energy` and `kinetic_energy`.
fn energy_kernels(dynamics: &Dynamics) -> Vec<Kernel> {
    vec![
        Kernel {
            name: "potential_energy".into(),
            doc: "Potential energy V(q, π) of gravity, J (zero where every centre of mass is at \
                  the base origin's height)."
                .into(),
            inputs: vec![Input::Q, Input::Param],
            outputs: vec![output(
                "energy",
                Shape::Scalar,
                vec![dynamics.potential_energy],
            )],
        },
        Kernel {
            name: "kinetic_energy".into(),
            doc: "Kinetic energy T = ½·q̇ᵀ·M·q̇, J.".into(),
            inputs: vec![Input::Q, Input::Qd, Input::Param],
            outputs: vec![output(
                "energy",
                Shape::Scalar,
                vec![dynamics.kinetic_energy],
            )],
        },
    ]
}
