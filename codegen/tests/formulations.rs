//! The recursive dynamics and the limb kernels against an independent oracle: parakin's
//! first derivation (Lagrange's equations in natural coordinates, every term by symbolic
//! differentiation, `oracle/natural.rs`) and the symbolic derivatives of the base-frame
//! limb lengths. Both are evaluated by the interpreter at random states and inertial
//! parameters, on three mechanisms: the reference robot, the MuJoCo check's hexapod (a
//! free platform) and `oracle/general.toml` (skew axes, offsets, two branches, limbs between
//! moving bodies and to the base); and the three dyad mechanisms of `model/specs/`
//! (planar RRR arms, a Delta's RSS arms), whose cranks and distal links the oracle
//! differentiates through the closed-form crank angle.

mod oracle;

use parakin_codegen::derive::dyads::DyadFrame;
use parakin_codegen::derive::dynamics::{all_parameters, parameters};
use parakin_codegen::derive::frames::Frames;
use parakin_codegen::derive::{KernelSet, SymbolicKinematics, kernel_set};
use parakin_codegen::symbolic::{
    Differentiator, Graph, Id, Input, Inputs, Tape, Var, time_derivative,
};
use parakin_model::Mechanism;

/// splitmix64, uniform in [lo, hi).
struct Rng(u64);

impl Rng {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        lo + (hi - lo) * ((z >> 11) as f64 / (1u64 << 53) as f64)
    }
}

/// The oracle's outputs for one mechanism, as tapes over its own graph.
struct Reference {
    mass_matrix: Tape,
    coriolis: Tape,
    gravity: Tape,
    inverse_dynamics: Tape,
    potential: Tape,
    kinetic: Tape,
    coordinates: Tape,
    jacobian: Tape,
    rate: Tape,
}

impl Reference {
    fn new(m: &Mechanism) -> Self {
        let mut g = Graph::new();
        let k = SymbolicKinematics::new(&mut g, m);
        let d = oracle::natural::NaturalDynamics::new(&mut g, m, &k);
        let n = m.dof();
        let mut diffs: Vec<Differentiator> = (0..n)
            .map(|i| {
                Differentiator::new(Var {
                    input: Input::Q,
                    index: i as u16,
                })
            })
            .collect();
        // L of the base-frame limb lengths and of the dyads' closed-form crank angles;
        // J_r = ∂L/∂q and J̇_r·q̇ by differentiation.
        let frames = Frames::new(&mut g, m, &k.q);
        let dyads = DyadFrame::all(&mut g, m, &k, &frames);
        let lengths: Vec<Id> = m
            .actuators
            .iter()
            .map(|a| match a.driven {
                parakin_model::Driven::Limb(l) => k.limb_length[l],
                parakin_model::Driven::Dyad(d) => dyads[d].angle,
                parakin_model::Driven::Coordinate(c) => k.q[c],
            })
            .collect();
        let mut jacobian = Vec::new();
        let mut rate = Vec::new();
        for &l in &lengths {
            let row: Vec<Id> = diffs.iter_mut().map(|d| d.derivative(&mut g, l)).collect();
            let ldot = g.dot(&row, &k.qd);
            rate.push(time_derivative(&mut g, &mut diffs, &k.qd, ldot));
            jacobian.extend(row);
        }
        let tape = |outputs: &[Id]| Tape::new(&g, outputs);
        Self {
            mass_matrix: tape(&d.mass_matrix.concat()),
            coriolis: tape(&d.coriolis),
            gravity: tape(&d.gravity),
            inverse_dynamics: tape(&d.inverse_dynamics),
            potential: tape(&[d.potential_energy]),
            kinetic: tape(&[d.kinetic_energy]),
            coordinates: tape(&lengths),
            jacobian: tape(&jacobian),
            rate: tape(&rate),
        }
    }
}

fn kernel(set: &KernelSet, name: &str) -> Tape {
    let k = set
        .kernel(name)
        .unwrap_or_else(|| panic!("no kernel `{name}`"));
    Tape::new(&set.graph, &k.exprs())
}

