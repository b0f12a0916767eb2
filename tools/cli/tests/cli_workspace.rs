//! `parakin workspace`: the CSV's shape, its values at home against `parakin eval`, a tight
//! `stroke` cutting a slice, an interpreted spec, the same output on 1 and 2 threads, and
//! the exits on bad input.

use nalgebra::DMatrix;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn parakin(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_parakin"))
        .args(args)
        .output()
        .expect("run parakin")
}

fn spec(relative: &str) -> String {
    format!("{}/../../{relative}", env!("CARGO_MANIFEST_DIR"))
}

/// A fresh, empty folder for one test.
fn scratch(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("parakin-workspace-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch folder");
    dir
}

/// Runs `parakin workspace ARGS --out DIR` and returns the CSV's rows as maps of column
/// to text, after checking the run succeeded.
fn workspace(dir: &Path, args: &[&str]) -> Vec<Vec<(String, String)>> {
    let out_dir = dir.to_string_lossy().to_string();
    let mut all = vec!["workspace", "--out", &out_dir];
    all.extend(args);
    let out = parakin(&all);
    assert!(
        out.status.success(),
        "parakin {all:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(dir.join("workspace.csv")).expect("the CSV");
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .expect("a header")
        .split(',')
        .map(String::from)
        .collect();
    lines
        .map(|l| {
            let cells: Vec<&str> = l.split(',').collect();
            assert_eq!(cells.len(), header.len(), "row `{l}`");
            header
                .iter()
                .cloned()
                .zip(cells.iter().map(|c| c.to_string()))
                .collect()
        })
        .collect()
}

fn get<'a>(row: &'a [(String, String)], column: &str) -> &'a str {
    row.iter()
        .find(|(c, _)| c == column)
        .map(|(_, v)| v.as_str())
        .unwrap_or_else(|| panic!("no column {column}"))
}

fn number(row: &[(String, String)], column: &str) -> f64 {
    let text = get(row, column);
    text.parse()
        .unwrap_or_else(|_| panic!("{column} = `{text}` is not a number"))
}

