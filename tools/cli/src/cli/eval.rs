//! `parakin eval`: the kernels at one state, as JSON.

use super::shared::{CliError, SpecArg, parse_vector};
use crate::limits::{At, LimitScan};
use nalgebra::{DMatrix, DVector};
use parakin_model::names::Names;
use parakin_runtime::distribution::{
    Dims, DistributionError, DistributionSettings, coordination_matrix, minimum_norm_forces,
    non_redundant_forces, synchronous_gain,
};
use parakin_sim::evaluator::{Evaluator, Interpreted, Reference};
use serde_json::{Value, json};

/// Arguments of `parakin eval`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    spec: SpecArg,
    /// Generalised coordinates, comma-separated (default: the spec's home configuration).
    #[arg(long, allow_hyphen_values = true)]
    q: Option<String>,
    /// Generalised velocities, comma-separated (default: zero).
    #[arg(long, allow_hyphen_values = true)]
    qd: Option<String>,
    /// Generalised accelerations, comma-separated (default: zero).
    #[arg(long, allow_hyphen_values = true)]
    qdd: Option<String>,
}

/// A matrix as a JSON array of rows.
pub fn rows(m: &DMatrix<f64>) -> Value {
    Value::Array(
        m.row_iter()
            .map(|r| Value::Array(r.iter().map(|x| json!(x)).collect()))
            .collect(),
    )
}

/// Runs the command.
pub fn run(args: &Args) -> Result<(), CliError> {
    let mechanism = match &args.spec.spec {
        None => parakin_model::reference(),
        Some(_) => args.spec.mechanism()?,
    };
    let evaluator: Box<dyn Evaluator> = match &args.spec.spec {
        None => Box::new(Reference::default()),
        Some(_) => Box::new(Interpreted::new(mechanism.clone())),
    };
    let n = evaluator.dof();
    let q = match &args.q {
        Some(text) => parse_vector("q", text, n)?,
        None => evaluator.home(),
    };
    let qd = match &args.qd {
        Some(text) => parse_vector("qd", text, n)?,
        None => vec![0.0; n],
    };
    let qdd = match &args.qdd {
        Some(text) => parse_vector("qdd", text, n)?,
        None => vec![0.0; n],
    };
    let mut value = evaluate(evaluator.as_ref(), &q, &qd, &qdd)?;
    let scan = limit_scan(&mechanism, &value, &q);
    scan.print();
    if let Value::Object(map) = &mut value {
        map.insert("names".into(), names_json(&Names::of(&mechanism)));
        map.insert("warnings".into(), scan.warnings_json());
    }
    println!("{value}");
    Ok(())
}

/// The planned forces f_r of an evaluation against their limits and its actuator
/// coordinates against their strokes.
fn limit_scan(mechanism: &parakin_model::Mechanism, value: &Value, q: &[f64]) -> LimitScan {
    let numbers = |key: &str| -> Vec<f64> {
        value
            .get(key)
            .and_then(Value::as_array)
            .map(|v| v.iter().filter_map(Value::as_f64).collect())
            .unwrap_or_default()
    };
    let mut scan = LimitScan::new(mechanism, "planned force f_r");
    scan.sample(
        &numbers("f_r"),
        &numbers("actuators"),
        &At {
            t: None,
            q: q.to_vec(),
        },
    );
    scan
}

/// What each entry of the arrays is: `"q"` the coordinates by name, `"actuators"` (and
/// `f_r`, the rows of `J_r`) the actuators by number and name, `"f_nr"` the position
/// actuators, `"redundant"` the force-controlled ones (the columns of `Kc`), with units.
pub fn names_json(names: &Names) -> Value {
    let labels =
        |indices: &[usize]| -> Vec<String> { indices.iter().map(|&i| names.actuator(i)).collect() };
    let (position, redundant): (Vec<usize>, Vec<usize>) = names
        .all()
        .into_iter()
        .partition(|&i| names.actuators.get(i).is_some_and(|a| !a.redundant));
    json!({
        "q": names.coordinates,
        "q_units": names.coordinate_units,
        "actuators": labels(&names.all()),
        "actuator_units": names.actuators.iter().map(|a| a.length_unit).collect::<Vec<_>>(),
        "force_units": names.actuators.iter().map(|a| a.force_unit).collect::<Vec<_>>(),
        "f_nr": labels(&position),
        "redundant": labels(&redundant),
    })
}