/// ‖a − b‖∞ / max(1, ‖b‖∞).
fn error(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    let scale = b.iter().fold(1.0f64, |s, x| s.max(x.abs()));
    let diff = a
        .iter()
        .zip(b)
        .fold(0.0f64, |s, (x, y)| s.max((x - y).abs()));
    diff / scale
}

/// The oracle's π from ours: every parameter of [`all_parameters`] (ours leaves out those
/// that are zero in the spec), and per body (m, h, Σ) with Σ = ½·tr(I)·1 − I the second
/// moment about the origin (ours has the inertia tensor I about the origin); the limb
/// parameters are the same.
fn oracle_parameters(m: &Mechanism, p: &[f64]) -> Vec<f64> {
    let ours = parameters(m);
    assert_eq!(ours.len(), p.len());
    let full: Vec<f64> = all_parameters(m)
        .iter()
        .map(|a| {
            ours.iter()
                .position(|o| o.name == a.name)
                .map_or(0.0, |k| p[k])
        })
        .collect();
    let mut out = full.clone();
    let p = &full;
    let bodies = m.bodies.iter().filter(|b| b.inertia.is_some()).count();
    for b in 0..bodies {
        let i = &p[10 * b + 4..10 * b + 10];
        let half_trace = 0.5 * (i[0] + i[1] + i[2]);
        let sigma = &mut out[10 * b + 4..10 * b + 10];
        for d in 0..3 {
            sigma[d] = half_trace - i[d];
        }
        for o in 3..6 {
            sigma[o] = -i[o];
        }
    }
    out
}

