//! `parakin swing`: the CSV of the inverse dynamics along the reference swing, its plot, and
//! its refusals.

use std::path::PathBuf;
use std::process::{Command, Output};

const HEADER: &str = "t,q1,q2,q3,q4,q5,L1,L2,L3,L4,L5,L6,L7,f_nr1,f_nr2,f_nr3,f_nr4,f_nr5,\
                      f_r1,f_r2,f_r3,f_r4,f_r5,f_r6,f_r7";

/// The reference robot's actuator coordinates at home (reference-mechanism.md).
const HOME_L: [f64; 7] = [
    0.391075, 0.391075, 0.319567, 0.319567, 0.0, 0.593430, 0.593430,
];

fn parakin(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_parakin"))
        .args(args)
        .output()
        .expect("run parakin")
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("parakin-cli-swing-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// Header and rows of the CSV on stdout.
fn table(out: &Output) -> (String, Vec<Vec<f64>>) {
    let text = String::from_utf8(out.stdout.clone()).expect("utf-8");
    let mut lines = text.lines();
    let header = lines.next().expect("header").to_string();
    let rows = lines
        .map(|l| {
            l.split(',')
                .map(|v| {
                    v.parse::<f64>()
                        .unwrap_or_else(|_| panic!("`{v}` in `{l}`"))
                })
                .collect()
        })
        .collect();
    (header, rows)
}

#[test]
fn one_cycle_at_one_second() {
    let out = parakin(&["swing", "--dt", "1"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (header, rows) = table(&out);
    assert_eq!(header, HEADER);
    assert_eq!(rows.len(), 17);
    for (k, row) in rows.iter().enumerate() {
        assert_eq!(row.len(), 25, "row {k}");
        assert_eq!(row[0], k as f64, "t of row {k}");
        assert!(row.iter().all(|v| v.is_finite()), "row {k}: {row:?}");
    }
    // t = 0: home, q = (0, 0, 0.3, 0, 0), L as documented.
    let first = &rows[0];
    assert_eq!(&first[1..6], &[0.0, 0.0, 0.3, 0.0, 0.0]);
    for (i, (l, expected)) in first[6..13].iter().zip(HOME_L).enumerate() {
        assert!(
            (l - expected).abs() < 1e-6,
            "L{} = {l}, expected {expected}",
            i + 1
        );
    }
    // f_nr5, the joint torque of drive #5, carries the upper platform's weight moment.
    assert!(rows.iter().all(|r| r[17].abs() > 1.0), "f_nr5 ≈ 0?");
    // One whole cycle: t = 16 is the state of t = 0, so are its forces.
    let last = &rows[16];
    for c in 1..25 {
        assert!(
            (first[c] - last[c]).abs() < 1e-9,
            "column {c}: {} at t = 0, {} at t = 16",
            first[c],
            last[c]
        );
    }
    // The swing is symmetric: at t = 4 and t = 12 the left and right limbs swap.
    let (a, b) = (&rows[4], &rows[12]);
    for (i, j) in [
        (6, 7),
        (8, 9),
        (11, 12),
        (13, 14),
        (15, 16),
        (18, 19),
        (20, 21),
        (23, 24),
    ] {
        assert!((a[i] - b[j]).abs() < 1e-9, "columns {i}/{j}");
    }
    // The lateral motion is visible in the lengths: L1 shortens while L2 lengthens.
    assert!(a[6] < first[6] - 0.01 && a[7] > first[7] + 0.01);
}

#[test]
fn the_default_step_gives_1601_rows() {
    let out = parakin(&["swing"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (header, rows) = table(&out);
    assert_eq!(header, HEADER);
    assert_eq!(rows.len(), 1601);
    assert_eq!(rows[1][0], 0.01);
    assert_eq!(rows[1600][0], 16.0);
}

#[test]
fn the_reference_spec_interpreted_agrees_with_the_compiled_kernels() {
    let spec = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../model/specs/three_platform.toml"
    );
    let interpreted = parakin(&["swing", "--dt", "2", "--spec", spec]);
    assert!(
        interpreted.status.success(),
        "{}",
        String::from_utf8_lossy(&interpreted.stderr)
    );
    let compiled = parakin(&["swing", "--dt", "2"]);
    let ((h1, r1), (h2, r2)) = (table(&interpreted), table(&compiled));
    assert_eq!(h1, h2);
    assert_eq!(r1.len(), 9);
    for (a, b) in r1.iter().zip(&r2) {
        for (x, y) in a.iter().zip(b) {
            assert!((x - y).abs() < 1e-9 * (1.0 + y.abs()), "{x} vs {y}");
        }
    }
}

#[test]
fn plot_writes_a_png_and_stdout_stays_csv() {
    let dir = temp_dir("plot");
    let path = dir.join("swing.png");
    let out = parakin(&[
        "swing",
        "--dt",
        "0.1",
        "--plot",
        path.to_str().expect("utf-8 path"),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (header, rows) = table(&out);
    assert_eq!(header, HEADER);
    assert_eq!(rows.len(), 161);
    let bytes = std::fs::read(&path).expect("the PNG exists");
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    assert!(bytes.len() > 20_000, "only {} bytes", bytes.len());
    assert!(String::from_utf8_lossy(&out.stderr).contains("swing.png"));
    std::fs::remove_dir_all(&dir).expect("cleanup");
}

#[test]
fn a_plot_that_cannot_be_written_fails_before_any_csv() {
    let dir = temp_dir("noplot");
    let path = dir.join("missing").join("swing.png");
    let out = parakin(&[
        "swing",
        "--dt",
        "1",
        "--plot",
        path.to_str().expect("utf-8 path"),
    ]);
    assert!(!out.status.success());
    assert!(out.stdout.is_empty());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("cannot write plot") && stderr.contains("missing"),
        "{stderr}"
    );
    std::fs::remove_dir_all(&dir).expect("cleanup");
}

#[test]
fn bad_steps_are_refused_with_a_clear_message() {
    for (dt, expected) in [
        ("0", "--dt must be a positive, finite number"),
        ("nan", "--dt must be a positive, finite number"),
        ("-0.5", "--dt must be a positive, finite number"),
        ("inf", "--dt must be a positive, finite number"),
        ("0.03", "does not divide the 16 s cycle"),
        ("20", "longer than the 16 s cycle"),
    ] {
        let out = parakin(&["swing", "--dt", dt]);
        assert!(!out.status.success(), "--dt {dt} accepted");
        assert!(out.stdout.is_empty(), "--dt {dt} printed to stdout");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains(expected), "--dt {dt}: {stderr}");
    }
}

#[test]
fn a_spec_with_other_coordinates_is_refused() {
    let dir = temp_dir("spec");
    let spec = dir.join("slider.toml");
    std::fs::write(
        &spec,
        r#"
[mechanism]
name = "slider"
gravity = [0, 0, -9.81]

[[coordinate]]
name = "x"
home = 0
range = [-1, 1]

[[body]]
name = "ground"
fixed = true

[[body]]
name = "cart"
mass = 1.0
com = [0, 0, 0]
inertia = [0.01, 0.01, 0.01]

[[joint]]
name = "rail"
type = "prismatic"
parent = "ground"
child = "cart"
axis = [1, 0, 0]
coordinate = "x"

[[actuator]]
number = 1
coordinate = "x"
role = "position"
limit = 100
"#,
    )
    .expect("write spec");
    let out = parakin(&[
        "swing",
        "--dt",
        "1",
        "--spec",
        spec.to_str().expect("utf-8 path"),
    ]);
    assert!(!out.status.success());
    assert!(out.stdout.is_empty());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("swing trajectory") && stderr.contains("`slider` has 1"),
        "{stderr}"
    );
    std::fs::remove_dir_all(&dir).expect("cleanup");
}
