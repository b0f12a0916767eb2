//! Trajectory descriptions: parsing, located errors, exact derivatives, ranges, and the
//! default trajectory of every spec in the repository.

use std::path::{Path, PathBuf};

use parakin_model::trajectory::{self, CoordinateMotion, DEFAULT_DURATION};
use parakin_model::{Mechanism, SpecError, TrajectoryDescription};

const FILE: &str = "lift.toml";

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("model/ sits in the workspace")
        .to_path_buf()
}

fn reference() -> Mechanism {
    parakin_model::reference()
}

fn example_path() -> PathBuf {
    root().join("model/trajectories/three_platform_lift.toml")
}

/// Every spec of the repository: those of `model/specs/` (the reference robot, the hexapod,
/// the planar 3-RPR, the Tricept), the embed example's planar robot and the oracle's general
/// mechanism.
fn every_spec() -> Vec<(PathBuf, Mechanism)> {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(root().join("model/specs"))
        .expect("model/specs")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    paths.sort();
    paths.extend([
        root().join("examples/embed/robot.toml"),
        root().join("codegen/tests/oracle/general.toml"),
    ]);
    paths
        .into_iter()
        .map(|p| {
            let m = parakin_model::load(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            (p, m)
        })
        .collect()
}

fn parse(src: &str) -> Result<TrajectoryDescription, SpecError> {
    trajectory::parse(src, FILE, &reference())
}

/// 1-based line and column of the start of `needle` (unique in `src`), plus `offset` chars.
fn at(src: &str, needle: &str, offset: usize) -> (usize, usize) {
    assert_eq!(src.matches(needle).count(), 1, "`{needle}` must occur once");
    let start = src.find(needle).unwrap_or(0);
    let before = &src[..start];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, src[line_start..start].chars().count() + 1 + offset)
}

/// Asserts `src` fails with exactly `count` diagnostics, one containing `message` at
/// `position`, printed in the one-line form; returns its hint.
#[track_caller]
fn expect(src: &str, count: usize, message: &str, position: (usize, usize)) -> String {
    let e = match parse(src) {
        Ok(_) => panic!("parsed:\n{src}"),
        Err(e) => e,
    };
    let all = e.to_string();
    assert_eq!(e.diagnostics().len(), count, "diagnostics:\n{all}");
    let d = e
        .diagnostics()
        .iter()
        .find(|d| d.message.contains(message))
        .unwrap_or_else(|| panic!("no diagnostic contains `{message}`:\n{all}"));
    assert_eq!(
        (d.line, d.column),
        position,
        "position of `{message}`:\n{all}"
    );
    let prefix = format!("{FILE}:{}:{}: error: ", d.line, d.column);
    assert!(all.contains(&prefix), "{all}");
    d.hint.clone().unwrap_or_default()
}

// ---- parsing ----------------------------------------------------------------------------

#[test]
fn the_example_file_parses_as_documented() {
    let t = trajectory::load(&example_path(), &reference()).expect("the example parses");
    assert_eq!(t.duration(), 16.0);
    assert_eq!(t.dof(), 5);
    assert_eq!(t.names(), ["beta", "phi", "s", "psi", "theta"]);
    let m = t.motions();
    // φ and ψ are not listed: held at home.
    assert_eq!(
        (&m[1], &m[3]),
        (&CoordinateMotion::Hold(0.0), &CoordinateMotion::Hold(0.0))
    );
    let CoordinateMotion::Sinusoid(beta) = &m[0] else {
        panic!("beta: {:?}", m[0])
    };
    // Expressions: pi/60 and its negative, pi/2.
    let third = std::f64::consts::PI / 60.0;
    assert_eq!((beta.offset, beta.amplitude), (-third, third));
    assert_eq!(
        (beta.period, beta.phase),
        (8.0, std::f64::consts::FRAC_PI_2)
    );
    let CoordinateMotion::Waypoints(s) = &m[2] else {
        panic!("s: {:?}", m[2])
    };
    assert_eq!(
        s.points(),
        [(0.0, 0.30), (4.0, 0.32), (8.0, 0.32), (12.0, 0.30)]
    );
    let CoordinateMotion::Sinusoid(theta) = &m[4] else {
        panic!("theta: {:?}", m[4])
    };
    // offset defaults to home, phase to 0.
    assert_eq!((theta.offset, theta.phase), (0.0, 0.0));
    // The comment's promise: β from 0 at t = 0 to −6° at t = 4 s.
    let start = t.sample(0.0);
    assert!(start.q[0].abs() < 1e-16, "{}", start.q[0]);
    assert!((t.sample(4.0).q[0] + 2.0 * third).abs() < 1e-16);
    assert!(t.range_violations(&reference()).is_empty());
}