fn matrix(v: &Value) -> DMatrix<f64> {
    let rows: Vec<Vec<f64>> = v
        .as_array()
        .expect("rows")
        .iter()
        .map(|r| {
            r.as_array()
                .expect("a row")
                .iter()
                .map(|x| x.as_f64().expect("a number"))
                .collect()
        })
        .collect();
    DMatrix::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

/// (σ_min, σ_max / σ_min).
fn conditioning(m: &DMatrix<f64>) -> (f64, f64) {
    let s = m.clone().singular_values();
    (s.min(), s.max() / s.min())
}

fn close(a: f64, b: f64, tolerance: f64, what: &str) {
    assert!(
        (a - b).abs() <= tolerance * b.abs().max(1.0),
        "{what}: {a} against {b}"
    );
}

#[test]
fn the_csv_has_a_row_per_point_and_home_matches_eval() {
    let dir = scratch("home");
    let rows = workspace(&dir, &["--pair", "beta,phi", "--grid", "5"]);
    assert_eq!(rows.len(), 25);
    let header = std::fs::read_to_string(dir.join("workspace.csv")).expect("csv");
    assert!(header.starts_with(
        "first,second,first_value,second_value,reachable,why_not,sigma_min_J_nr,\
         condition_J_nr,sigma_min_J_r,condition_J_r,max_force,max_force_actuator,\
         force_utilisation\n"
    ));
    assert!(dir.join("beta_phi.png").is_file());
    // x (beta) fastest over [-0.2, 0.2], then y (phi).
    assert_eq!(get(&rows[1], "first_value"), "-0.1");
    assert_eq!(get(&rows[1], "second_value"), "-0.2");
    assert_eq!(get(&rows[5], "second_value"), "-0.1");
    assert!(
        rows.iter()
            .all(|r| get(r, "first") == "beta" && get(r, "second") == "phi")
    );
    assert!(
        rows.iter()
            .all(|r| get(r, "reachable") == "true" && get(r, "why_not").is_empty())
    );

    // Home is the middle point (beta = phi = 0, the others at home).
    let home = &rows[12];
    assert_eq!(
        (get(home, "first_value"), get(home, "second_value")),
        ("0", "0")
    );
    let eval = parakin(&["eval"]);
    assert!(eval.status.success());
    let v: Value = serde_json::from_slice(&eval.stdout).expect("JSON");
    let jr = matrix(&v["J_r"]);
    // The reference robot's position actuators are #1–5.
    let jnr = jr.rows(0, 5).into_owned();
    let (s_nr, c_nr) = conditioning(&jnr);
    let (s_r, c_r) = conditioning(&jr);
    // The same J_r through JSON's exact floats and the same SVD: equal to rounding.
    close(number(home, "sigma_min_J_nr"), s_nr, 1e-12, "σ_min(J_nr)");
    close(number(home, "condition_J_nr"), c_nr, 1e-12, "cond(J_nr)");
    close(number(home, "sigma_min_J_r"), s_r, 1e-12, "σ_min(J_r)");
    close(number(home, "condition_J_r"), c_r, 1e-12, "cond(J_r)");
    // At rest τ_req = G, so eval's f_r is the holding force (no payload); eval's τ comes
    // through inverse_dynamics, the map's through gravity_forces: equal to 1e-9 relative.
    let f_r: Vec<f64> = v["f_r"]
        .as_array()
        .expect("f_r")
        .iter()
        .map(|x| x.as_f64().expect("a number"))
        .collect();
    let (k, max) = f_r
        .iter()
        .enumerate()
        .map(|(i, f)| (i, f.abs()))
        .fold((0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
    close(number(home, "max_force"), max, 1e-9, "max |f_r|");
    assert_eq!(get(home, "max_force_actuator"), (k + 1).to_string());
    std::fs::remove_dir_all(&dir).expect("cleanup");
}

#[test]
fn a_payload_needs_more_force() {
    let dir = scratch("payload");
    let light = workspace(&dir, &["--pair", "beta,phi", "--grid", "3"]);
    let heavy = workspace(
        &dir,
        &["--pair", "beta,phi", "--grid", "3", "--payload", "20"],
    );
    for (l, h) in light.iter().zip(&heavy) {
        assert_eq!(get(l, "sigma_min_J_nr"), get(h, "sigma_min_J_nr"));
        assert!(number(h, "max_force") > number(l, "max_force") + 10.0);
    }
    std::fs::remove_dir_all(&dir).expect("cleanup");
}

/// The embed example's robot with `stroke` added to actuator #1 (leg1, 0.4817 m at home).
fn tight_spec(dir: &Path, stroke: &str) -> String {
    let text = std::fs::read_to_string(spec("examples/embed/robot.toml")).expect("robot.toml");
    let anchor = "limb = \"leg1\"\nrole = \"position\"\nlimit = 500\ndrive = \"screw\"";
    assert_eq!(text.matches(anchor).count(), 1);
    let edited = text.replacen(anchor, &format!("{anchor}\nstroke = {stroke}"), 1);
    let path = dir.join("tight.toml");
    std::fs::write(&path, edited).expect("write spec");
    path.to_string_lossy().to_string()
}

#[test]
fn an_interpreted_spec_is_mapped_and_a_tight_stroke_cuts_it() {
    let dir = scratch("embed");
    let robot = spec("examples/embed/robot.toml");
    let free = workspace(&dir, &["--spec", &robot, "--grid", "11"]);
    // Three coordinates: every pair, 3 slices of 11×11.
    assert_eq!(free.len(), 3 * 121);
    for png in ["x_y.png", "x_phi.png", "y_phi.png"] {
        assert!(dir.join(png).is_file(), "{png}");
    }
    assert!(free.iter().all(|r| get(r, "reachable") == "true"));

    let tight = tight_spec(&dir, "[0.45, 0.50]");
    let cut = workspace(&dir, &["--spec", &tight, "--grid", "11"]);
    assert_eq!(cut.len(), free.len());
    let blocked: Vec<_> = cut
        .iter()
        .filter(|r| get(r, "reachable") == "false")
        .collect();
    assert!(
        !blocked.is_empty() && blocked.len() < cut.len(),
        "{} blocked",
        blocked.len()
    );
    assert!(blocked.iter().all(|r| get(r, "why_not") == "stroke#1"));
    // The stroke changes reachability only: the other columns are the same.
    for (f, c) in free.iter().zip(&cut) {
        assert_eq!(get(f, "sigma_min_J_r"), get(c, "sigma_min_J_r"));
        assert_eq!(get(f, "max_force"), get(c, "max_force"));
    }
    std::fs::remove_dir_all(&dir).expect("cleanup");
}

#[test]
fn one_and_two_threads_write_the_same_files() {
    let (one, two) = (scratch("threads1"), scratch("threads2"));
    let args = ["--grid", "21", "--payload", "5"];
    let a = workspace(&one, &[&args[..], &["--threads", "1"]].concat());
    let b = workspace(&two, &[&args[..], &["--threads", "2"]].concat());
    assert_eq!(a.len(), 10 * 441);
    assert_eq!(a, b);
    for name in ["workspace.csv", "beta_phi.png", "psi_theta.png"] {
        let read = |d: &Path| std::fs::read(d.join(name)).expect("output");
        assert!(read(&one) == read(&two), "{name} differs");
    }
    std::fs::remove_dir_all(&one).expect("cleanup");
    std::fs::remove_dir_all(&two).expect("cleanup");
}

#[test]
fn bad_input_exits_with_2_and_a_message() {
    let dir = scratch("bad");
    let out_dir = dir.to_string_lossy().to_string();
    let tight = tight_spec(&dir, "[0.49, 0.50]");
    let cases: [(&[&str], &str); 7] = [
        (&["--grid", "1"], "--grid must be 2 to 1000"),
        (&["--grid", "-4"], "--grid must be 2 to 1000"),
        (
            &["--payload", "-1"],
            "--payload must be a mass of 0 kg or more",
        ),
        (
            &["--payload", "nan"],
            "--payload must be a mass of 0 kg or more",
        ),
        (&["--body", "wheel"], "no body `wheel`"),
        (&["--pair", "beta,beta"], "two different coordinates"),
        (
            &["--spec", &tight, "--grid", "3"],
            "home is outside the stroke of actuator #1 `leg1`",
        ),
    ];
    for (args, message) in cases {
        let mut all = vec!["workspace", "--out", &out_dir];
        all.extend(args);
        let out = parakin(&all);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(message), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
        assert!(out.stdout.is_empty(), "{args:?} printed a summary");
    }
    // Nothing was written by the failed runs.
    assert!(!dir.join("workspace.csv").exists());
    std::fs::remove_dir_all(&dir).expect("cleanup");
}

/// A payload no drive can hold: the slice has no reachable point. The run says why with
/// numbers — the point closest to every limit, its actuator, force and limit — and still
/// writes the CSV and the figure, so that the user sees it; it exits with 2.
#[test]
fn a_slice_without_a_reachable_point_is_explained_and_still_written() {
    let dir = scratch("empty");
    let out_dir = dir.to_string_lossy().to_string();
    let out = parakin(&[
        "workspace",
        "--out",
        &out_dir,
        "--pair",
        "beta,phi",
        "--grid",
        "3",
        "--payload",
        "1e6",
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("no reachable point in slice beta × phi (9 points: 9 over a force limit); its point closest to every limit, beta = "),
        "{stderr}"
    );
    assert!(stderr.contains("against its limit 1000 N"), "{stderr}");
    assert!(
        stderr.contains("warning: holding still at home needs more than a limit: actuator #"),
        "{stderr}"
    );
    assert!(dir.join("workspace.csv").is_file());
    assert!(dir.join("beta_phi.png").is_file());
    std::fs::remove_dir_all(&dir).expect("cleanup");
}
