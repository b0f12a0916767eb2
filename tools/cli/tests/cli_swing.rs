//! `parakin swing`: the CSV of the inverse dynamics along the reference swing, its plot, and
//! its refusals; other specs along their default trajectory, trajectory files, and the
//! errors of either.

use parakin_model::{Mechanism, TrajectoryDescription};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The reference robot's: coordinates by name, actuators by number and name.
const HEADER: &str = "t,beta,phi,s,psi,theta,L1_l3,L2_l4,L3_l5,L4_l6,L5_theta,L6_l1,L7_l2,\
                      f_nr1_l3,f_nr2_l4,f_nr3_l5,f_nr4_l6,f_nr5_theta,\
                      f_r1_l3,f_r2_l4,f_r3_l5,f_r4_l6,f_r5_theta,f_r6_l1,f_r7_l2";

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

/// The repository's root.
fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn path_str(path: &Path) -> &str {
    path.to_str().expect("utf-8 path")
}

/// stderr with miette's wrapping undone: words joined by single spaces, the `|` gutters
/// dropped.
fn flat_stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr)
        .split_whitespace()
        .filter(|w| *w != "|")
        .collect::<Vec<_>>()
        .join(" ")
}

/// Asserts a failure with exit code 2, nothing on stdout; returns the flattened stderr.
#[track_caller]
fn expect_failure(out: &Output) -> String {
    assert_eq!(
        out.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.stdout.is_empty(), "printed to stdout");
    let stderr = flat_stderr(out);
    assert!(!stderr.contains("panicked"), "{stderr}");
    stderr
}

/// Asserts success and returns the table; every value finite.
#[track_caller]
fn expect_table(out: &Output) -> (String, Vec<Vec<f64>>) {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (header, rows) = table(out);
    for (k, row) in rows.iter().enumerate() {
        assert!(row.iter().all(|v| v.is_finite()), "row {k}: {row:?}");
    }
    (header, rows)
}

/// The q columns of every row are the trajectory's q at the row's t, exactly (the CSV
/// prints shortest round-trip floats).
#[track_caller]
fn assert_follows(rows: &[Vec<f64>], trajectory: &TrajectoryDescription) {
    let n = trajectory.dof();
    for row in rows {
        assert_eq!(
            &row[1..=n],
            &trajectory.sample(row[0]).q[..],
            "t = {}",
            row[0]
        );
    }
}

#[test]
fn the_embed_example_swings_along_its_default_trajectory() {
    let spec = root().join("examples/embed/robot.toml");
    let mechanism: Mechanism = parakin_model::load(&spec).expect("the embed robot parses");
    let out = parakin(&["swing", "--dt", "1", "--spec", path_str(&spec)]);
    let (header, rows) = expect_table(&out);
    // 3 coordinates, 4 actuators (3 position, 1 force).
    assert_eq!(
        header,
        "t,x,y,phi,L1_leg1,L2_leg2,L3_leg3,L4_leg4,f_nr1_leg1,f_nr2_leg2,f_nr3_leg3,\
         f_r1_leg1,f_r2_leg2,f_r3_leg3,f_r4_leg4"
    );
    assert_eq!(rows.len(), 17);
    assert_follows(&rows, &TrajectoryDescription::default_for(&mechanism));
    // Starts at home, every coordinate moves, and one whole cycle returns to the start.
    assert_eq!(&rows[0][1..4], &mechanism.home()[..]);
    for c in 1..4 {
        let (lo, hi) = rows
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), r| {
                (lo.min(r[c]), hi.max(r[c]))
            });
        assert!(hi - lo > 0.01, "q{c} moves only over [{lo}, {hi}]");
    }
    for (c, (first, last)) in rows[0].iter().zip(&rows[16]).enumerate().skip(1) {
        assert!((first - last).abs() < 1e-9, "column {c}: {first} vs {last}");
    }
}