#[test]
fn the_duration_defaults_to_the_longest_motion() {
    let src = "[[coordinate]]\nname = \"theta\"\namplitude = 0.1\nperiod = 5\n\n\
               [[coordinate]]\nname = \"s\"\nwaypoints = [[1, 0.3], [7.5, 0.31]]\n";
    let t = parse(src).expect("parses");
    assert_eq!(t.duration(), 7.5);
    // Before the first waypoint the coordinate holds its first value; after, its last.
    assert_eq!(t.sample(0.5).q[2], 0.3);
    assert_eq!(t.sample(100.0).q[2], 0.31);
    // A trajectory that only sets a duration holds everything at home.
    let still = parse("[trajectory]\nduration = 3\n").expect("parses");
    assert_eq!(still.duration(), 3.0);
    assert_eq!(still.sample(1.0).q, reference().home());
    assert_eq!(still, TrajectoryDescription::at_home(&reference(), 3.0));
}

// ---- located errors ---------------------------------------------------------------------

#[test]
fn an_unknown_coordinate_suggests_the_closest() {
    let src = "[[coordinate]]\nname = \"thetta\"\namplitude = 0.1\nperiod = 4\n";
    let hint = expect(
        src,
        1,
        "unknown coordinate `thetta`",
        at(src, "\"thetta\"", 0),
    );
    assert!(hint.starts_with("did you mean `theta`?"), "{hint}");
    assert!(
        hint.contains("coordinates are: beta, phi, s, psi, theta"),
        "{hint}"
    );
}

#[test]
fn a_duplicate_coordinate_names_the_first() {
    let src = "[[coordinate]]\nname = \"beta\"\namplitude = 0.1\nperiod = 4\n\n\
               [[coordinate]]\nname = 'beta'\nwaypoints = [[0, 0]]\n";
    let hint = expect(src, 1, "duplicate coordinate `beta`", at(src, "'beta'", 0));
    assert!(hint.contains("line 2"), "{hint}");
}

#[test]
fn unknown_fields_are_refused_with_the_allowed_ones() {
    let src = "[[coordinate]]\nname = \"beta\"\namplitud = 0.1\nperiod = 4\n";
    let hint = expect(src, 1, "unknown field `amplitud`", at(src, "amplitud", 0));
    assert!(
        hint.contains("`amplitude`") && hint.contains("`waypoints`"),
        "{hint}"
    );
    let src = "[trajectory]\nduration = 4\nspeed = 2\n";
    expect(src, 1, "unknown field `speed`", at(src, "speed", 0));
    let src = "[trajectroy]\nduration = 4\n";
    let hint = expect(
        src,
        1,
        "unknown field `trajectroy`",
        at(src, "trajectroy", 0),
    );
    assert!(hint.contains("`trajectory`"), "{hint}");
}

#[test]
fn wrong_types_are_located() {
    let src = "[[coordinate]]\nname = \"beta\"\namplitude = true\nperiod = 4\n";
    expect(src, 1, "invalid type", at(src, "true", 0));
    let src = "[[coordinate]]\nname = \"s\"\nwaypoints = [0.3, 0.31]\n";
    expect(src, 1, "invalid type", at(src, "0.3,", 0));
    let src = "[[coordinate]]\nname = 7\nwaypoints = [[0, 0.3]]\n";
    expect(src, 1, "invalid type", at(src, "7", 0));
}

#[test]
fn periods_and_durations_must_be_positive() {
    for period in ["0", "-2", "\"-pi\""] {
        let src = format!("[[coordinate]]\nname = \"beta\"\namplitude = 0.1\nperiod = {period}\n");
        let needle = format!("period = {period}");
        let hint = expect(&src, 1, "`period` must be positive", at(&src, &needle, 9));
        assert!(hint.contains("greater than 0"), "{hint}");
    }
    let src = "[trajectory]\nduration = -1\n";
    expect(src, 1, "`duration` must be positive", at(src, "-1", 0));
}

