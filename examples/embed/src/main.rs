//! The kernels and a controller of `robot.toml` in a program of one's own: the kernel
//! cycle at home (q̇ = q̈ = 0, nominal parameters) and one update of the active internal
//! force controller, printed as one JSON object. Works for any spec: the sizes come from
//! the generated module.

use parakin_kernel::Mechanism;
use parakin_runtime::{
    ControlConfig, Controller, DriveSet, HybridController, KernelCycle, Planner, State, Strategy,
    kernel_cycle,
};
use std::error::Error;
use std::process::ExitCode;

// `pub mod robot { … }`, written by build.rs.
include!(concat!(env!("OUT_DIR"), "/mechanisms.rs"));

use robot::{ACTUATORS as A, DOF as N, PARAMETERS as P, REDUNDANT as R, Robot};

fn main() -> ExitCode {
    match report() {
        Ok(json) => {
            println!("{json}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

/// The kernel cycle at home and one controller update, as one JSON object.
fn report() -> Result<String, Box<dyn Error>> {
    let planner = Planner::<Robot, N, A, P, R>::new()?;
    let home = State::at_rest(Robot::HOME);

    // L, J_r, J̇_r·q̇, M, c, G, τ_req, f_nr, f_r, K_c and K_sync in one allocation-free call.
    let mut cycle = KernelCycle::<N, A, R>::zeros();
    kernel_cycle(&planner, &home, &mut cycle)?;

    // One period of the active internal force controller, its sensors reading the plan.
    let drives = DriveSet::of::<Robot, N, P>()?;
    let mut controller = HybridController::<N, A, R>::new(
        Strategy::ActiveInternalForce,
        ControlConfig::default(),
        &drives,
        &Robot::ROLES,
    )?;
    let plan = planner.plan(&home)?;
    let measurement = plan.ideal_measurement(&drives, 0.0);
    let torques = controller.update(&plan, &measurement, 1e-3);

    let fields = [
        ("name", format!("\"{}\"", Robot::NAME)),
        ("q", vector(&home.q)),
        ("actuators", vector(&cycle.l)),
        ("J_r", matrix(&cycle.jr)),
        ("M", matrix(&cycle.m)),
        ("f_r", vector(&cycle.f_r)),
        ("Ksync", matrix(&cycle.ksync)),
        ("controller_torques", vector(&torques)),
    ];
    let body: Vec<String> = fields
        .iter()
        .map(|(key, value)| format!("\"{key}\":{value}"))
        .collect();
    Ok(format!("{{{}}}", body.join(",")))
}

/// A JSON number: Rust's shortest round-trip decimal form; `null` where not finite.
fn number(x: f64) -> String {
    if x.is_finite() {
        format!("{x:?}")
    } else {
        "null".to_string()
    }
}

fn vector(v: &[f64]) -> String {
    let items: Vec<String> = v.iter().map(|&x| number(x)).collect();
    format!("[{}]", items.join(","))
}

fn matrix<const C: usize>(rows: &[[f64; C]]) -> String {
    let items: Vec<String> = rows.iter().map(|r| vector(r)).collect();
    format!("[{}]", items.join(","))
}