#[test]
fn a_spec_with_other_coordinates_gets_the_default_trajectory() {
    // The hexapod of the MuJoCo check: 6 coordinates, 7 actuators.
    let spec = root().join("model/specs/hexapod.toml");
    let mechanism = parakin_model::load(&spec).expect("the hexapod parses");
    let out = parakin(&["swing", "--dt", "2", "--spec", path_str(&spec)]);
    let (header, rows) = expect_table(&out);
    assert_eq!(header.split(',').count(), 1 + 2 * (6 + 7));
    assert_eq!(rows.len(), 9);
    assert_follows(&rows, &TrajectoryDescription::default_for(&mechanism));
}

#[test]
fn a_trajectory_file_drives_the_compiled_and_the_interpreted_kernels_alike() {
    let file = root().join("model/trajectories/three_platform_lift.toml");
    let trajectory = parakin_model::trajectory::load(&file, &parakin_model::reference())
        .expect("the example trajectory parses");
    let compiled = parakin(&["swing", "--dt", "2", "--trajectory", path_str(&file)]);
    let (header, rows) = expect_table(&compiled);
    assert_eq!(header, HEADER);
    assert_eq!(rows.len(), 9);
    assert_follows(&rows, &trajectory);
    // The lift is visible in s (q3): 0.30 → 0.32 at t = 4 s, held to 8 s, back by 12 s.
    assert_eq!(
        [rows[0][3], rows[2][3], rows[4][3], rows[6][3]],
        [0.30, 0.32, 0.32, 0.30]
    );
    // Not the swing: the swing keeps β = 0, the lift leans.
    assert!(rows[2][1] < -0.1, "β at t = 4 s: {}", rows[2][1]);
    let spec = root().join("model/specs/three_platform.toml");
    let interpreted = parakin(&[
        "swing",
        "--dt",
        "2",
        "--trajectory",
        path_str(&file),
        "--spec",
        path_str(&spec),
    ]);
    let (_, interpreted_rows) = expect_table(&interpreted);
    for (a, b) in interpreted_rows.iter().zip(&rows) {
        for (x, y) in a.iter().zip(b) {
            assert!((x - y).abs() < 1e-9 * (1.0 + y.abs()), "{x} vs {y}");
        }
    }
}

#[test]
fn the_step_must_divide_the_trajectorys_duration() {
    let dir = temp_dir("duration");
    let file = dir.join("short.toml");
    std::fs::write(
        &file,
        "[[coordinate]]\nname = \"theta\"\nwaypoints = [[0, 0], [7.5, 0.1]]\n",
    )
    .expect("write trajectory");
    let ok = parakin(&["swing", "--dt", "0.5", "--trajectory", path_str(&file)]);
    let (_, rows) = expect_table(&ok);
    assert_eq!((rows.len(), rows[15][0]), (16, 7.5));
    let out = parakin(&["swing", "--dt", "1", "--trajectory", path_str(&file)]);
    let stderr = expect_failure(&out);
    assert!(
        stderr.contains("does not divide the 7.5 s cycle") && stderr.contains("--dt 0.075"),
        "{stderr}"
    );
    std::fs::remove_dir_all(&dir).expect("cleanup");
}

#[test]
fn a_trajectory_outside_the_ranges_is_refused_where_it_leaves() {
    let dir = temp_dir("range");
    let file = dir.join("high.toml");
    std::fs::write(
        &file,
        "[[coordinate]]\nname = \"s\"\nwaypoints = [[0, 0.30], [4, 0.35]]\n\n\
         [[coordinate]]\nname = \"thetta\"\namplitude = 0.1\nperiod = 8\n",
    )
    .expect("write trajectory");
    let out = parakin(&["swing", "--trajectory", path_str(&file)]);
    let stderr = expect_failure(&out);
    let name = path_str(&file);
    for expected in [
        format!(
            "{name}:3:29: error: coordinate `s` leaves its range [0.26, 0.34]: waypoint q = 0.35 at t = 4 s"
        ),
        format!("{name}:6:8: error: unknown coordinate `thetta`"),
        "did you mean `theta`?".to_string(),
    ] {
        assert!(stderr.contains(&expected), "`{expected}` not in: {stderr}");
    }
    std::fs::remove_dir_all(&dir).expect("cleanup");
}

#[test]
fn an_unreadable_trajectory_is_refused() {
    let out = parakin(&["swing", "--trajectory", "/no/such/lift.toml"]);
    let stderr = expect_failure(&out);
    assert!(
        stderr.contains("/no/such/lift.toml: error: cannot read the trajectory file"),
        "{stderr}"
    );
}