#[test]
fn waypoint_times_must_strictly_increase() {
    let src = "[[coordinate]]\nname = \"s\"\nwaypoints = [\n  [0, 0.30],\n  [2, 0.31],\n  [2, 0.32],\n]\n";
    let hint = expect(
        src,
        1,
        "waypoint time 2 is not after the previous one, 2",
        at(src, "[2, 0.32]", 1),
    );
    assert!(hint.contains("line 5"), "{hint}");
    let src = "[[coordinate]]\nname = \"s\"\nwaypoints = [[0, 0.30], [3, 0.31], [1.5, 0.3]]\n";
    expect(src, 1, "waypoint time 1.5 is not after", at(src, "1.5", 0));
    let src = "[[coordinate]]\nname = \"s\"\nwaypoints = [[-1, 0.30], [3, 0.31]]\n";
    expect(src, 1, "waypoint time -1 is negative", at(src, "-1", 0));
    let src = "[[coordinate]]\nname = \"s\"\nwaypoints = [[0, 0.30], [3, 0.31, 9]]\n";
    expect(
        src,
        1,
        "a waypoint needs 2 values, found 3",
        at(src, "[3, 0.31, 9]", 0),
    );
    let src = "[[coordinate]]\nname = \"s\"\nwaypoints = []\n";
    expect(src, 1, "`waypoints` is empty", at(src, "[]", 0));
}

#[test]
fn non_finite_numbers_are_refused() {
    let src = "[[coordinate]]\nname = \"beta\"\namplitude = nan\nperiod = 4\n";
    expect(src, 1, "not finite", at(src, "nan", 0));
    let src = "[[coordinate]]\nname = \"beta\"\namplitude = 0.1\nperiod = inf\n";
    expect(src, 1, "not finite", at(src, "inf", 0));
    let src = "[[coordinate]]\nname = \"s\"\nwaypoints = [[0, 0.3], [-inf, 0.3]]\n";
    expect(src, 1, "not finite", at(src, "-inf", 0));
    // An expression that is not finite is located inside the string.
    let src = "[[coordinate]]\nname = \"beta\"\namplitude = \"1/0\"\nperiod = 4\n";
    expect(src, 1, "division by zero", at(src, "1/0", 0));
}

#[test]
fn expressions_use_the_specs_parameters() {
    let src = "[[coordinate]]\nname = \"theta\"\namplitude = \"a1/10\"\nperiod = \"2*pi\"\n";
    let t = parse(src).expect("parses");
    let CoordinateMotion::Sinusoid(s) = &t.motions()[4] else {
        panic!("{:?}", t.motions()[4])
    };
    let a1 = reference().parameter("a1").expect("a1");
    assert_eq!(
        (s.amplitude, s.period),
        (a1 / 10.0, 2.0 * std::f64::consts::PI)
    );
    let src = "[[coordinate]]\nname = \"theta\"\namplitude = \"a11/10\"\nperiod = 4\n";
    let hint = expect(src, 1, "unknown parameter `a11`", at(src, "a11", 0));
    assert!(hint.contains("did you mean `a1`?"), "{hint}");
}

#[test]
fn a_coordinate_needs_one_kind_of_motion() {
    let src = "[[coordinate]]\nname = \"beta\"\n";
    let hint = expect(
        src,
        1,
        "coordinate `beta` has no motion",
        at(src, "\"beta\"", 0),
    );
    assert!(
        hint.contains("`waypoints") && hint.contains("`amplitude`"),
        "{hint}"
    );
    let src = "[[coordinate]]\nname = \"beta\"\namplitude = 0.1\n";
    expect(src, 1, "missing `period`", at(src, "\"beta\"", 0));
    let src = "[[coordinate]]\nname = \"s\"\nwaypoints = [[0, 0.3]]\nperiod = 3\n";
    expect(
        src,
        1,
        "has both `waypoints` and `period`",
        at(src, "3\n", 0),
    );
    // Nothing moves and no duration is given.
    let src = "[trajectory]\n";
    expect(src, 1, "the trajectory has no length", (1, 1));
    expect("", 1, "the trajectory has no length", (1, 1));
}