/// Everything `parakin eval` reports at one state beside the state itself: matrices are
/// A×N (J_r), N×N (M), N×R (K_c) and R×N (K_sync).
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    /// L(q).
    pub actuators: DVector<f64>,
    /// J_r(q).
    pub jr: DMatrix<f64>,
    /// M(q).
    pub mass: DMatrix<f64>,
    /// c(q, q̇).
    pub coriolis: DVector<f64>,
    /// G(q).
    pub gravity: DVector<f64>,
    /// τ_req = M·q̈ + c + G.
    pub tau_req: DVector<f64>,
    /// f_nr = J_nr⁻ᵀ·τ_req.
    pub f_nr: Vec<f64>,
    /// f_r = J_r·(J_rᵀ·J_r)⁻¹·τ_req.
    pub f_r: Vec<f64>,
    /// K_c = J_d⁻ᵀ·J_Rᵀ.
    pub kc: DMatrix<f64>,
    /// K_sync = (K_cᵀ·We·K_c + Wu)⁻¹·K_cᵀ·We.
    pub ksync: DMatrix<f64>,
}

/// Everything `parakin eval` reports at one state, at the spec's nominal parameters, with
/// We = I and Wu = 1e-3·I for K_sync.
pub fn evaluation(
    e: &dyn Evaluator,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> Result<Evaluation, CliError> {
    let n = e.dof();
    let a = e.actuator_count();
    let params = e.nominal_parameters();
    let actuators = e.actuator_coordinates(q);
    let jr = e.actuator_jacobian(q);
    let jr_rows: Vec<f64> = jr.transpose().as_slice().to_vec();
    let mass = e.mass_matrix(q, &params);
    let coriolis = e.coriolis_forces(q, qd, &params);
    let gravity = e.gravity_forces(q, &params);
    let tau = e.inverse_dynamics(q, qd, qdd, &params);
    let (position, force) = e.role_indices();
    let dims = Dims {
        actuators: a,
        dof: n,
        position: &position,
        force: &force,
    };
    let settings = DistributionSettings::default();
    let failed = |what: &str, err: DistributionError| CliError::Message(format!("{what}: {err}"));
    let mut f_nr = vec![0.0; n];
    non_redundant_forces(&jr_rows, &dims, tau.as_slice(), &settings, &mut f_nr)
        .map_err(|err| failed("f_nr", err))?;
    let mut f_r = vec![0.0; a];
    minimum_norm_forces(&jr_rows, &dims, tau.as_slice(), &settings, &mut f_r)
        .map_err(|err| failed("f_r", err))?;
    let r = force.len();
    let mut kc = vec![0.0; n * r];
    coordination_matrix(&jr_rows, &dims, &settings, &mut kc).map_err(|err| failed("Kc", err))?;
    let mut ksync = vec![0.0; r * n];
    synchronous_gain(&kc, &vec![1.0; n], &vec![1e-3; r], &mut ksync)
        .map_err(|err| failed("Ksync", err))?;
    Ok(Evaluation {
        actuators,
        jr,
        mass,
        coriolis,
        gravity,
        tau_req: tau,
        f_nr,
        f_r,
        kc: DMatrix::from_row_slice(n, r, &kc),
        ksync: DMatrix::from_row_slice(r, n, &ksync),
    })
}

/// [`evaluation`] as the JSON `parakin eval` prints, with the state.
pub fn evaluate(e: &dyn Evaluator, q: &[f64], qd: &[f64], qdd: &[f64]) -> Result<Value, CliError> {
    let v = evaluation(e, q, qd, qdd)?;
    Ok(json!({
        "q": q,
        "qd": qd,
        "qdd": qdd,
        "actuators": v.actuators.as_slice(),
        "J_r": rows(&v.jr),
        "M": rows(&v.mass),
        "c": v.coriolis.as_slice(),
        "G": v.gravity.as_slice(),
        "tau_req": v.tau_req.as_slice(),
        "f_nr": v.f_nr,
        "f_r": v.f_r,
        "Kc": rows(&v.kc),
        "Ksync": rows(&v.ksync),
    }))
}