/// Compares every dynamics and limb kernel with the oracle at `samples` random states.
/// Returns the largest error seen per quantity (for the messages).
fn compare(m: &Mechanism, samples: usize, seed: u64) -> Vec<(&'static str, f64)> {
    let set = kernel_set(m);
    let reference = Reference::new(m);
    let nominal: Vec<f64> = set.parameters.iter().map(|p| p.nominal).collect();
    let ours = [
        ("mass_matrix", kernel(&set, "mass_matrix")),
        ("coriolis_forces", kernel(&set, "coriolis_forces")),
        ("gravity_forces", kernel(&set, "gravity_forces")),
        ("inverse_dynamics", kernel(&set, "inverse_dynamics")),
        ("potential_energy", kernel(&set, "potential_energy")),
        ("kinetic_energy", kernel(&set, "kinetic_energy")),
        ("actuator_coordinates", kernel(&set, "actuator_coordinates")),
        ("actuator_jacobian", kernel(&set, "actuator_jacobian")),
        (
            "actuator_jacobian_rate_times_qd",
            kernel(&set, "actuator_jacobian_rate_times_qd"),
        ),
    ];
    let cycle = kernel(&set, "dynamics_cycle");
    let theirs = [
        &reference.mass_matrix,
        &reference.coriolis,
        &reference.gravity,
        &reference.inverse_dynamics,
        &reference.potential,
        &reference.kinetic,
        &reference.coordinates,
        &reference.jacobian,
        &reference.rate,
    ];
    let mut worst: Vec<(&'static str, f64)> = ours.iter().map(|(n, _)| (*n, 0.0)).collect();
    worst.push(("dynamics_cycle", 0.0));
    let mut rng = Rng(seed);
    for sample in 0..samples {
        let q: Vec<f64> = m
            .coordinates
            .iter()
            .map(|c| rng.uniform(c.range[0], c.range[1]))
            .collect();
        let qd: Vec<f64> = q.iter().map(|_| rng.uniform(-0.5, 0.5)).collect();
        let qdd: Vec<f64> = q.iter().map(|_| rng.uniform(-1.0, 1.0)).collect();
        // Nominal π, then π with every entry scaled by U[0.5, 1.5] (any π is allowed: the
        // dynamics is linear in it).
        let p: Vec<f64> = if sample % 2 == 0 {
            nominal.clone()
        } else {
            nominal.iter().map(|x| x * rng.uniform(0.5, 1.5)).collect()
        };
        let po = oracle_parameters(m, &p);
        let ours_in = Inputs {
            q: &q,
            qd: &qd,
            qdd: &qdd,
            params: &p,
        };
        let theirs_in = Inputs {
            params: &po,
            ..ours_in
        };
        let mut outputs = Vec::new();
        for (i, ((name, tape), oracle)) in ours.iter().zip(theirs).enumerate() {
            let a = tape.eval(&ours_in);
            let b = oracle.eval(&theirs_in);
            let e = error(&a, &b);
            assert!(
                e <= 1e-11,
                "{}: {name} differs from the oracle by {e:e} at q = {q:?}, q̇ = {qd:?}, \
                 q̈ = {qdd:?}\nours   {a:?}\noracle {b:?}",
                m.name
            );
            worst[i].1 = worst[i].1.max(e);
            outputs.push(a);
        }
        // The combined kernel: L, J_r, J̇_r·q̇, M, c, G exactly the separate kernels' values
        // (the same expressions), τ = M·q̈ + c + G to rounding.
        let all = cycle.eval(&ours_in);
        let (n, na) = (m.dof(), m.actuators.len());
        let mut at = 0;
        let mut take = |len: usize| {
            let part = all[at..at + len].to_vec();
            at += len;
            part
        };
        let parts = [
            (take(na), &outputs[6]),
            (take(na * n), &outputs[7]),
            (take(na), &outputs[8]),
            (take(n * n), &outputs[0]),
            (take(n), &outputs[1]),
            (take(n), &outputs[2]),
        ];
        for (part, separate) in &parts {
            assert_eq!(part, *separate, "{}: dynamics_cycle differs", m.name);
        }
        let tau = take(n);
        let e = error(&tau, &outputs[3]);
        assert!(
            e <= 1e-12,
            "{}: dynamics_cycle τ differs from inverse_dynamics by {e:e}",
            m.name
        );
        let last = worst.len() - 1;
        worst[last].1 = worst[last].1.max(e);
    }
    worst
}

#[test]
fn reference_robot_matches_the_natural_coordinates_derivation() {
    // 100 random (q, q̇, q̈, π) in the spec's ranges; tolerance ‖ours − oracle‖∞ ≤
    // 1e-11·max(1, ‖oracle‖∞) for every kernel. Measured worst ≈ 1e-14.
    let worst = compare(&parakin_model::reference(), 100, 0x5001);
    println!("{worst:?}");
}

#[test]
fn hexapod_matches_the_natural_coordinates_derivation() {
    // The free-floating platform of the MuJoCo check, 100 random states, same tolerance.
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../model/specs/hexapod.toml");
    let text = std::fs::read_to_string(path).expect("the hexapod spec is readable");
    let m = parakin_model::parse(&text, "hexapod.toml").unwrap_or_else(|e| panic!("{e}"));
    let worst = compare(&m, 100, 0x5002);
    println!("{worst:?}");
}

#[test]
fn general_mechanism_matches_the_natural_coordinates_derivation() {
    // Skew axes, offsets, a prismatic joint mid-chain, two branches, limbs between moving
    // bodies and to the base; 200 random states, same tolerance.
    let text = include_str!("oracle/general.toml");
    let m = parakin_model::parse(text, "general.toml").unwrap_or_else(|e| panic!("{e}"));
    let worst = compare(&m, 200, 0x5003);
    println!("{worst:?}");
}

/// A spec of `model/specs/` by file name.
fn spec(name: &str) -> Mechanism {
    let path = format!("{}/../model/specs/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    parakin_model::parse(&text, name).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn dyad_mechanisms_match_the_natural_coordinates_derivation() {
    for name in [
        "five_bar_redundant.toml",
        "planar_4rrr.toml",
        "delta_redundant.toml",
    ] {
        let m = spec(name);
        assert!(!m.dyads.is_empty(), "{name} has dyads");
        let worst = compare(&m, 40, 0xd1ad);
        eprintln!("{name}: {worst:?}");
    }
}