#[test]
fn leaving_a_range_is_located_at_the_offending_entry() {
    // s ∈ [0.26, 0.34], home 0.3: 0.3 + 0.05 = 0.35 at t = T/4 = 2 s.
    let src = "[[coordinate]]\nname = \"s\"\namplitude = 0.05\nperiod = 8\n";
    let hint = expect(
        src,
        1,
        "coordinate `s` leaves its range [0.26, 0.34]: the sinusoid reaches 0.35 at t = 2 s",
        at(src, "0.05", 0),
    );
    assert!(hint.contains("0.3 ± 0.05"), "{hint}");
    // Below the range only; a negative amplitude reaches its low extreme at T/4 first.
    let src = "[[coordinate]]\nname = \"theta\"\noffset = -0.1\namplitude = -0.25\nperiod = 4\n";
    expect(src, 1, "reaches -0.35 at t = 1 s", at(src, "-0.25", 0));
    // An offset outside the range is pointed at itself.
    let src = "[[coordinate]]\nname = \"beta\"\noffset = 0.5\namplitude = 0.01\nperiod = 4\n";
    expect(src, 1, "leaves its range [-0.2, 0.2]", at(src, "0.5", 0));
    // The extremes are exact: touching the bound is inside (0.3 + 0.04 = 0.34).
    let src = "[[coordinate]]\nname = \"s\"\noffset = 0.30\namplitude = 0.04\nperiod = 8\n";
    // 0.30 + 0.04 rounds to 0.33999999999999997 < 0.34.
    parse(src).expect("on the bound is inside");
    // A waypoint outside the range, located at its q.
    let src = "[[coordinate]]\nname = \"s\"\nwaypoints = [[0, 0.30], [4, 0.345], [8, 0.30]]\n";
    expect(
        src,
        1,
        "coordinate `s` leaves its range [0.26, 0.34]: waypoint q = 0.345 at t = 4 s",
        at(src, "0.345", 0),
    );
}

#[test]
fn every_problem_of_the_phase_is_reported_together() {
    let src = "[[coordinate]]\nname = \"bta\"\namplitude = 0.1\nperiod = 0\n\n\
               [[coordinate]]\nname = \"s\"\nwaypoints = [[0, 0.3], [0, 0.31]]\n\n\
               [[coordinate]]\nname = \"theta\"\namplitude = 1\nperiod = 4\n";
    let e = parse(src).expect_err("four problems");
    let lines: Vec<String> = e.diagnostics().iter().map(|d| d.to_line()).collect();
    assert_eq!(lines.len(), 4, "{lines:#?}");
    assert!(
        lines[0].starts_with("lift.toml:2:8: error: unknown coordinate `bta`"),
        "{lines:#?}"
    );
    assert!(
        lines[1].starts_with("lift.toml:4:10: error: `period` must be positive"),
        "{lines:#?}"
    );
    assert!(
        lines[2].starts_with("lift.toml:8:25: error: waypoint time 0"),
        "{lines:#?}"
    );
    assert!(
        lines[3].starts_with("lift.toml:12:13: error: coordinate `theta` leaves"),
        "{lines:#?}"
    );
}

#[test]
fn no_prefix_of_the_example_panics() {
    // Every truncation of the example is either a trajectory or located diagnostics.
    let text = std::fs::read_to_string(example_path()).expect("example");
    let m = reference();
    for end in (0..=text.len()).filter(|&i| text.is_char_boundary(i)) {
        if let Err(e) = trajectory::parse(&text[..end], FILE, &m) {
            assert!(!e.diagnostics().is_empty());
            for d in e.diagnostics() {
                assert!(d.line >= 1 && d.column >= 1 && d.span.end <= end, "{d:?}");
            }
        }
    }
}

#[test]
fn an_unreadable_file_names_its_path() {
    let e = trajectory::load(Path::new("/no/such/trajectory.toml"), &reference())
        .expect_err("no such file");
    assert!(
        e.to_string()
            .starts_with("/no/such/trajectory.toml: error: cannot read the trajectory file"),
        "{e}"
    );
}

// ---- derivatives ------------------------------------------------------------------------