/// A cart on a rail pushed by one strut from an anchor 0.1 m above the rail's origin:
/// L = √(x² + 0.1²), so J_r = x/L vanishes at x = 0.
const STRUT_SPEC: &str = r#"
[mechanism]
name = "slider_strut"
gravity = [0, 0, -9.81]

[[coordinate]]
name = "x"
home = 0.1
range = [-0.2, 0.2]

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

[points]
anchor = { body = "ground", at = [0, 0, 0.1] }
pin = { body = "cart", at = [0, 0, 0] }

[limb_links]
lower = { mass = 0.1, com = 0.02, inertia_perpendicular = 0.0001 }
upper = { mass = 0.1, com = 0.02, inertia_perpendicular = 0.0001 }

[[limb]]
name = "strut"
from = "anchor"
to = "pin"
joints = ["universal", "spherical"]

[[actuator]]
number = 1
limb = "strut"
role = "position"
limit = 100
"#;

#[test]
fn a_singular_pose_along_the_trajectory_is_named() {
    let dir = temp_dir("singular");
    let spec = dir.join("strut.toml");
    std::fs::write(&spec, STRUT_SPEC).expect("write spec");
    // The default trajectory, x = 0.1 ± 0.05, stays clear of x = 0.
    let fine = parakin(&["swing", "--dt", "1", "--spec", path_str(&spec)]);
    let (header, rows) = expect_table(&fine);
    assert_eq!(
        (header.as_str(), rows.len()),
        ("t,x,L1_strut,f_nr1_strut,f_r1_strut", 17)
    );
    // Waypoints from 0.1 to −0.1 cross x = 0 at t = 1 s (the quintic's midpoint).
    let file = dir.join("through.toml");
    std::fs::write(
        &file,
        "[[coordinate]]\nname = \"x\"\nwaypoints = [[0, 0.1], [2, -0.1]]\n",
    )
    .expect("write trajectory");
    let out = parakin(&[
        "swing",
        "--dt",
        "0.5",
        "--spec",
        path_str(&spec),
        "--trajectory",
        path_str(&file),
    ]);
    let stderr = expect_failure(&out);
    assert!(
        stderr.contains("at t = 1 s, q = (x = 0)") && stderr.contains("J_nr is near-singular"),
        "{stderr}"
    );
    std::fs::remove_dir_all(&dir).expect("cleanup");
}

#[test]
fn a_dyad_out_of_reach_along_the_trajectory_is_named() {
    // The five-bar with its z range widened to ±0.3 m: at z = 0.25 m the end effector is at
    // the first motor, closer than |a − b| = 0.05 m — out of arm1's reach — though still
    // within the range.
    let dir = temp_dir("dyad");
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let text = std::fs::read_to_string(root.join("model/specs/five_bar_redundant.toml"))
        .expect("the five-bar spec");
    let wide = text.replacen(
        "name = \"z\"\nhome = 0\nrange = [-0.06, 0.06]",
        "name = \"z\"\nhome = 0\nrange = [-0.3, 0.3]",
        1,
    );
    assert_ne!(wide, text, "the z range is where the test expects it");
    let spec = dir.join("five_bar.toml");
    std::fs::write(&spec, wide).expect("write spec");
    let trajectory = dir.join("up.toml");
    std::fs::write(
        &trajectory,
        "[[coordinate]]\nname = \"z\"\nwaypoints = [[0, 0], [8, 0.25]]\n",
    )
    .expect("write trajectory");
    let out = parakin(&[
        "swing",
        "--spec",
        path_str(&spec),
        "--trajectory",
        path_str(&trajectory),
    ]);
    let stderr = expect_failure(&out);
    // Closing in on |a − b| it folds first, then leaves the reach: whichever a sample
    // meets first is named.
    assert!(
        stderr.contains("leaves the reach of dyad `arm1`") || stderr.contains("folds dyad `arm1`"),
        "not in: {stderr}"
    );
    assert!(stderr.contains("at t = "), "no time in: {stderr}");
    std::fs::remove_dir_all(&dir).expect("cleanup");
}
