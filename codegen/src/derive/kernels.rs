//! The kernel set of a mechanism: every function the generated crate exposes, as named
//! outputs over one shared expression graph.

use super::dyads::DyadFrame;
use super::dynamics::{self, Dynamics, Parameter};
use super::frames::Frames;
use super::kinematics::Kinematics;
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

/// Builds the kernel set of a mechanism.
pub fn kernel_set(m: &Mechanism) -> KernelSet {
    let mut g = Graph::new();
    let n = m.dof();
    let na = m.actuators.len();
    let k = Kinematics::new(&mut g, m);
    let mut diffs: Vec<Differentiator> = (0..n)
        .map(|i| {
            Differentiator::new(Var {
                input: Input::Q,
                index: i as u16,
            })
        })
        .collect();
    let mut kernels = Vec::new();
    let frames = Frames::new(&mut g, m, &k.q);
    let limbs = LimbFrame::all(&mut g, m, &k, &frames);
    let dyads = DyadFrame::all(&mut g, m, &k, &frames);
    let actuator_coordinates: Vec<Id> = m
        .actuators
        .iter()
        .map(|a| match a.driven {
            Driven::Limb(l) => limbs[l].length,
            Driven::Dyad(d) => dyads[d].angle,
            Driven::Coordinate(c) => k.q[c],
        })
        .collect();

    for (b, body) in m.bodies.iter().enumerate().skip(1) {
        kernels.push(Kernel {
            name: format!("body_pose_{}", identifier(&body.name)),
            doc: format!(
                "Pose of body `{}`: `rotation` (3×3, base frame ← body frame) and `origin` \
                 (m, base frame).",
                body.name
            ),
            inputs: vec![Input::Q],
            outputs: vec![
                Output {
                    name: "rotation".into(),
                    shape: Shape::Matrix(3, 3),
                    exprs: flatten_mat3(&k.rotation[b]),
                },
                Output {
                    name: "origin".into(),
                    shape: Shape::Vector(3),
                    exprs: k.origin[b].to_vec(),
                },
            ],
        });
    }
    for b in 1..m.bodies.len() {
        let jp = jacobian(&mut g, &mut diffs, &k.origin[b]);
        let mut rows = jp;
        for i in 0..3 {
            for c in 0..n {
                rows.push(k.angular_jacobian[b][c][i]);
            }
        }
        kernels.push(Kernel {
            name: format!("body_jacobian_{}", identifier(&m.bodies[b].name)),
            doc: format!(
                "Jacobian of body `{}` at its origin, base frame (6×{n}): rows 0–2 map q̇ to the \
                 origin's velocity (m/s), rows 3–5 to the angular velocity (rad/s). The \
                 generalised force of a wrench (f, n) applied at the origin is Jᵀ·(f, n).",
                m.bodies[b].name
            ),
            inputs: vec![Input::Q],
            outputs: vec![Output {
                name: "jacobian".into(),
                shape: Shape::Matrix(6, n),
                exprs: rows,
            }],
        });
    }
    for (l, limb) in m.limbs.iter().enumerate() {
        let mut origins = k.limb_from[l].to_vec();
        origins.extend(k.limb_to[l]);
        kernels.push(Kernel {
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
                Output {
                    name: "ends".into(),
                    shape: Shape::Matrix(2, 3),
                    exprs: origins,
                },
                Output {
                    name: "axis".into(),
                    shape: Shape::Vector(3),
                    exprs: k.limb_axis[l].to_vec(),
                },
            ],
        });
    }

    for (d, dyad) in m.dyads.iter().enumerate() {
        let mut points = vec3_const(&mut g, dyad.from.point).to_vec();
        points.extend(dyads[d].tip(&mut g));
        points.extend(dyads[d].far);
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
                Output {
                    name: "points".into(),
                    shape: Shape::Matrix(3, 3),
                    exprs: points,
                },
                Output {
                    name: "margin".into(),
                    shape: Shape::Vector(1),
                    exprs: vec![dyads[d].margin],
                },
            ],
        });
    }

    kernels.push(Kernel {
        name: "actuator_coordinates".into(),
        doc: format!(
            "Actuator coordinates L(q) ({na}), in actuator numbering: limb lengths in m, \
             dyad crank angles in rad (−π, π], driven joint coordinates in rad or m."
        ),
        inputs: vec![Input::Q],
        outputs: vec![Output {
            name: "coordinates".into(),
            shape: Shape::Vector(na),
            exprs: actuator_coordinates.clone(),
        }],
    });
    let mut jr = Vec::with_capacity(na * n);
    for a in &m.actuators {
        match a.driven {
            Driven::Limb(l) => {
                let (ja, jb) = limbs[l].projections(&mut g, &frames, n);
                for (x, y) in jb.into_iter().zip(ja) {
                    jr.push(g.sub(x, y));
                }
            }
            Driven::Dyad(d) => {
                let row = dyads[d].project(&mut g, &frames, n, dyads[d].rate_force);
                jr.extend(row);
            }
            Driven::Coordinate(c) => {
                for j in 0..n {
                    jr.push(if j == c { g.one() } else { g.zero() });
                }
            }
        }
    }

    kernels.push(Kernel {
        name: "actuator_jacobian".into(),
        doc: format!(
            "Actuator Jacobian J_r(q) = ∂L/∂q ({na}×{n}), row i for actuator #(i+1); the \
             generalised force of actuator forces f is J_rᵀ·f."
        ),
        inputs: vec![Input::Q],
        outputs: vec![Output {
            name: "jacobian".into(),
            shape: Shape::Matrix(na, n),
            exprs: jr.clone(),
        }],
    });
    let zero3 = [g.zero(); 3];
    let bias_motion = frames.forward(&mut g, &k.qd, None, zero3);
    let jdot_qd: Vec<Id> = m
        .actuators
        .iter()
        .map(|a| match a.driven {
            Driven::Limb(l) => {
                let e = limbs[l].end_motion(&mut g, &frames, &bias_motion);
                limbs[l].length_bias_acceleration(&mut g, &e)
            }
            Driven::Dyad(d) => dyads[d].rate_bias(&mut g, &k, &bias_motion),
            Driven::Coordinate(_) => g.zero(),
        })
        .collect();
    kernels.push(Kernel {
        name: "actuator_jacobian_rate_times_qd".into(),
        doc: format!(
            "Velocity-product term J̇_r(q, q̇)·q̇ ({na}): the actuator accelerations are \
             L̈ = J_r·q̈ + J̇_r·q̇."
        ),
        inputs: vec![Input::Q, Input::Qd],
        outputs: vec![Output {
            name: "rate".into(),
            shape: Shape::Vector(na),
            exprs: jdot_qd,
        }],
    });

    let dynamics = Dynamics::new(&mut g, m, &k, &frames, &limbs, &dyads);
    kernels.push(Kernel {
        name: "mass_matrix".into(),
        doc: format!(
            "Joint-space mass matrix M(q, π) ({n}×{n}, symmetric positive definite), SI units \
             of q."
        ),
        inputs: vec![Input::Q, Input::Param],
        outputs: vec![Output {
            name: "mass_matrix".into(),
            shape: Shape::Matrix(n, n),
            exprs: dynamics.mass_matrix.iter().flatten().copied().collect(),
        }],
    });
    kernels.push(Kernel {
        name: "coriolis_forces".into(),
        doc: format!("Coriolis and centrifugal forces c(q, q̇, π) = C(q, q̇)·q̇ ({n})."),
        inputs: vec![Input::Q, Input::Qd, Input::Param],
        outputs: vec![Output {
            name: "forces".into(),
            shape: Shape::Vector(n),
            exprs: dynamics.coriolis.clone(),
        }],
    });
    kernels.push(Kernel {
        name: "gravity_forces".into(),
        doc: format!("Gravity forces G(q, π) = ∂V/∂q ({n})."),
        inputs: vec![Input::Q, Input::Param],
        outputs: vec![Output {
            name: "forces".into(),
            shape: Shape::Vector(n),
            exprs: dynamics.gravity.clone(),
        }],
    });
    kernels.push(Kernel {
        name: "inverse_dynamics".into(),
        doc: format!(
            "Inverse dynamics τ = M·q̈ + c + G ({n}): the generalised force the actuators must \
             supply for the motion (q, q̇, q̈)."
        ),
        inputs: vec![Input::Q, Input::Qd, Input::Qdd, Input::Param],
        outputs: vec![Output {
            name: "forces".into(),
            shape: Shape::Vector(n),
            exprs: dynamics.inverse_dynamics.clone(),
        }],
    });
    let parameter_count = dynamics::parameters(m).len();
    kernels.push(Kernel {
        name: "inverse_dynamics_regressor".into(),
        doc: format!(
            "The inverse-dynamics regressor Y(q, q̇, q̈) ({n}×{parameter_count}): \
             τ = M·q̈ + c + G = Y·π, column j the coefficient ∂τ/∂π_j of parameter j \
             (τ is linear in π). The columns of the parameters that are zero in the spec are \
             not here: those are structure, not inputs."
        ),
        inputs: vec![Input::Q, Input::Qd, Input::Qdd],
        outputs: vec![Output {
            name: "regressor".into(),
            shape: Shape::Matrix(n, parameter_count),
            exprs: regressor(&mut g, &dynamics.inverse_dynamics, parameter_count),
        }],
    });
    kernels.push(Kernel {
        name: "dynamics_cycle".into(),
        doc: format!(
            "The kernel cycle in one pass, sharing every common subexpression: L(q) ({na}), \
             J_r(q) ({na}×{n}), M(q, π) ({n}×{n}), c(q, q̇, π) ({n}), G(q, π) ({n}) and \
             τ = M·q̈ + c + G ({n}), each as the kernel of the same name computes it (τ to \
             rounding: here it is formed from M, c and G)."
        ),
        inputs: vec![Input::Q, Input::Qd, Input::Qdd, Input::Param],
        outputs: vec![
            Output {
                name: "coordinates".into(),
                shape: Shape::Vector(na),
                exprs: actuator_coordinates.clone(),
            },
            Output {
                name: "jacobian".into(),
                shape: Shape::Matrix(na, n),
                exprs: jr.clone(),
            },
            Output {
                name: "mass_matrix".into(),
                shape: Shape::Matrix(n, n),
                exprs: dynamics.mass_matrix.iter().flatten().copied().collect(),
            },
            Output {
                name: "coriolis".into(),
                shape: Shape::Vector(n),
                exprs: dynamics.coriolis.clone(),
            },
            Output {
                name: "gravity".into(),
                shape: Shape::Vector(n),
                exprs: dynamics.gravity.clone(),
            },
            Output {
                name: "tau".into(),
                shape: Shape::Vector(n),
                exprs: dynamics.inverse_dynamics_from_parts.clone(),
            },
        ],
    });
    kernels.push(Kernel {
        name: "forward_dynamics_terms".into(),
        doc: format!(
            "What forward dynamics needs, in one pass sharing every common subexpression: \
             L(q) ({na}), J_r(q) ({na}×{n}), M(q, π) ({n}×{n}) as the kernels of the same name \
             compute them, and the bias c(q, q̇, π) + G(q, π) ({n}) by one Newton–Euler pass at \
             q̈ = 0 with gravity (equal to c + G to rounding). Then \
             M·q̈ = J_rᵀ·f + τ_ext − bias."
        ),
        inputs: vec![Input::Q, Input::Qd, Input::Param],
        outputs: vec![
            Output {
                name: "coordinates".into(),
                shape: Shape::Vector(na),
                exprs: actuator_coordinates.clone(),
            },
            Output {
                name: "jacobian".into(),
                shape: Shape::Matrix(na, n),
                exprs: jr.clone(),
            },
            Output {
                name: "mass_matrix".into(),
                shape: Shape::Matrix(n, n),
                exprs: dynamics.mass_matrix.iter().flatten().copied().collect(),
            },
            Output {
                name: "bias".into(),
                shape: Shape::Vector(n),
                exprs: dynamics.bias.clone(),
            },
        ],
    });
    kernels.push(Kernel {
        name: "potential_energy".into(),
        doc: "Potential energy V(q, π) of gravity, J (zero where every centre of mass is at \
              the base origin's height)."
            .into(),
        inputs: vec![Input::Q, Input::Param],
        outputs: vec![Output {
            name: "energy".into(),
            shape: Shape::Scalar,
            exprs: vec![dynamics.potential_energy],
        }],
    });
    kernels.push(Kernel {
        name: "kinetic_energy".into(),
        doc: "Kinetic energy T = ½·q̇ᵀ·M·q̇, J.".into(),
        inputs: vec![Input::Q, Input::Qd, Input::Param],
        outputs: vec![Output {
            name: "energy".into(),
            shape: Shape::Scalar,
            exprs: vec![dynamics.kinetic_energy],
        }],
    });
    KernelSet {
        graph: g,
        kernels,
        parameters: dynamics::parameters(m),
    }
}