/// Times across the example's 16 s and beyond: on waypoints (0, 4, 8, 12), between them,
/// and outside [0, duration].
const TIMES: [f64; 14] = [
    -1.0, 0.0, 0.3, 1.7, 2.0, 3.99, 4.0, 5.5, 8.0, 9.25, 12.0, 13.1, 16.0, 17.5,
];

/// Bounds on |q⃛| and |q⁗| over a trajectory: A·ω³ and A·ω⁴ for a sinusoid,
/// 60·|Δq|/h³ and 360·|Δq|/h⁴ for a quintic segment of duration h (|s‴| ≤ 60, |s⁗| ≤ 360).
fn jerk_and_snap(t: &TrajectoryDescription) -> (f64, f64) {
    let mut bounds: (f64, f64) = (0.0, 0.0);
    for m in t.motions() {
        let (jerk, snap) = match m {
            CoordinateMotion::Hold(_) => (0.0, 0.0),
            CoordinateMotion::Sinusoid(s) => {
                let omega = std::f64::consts::TAU / s.period;
                (
                    s.amplitude.abs() * omega.powi(3),
                    s.amplitude.abs() * omega.powi(4),
                )
            }
            CoordinateMotion::Waypoints(w) => {
                w.points().windows(2).fold((0.0, 0.0), |(j, q), p| {
                    let (h, delta) = (p[1].0 - p[0].0, (p[1].1 - p[0].1).abs());
                    (
                        f64::max(j, 60.0 * delta / h.powi(3)),
                        f64::max(q, 360.0 * delta / h.powi(4)),
                    )
                })
            }
        };
        bounds = (bounds.0.max(jerk), bounds.1.max(snap));
    }
    bounds
}

/// q̇ against the central difference of q and q̈ against that of q̇, step h = 1e-5 s, with
/// the tolerances of the differences' own error (J, S the bounds of |q⃛|, |q⁗| above):
/// for q̇ 1e-10 + h²·J/6 (truncation; the rounding ε·|q|/h is ≈ 1e-11); for q̈
/// 1e-8 + h·J/2 + h²·S/6 — the jerk of a quintic jumps at a waypoint (by up to 2J), where
/// the central difference of q̇ is off by up to h·J/2, and elsewhere by h²/6·|q⁗|.
#[track_caller]
fn assert_exact_derivatives(t: &TrajectoryDescription, what: &str) {
    let h = 1e-5;
    let (jerk, snap) = jerk_and_snap(t);
    let tolerance_qd = 1e-10 + h * h * jerk / 6.0;
    let tolerance_qdd = 1e-8 + h * jerk / 2.0 + h * h * snap / 6.0;
    for time in TIMES
        .iter()
        .copied()
        .chain((0..64).map(|k| k as f64 * 0.2531))
    {
        let (plus, here, minus) = (t.sample(time + h), t.sample(time), t.sample(time - h));
        for i in 0..t.dof() {
            let qd = (plus.q[i] - minus.q[i]) / (2.0 * h);
            let qdd = (plus.qd[i] - minus.qd[i]) / (2.0 * h);
            assert!(
                (here.qd[i] - qd).abs() <= tolerance_qd,
                "{what}: q̇[{i}] at t = {time}: {} vs {qd} (tolerance {tolerance_qd:e})",
                here.qd[i]
            );
            assert!(
                (here.qdd[i] - qdd).abs() <= tolerance_qdd,
                "{what}: q̈[{i}] at t = {time}: {} vs {qdd} (tolerance {tolerance_qdd:e})",
                here.qdd[i]
            );
        }
    }
}

#[test]
fn derivatives_are_exact() {
    let example = trajectory::load(&example_path(), &reference()).expect("example");
    assert_exact_derivatives(&example, "example");
    // Fast, uneven waypoints and a fast sinusoid with a phase.
    let src = "[[coordinate]]\nname = \"theta\"\nwaypoints = [[0, 0], [0.5, 0.25], [0.7, -0.2], [3, 0.1]]\n\n\
               [[coordinate]]\nname = \"beta\"\namplitude = 0.15\nperiod = 1.3\nphase = 2.2\n";
    assert_exact_derivatives(&parse(src).expect("parses"), "fast");
    for (path, m) in every_spec() {
        assert_exact_derivatives(
            &TrajectoryDescription::default_for(&m),
            &path.display().to_string(),
        );
    }
}

