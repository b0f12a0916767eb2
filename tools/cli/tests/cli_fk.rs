//! `parakin fk`: round trips through `parakin eval`'s actuator coordinates, compiled and
//! interpreted (`--spec`), and the exits on bad input.

use serde_json::Value;
use std::process::{Command, Output};

fn parakin(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_parakin"))
        .args(args)
        .output()
        .expect("run parakin")
}

fn json(out: &Output) -> Value {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("not JSON ({e}):\n{}", String::from_utf8_lossy(&out.stdout)))
}

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap_or_else(|| panic!("not an array: {v}"))
        .iter()
        .map(|x| x.as_f64().expect("a number"))
        .collect()
}

/// Comma-separated, with Rust's shortest round-trip formatting (no digits lost).
fn list(values: &[f64]) -> String {
    values
        .iter()
        .map(|x| format!("{x:?}"))
        .collect::<Vec<_>>()
        .join(",")
}

fn spec(relative: &str) -> String {
    format!("{}/../../{relative}", env!("CARGO_MANIFEST_DIR"))
}

/// `parakin eval [--spec]` at q, its actuator coordinates, then `parakin fk` from
/// `guess` (home when `None`): the recovered q must be q to 1e-9 (rad or m).
fn round_trip(spec: Option<&str>, q: &[f64], guess: Option<&[f64]>) -> Value {
    let spec_args: Vec<&str> = spec.map_or(vec![], |s| vec!["--spec", s]);
    let q_text = list(q);
    let mut eval_args = vec!["eval", "--q", &q_text];
    eval_args.extend(&spec_args);
    let actuators = list(&numbers(&json(&parakin(&eval_args))["actuators"]));
    let mut fk_args = vec!["fk", "--actuators", &actuators];
    fk_args.extend(&spec_args);
    let guess_text = guess.map(list);
    if let Some(g) = &guess_text {
        fk_args.extend(["--guess", g]);
    }
    let v = json(&parakin(&fk_args));
    let solved = numbers(&v["q"]);
    assert_eq!(solved.len(), q.len());
    for (i, (a, b)) in solved.iter().zip(q).enumerate() {
        assert!(
            (a - b).abs() <= 1e-9,
            "{spec:?}: q{} = {a}, expected {b}",
            i + 1
        );
    }
    let residual = v["residual"].as_f64().expect("residual");
    assert!((0.0..=1e-10).contains(&residual), "residual {residual}");
    assert!(v["iterations"].as_u64().is_some_and(|k| k >= 1));
    assert_eq!(v["converged"], true);
    v
}

#[test]
fn the_reference_robot_round_trips_through_eval() {
    let q = [0.05, -0.1, 0.31, 0.08, 0.12];
    round_trip(None, &q, None);
    // From the previous 1 ms period's q it takes fewer steps than from home.
    let v = round_trip(None, &q, Some(&[0.0505, -0.1004, 0.3101, 0.0797, 0.1196]));
    assert!(v["iterations"].as_u64().is_some_and(|k| k <= 4), "{v}");
}

#[test]
fn any_spec_round_trips_interpreted() {
    round_trip(
        Some(&spec("examples/embed/robot.toml")),
        &[0.02, -0.03, 0.1],
        None,
    );
    round_trip(
        Some(&spec("model/specs/hexapod.toml")),
        &[0.03, -0.04, 0.52, 0.08, -0.07, 0.15],
        None,
    );
}

/// Exit code 2, a message on stderr that contains `message`, nothing on stdout, no panic.
fn refused(args: &[&str], message: &str) {
    let out = parakin(args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
    assert!(stderr.contains(message), "{args:?}: {stderr}");
    assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    assert!(out.stdout.is_empty(), "{args:?}");
}

/// The reference robot's L at q = (0.05, −0.1, 0.31, 0.08, 0.12), from `parakin eval`.
fn reference_coordinates() -> Vec<f64> {
    numbers(&json(&parakin(&["eval", "--q", "0.05,-0.1,0.31,0.08,0.12"]))["actuators"])
}

#[test]
fn bad_input_exits_2_with_a_message() {
    refused(
        &["fk", "--actuators", "0.3,0.3"],
        "needs 7 comma-separated values, got 2",
    );
    refused(
        &["fk", "--actuators", "0.39,0.39,0.32,0.32,0,0.59,zero"],
        "value 7 (`zero`) is not a number",
    );
    refused(
        &["fk", "--actuators", "0.39,0.39,0.32,0.32,0,0.59,inf"],
        "is not finite",
    );
    let l = list(&reference_coordinates());
    refused(
        &["fk", "--actuators", &l, "--guess", "0,0"],
        "--guess needs 5",
    );
    refused(
        &["fk", "--actuators", &l, "--max-iterations", "1"],
        "did not converge in 1 iterations",
    );
}

#[test]
fn a_redundant_actuator_off_by_1_mm_is_inconsistent() {
    // Actuators #6 and #7 are the reference robot's force-controlled (redundant) ones.
    let mut l = reference_coordinates();
    l[6] += 1e-3;
    refused(
        &["fk", "--actuators", &list(&l)],
        "inconsistent actuator coordinates",
    );
}

#[test]
fn a_mechanism_whose_actuators_do_not_determine_q_is_singular() {
    // The oracle's test mechanism: 10 actuators that leave J_r rank-deficient. Its L at home
    // from the interpreter (the command line refuses the spec, located at its coordinates:
    // J_nr is singular at home).
    use parakin_sim::evaluator::{Evaluator, Interpreted};
    let path = spec("codegen/tests/oracle/general.toml");
    let mechanism = parakin_model::load(std::path::Path::new(&path)).expect("the oracle's spec");
    let interpreted = Interpreted::new(mechanism);
    let l = interpreted.actuator_coordinates(&interpreted.home());
    refused(
        &["fk", "--spec", &path, "--actuators", &list(l.as_slice())],
        "error: the home configuration is singular: J_nr",
    );
}