#[test]
fn the_quintic_rests_at_every_waypoint() {
    let example = trajectory::load(&example_path(), &reference()).expect("example");
    for (time, q) in [
        (0.0, 0.30),
        (4.0, 0.32),
        (8.0, 0.32),
        (12.0, 0.30),
        (16.0, 0.30),
    ] {
        let s = example.sample(time);
        assert_eq!((s.q[2], s.qd[2], s.qdd[2]), (q, 0.0, 0.0), "t = {time}");
    }
    // And rises monotonically between them.
    let mut previous = 0.30;
    for k in 1..=400 {
        let q = example.sample(4.0 * k as f64 / 400.0).q[2];
        assert!(q >= previous, "s falls at step {k}: {q} < {previous}");
        previous = q;
    }
}

// ---- ranges -----------------------------------------------------------------------------

#[test]
fn range_violations_are_found_against_another_mechanism() {
    let example = trajectory::load(&example_path(), &reference()).expect("example");
    let mut narrow = reference();
    narrow.coordinates[2].range = [0.29, 0.31]; // s reaches 0.32
    narrow.coordinates[4].range = [-0.05, 0.3]; // θ reaches −0.1
    let violations = example.range_violations(&narrow);
    assert_eq!(violations.len(), 2, "{violations:?}");
    assert_eq!(violations[0], (2, 0.30, 0.32));
    assert_eq!(violations[1].0, 4);
    assert!((violations[1].1 + 0.1).abs() < 1e-15);
}

#[test]
fn the_default_trajectory_stays_inside_the_ranges_of_every_spec() {
    let specs = every_spec();
    assert!(specs.len() >= 4, "{} specs", specs.len());
    for (path, m) in specs {
        let name = path.display().to_string();
        let t = TrajectoryDescription::default_for(&m);
        assert_eq!(t.dof(), m.dof(), "{name}");
        assert_eq!(t.duration(), DEFAULT_DURATION, "{name}");
        assert!(
            t.range_violations(&m).is_empty(),
            "{name}: {:?}",
            t.range_violations(&m)
        );
        // Sampled densely, not only by the extremes' formula; and every coordinate moves.
        let mut lowest = m.home();
        let mut highest = m.home();
        for k in 0..=1600 {
            let s = t.sample(DEFAULT_DURATION * k as f64 / 1600.0);
            for (i, c) in m.coordinates.iter().enumerate() {
                assert!(
                    (c.range[0]..=c.range[1]).contains(&s.q[i]),
                    "{name}: {} = {} at step {k}",
                    c.name,
                    s.q[i]
                );
                lowest[i] = lowest[i].min(s.q[i]);
                highest[i] = highest[i].max(s.q[i]);
            }
        }
        for (i, c) in m.coordinates.iter().enumerate() {
            let room = (c.home - c.range[0]).min(c.range[1] - c.home);
            // Half the room each way, reached to within the sampling (1600 steps).
            assert!(
                highest[i] - c.home > 0.49 * room && c.home - lowest[i] > 0.49 * room,
                "{name}: {} moves over [{}, {}], room {room}",
                c.name,
                lowest[i],
                highest[i]
            );
            assert!(
                highest[i] - c.home <= 0.5 * room + 1e-15,
                "{name}: {}",
                c.name
            );
        }
        // Starts and ends at home, at the same velocity: one whole cycle.
        let (start, end) = (t.sample(0.0), t.sample(DEFAULT_DURATION));
        for i in 0..m.dof() {
            assert_eq!(start.q[i], m.coordinates[i].home, "{name}");
            assert!((end.q[i] - start.q[i]).abs() < 1e-15, "{name}");
            assert!((end.qd[i] - start.qd[i]).abs() < 1e-12, "{name}");
        }
    }
}

#[test]
fn a_home_on_a_range_bound_stays_home() {
    let mut m = reference();
    m.coordinates[0].home = m.coordinates[0].range[1];
    let t = TrajectoryDescription::default_for(&m);
    assert!(t.range_violations(&m).is_empty());
    for k in 0..=16 {
        assert_eq!(t.sample(k as f64).q[0], m.coordinates[0].home);
    }
}
