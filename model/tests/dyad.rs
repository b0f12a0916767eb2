//! The dyad limb kind: what a spec's `kind = "dyad"` limb becomes, and the located errors
//! of a bad one (perpendicular axes, lengths, a home out of reach or at the fold).

use parakin_model::{Branch, Driven, EndJoint};

const FIVE_BAR: &str = include_str!("../specs/five_bar_redundant.toml");

fn parse(text: &str) -> Result<parakin_model::Mechanism, String> {
    parakin_model::parse(text, "five_bar.toml").map_err(|e| e.to_string())
}

/// The spec with `from` replaced by `to` (exactly once; an edit that changes nothing is a
/// mistake of the test).
fn edit(from: &str, to: &str) -> String {
    assert_ne!(from, to, "the edit changes nothing");
    assert_eq!(FIVE_BAR.matches(from).count(), 1, "`{from}` is not unique");
    FIVE_BAR.replace(from, to)
}

#[test]
fn dyads_resolve_with_unit_axes_and_drive_their_actuators() {
    let m = parse(FIVE_BAR).expect("the five-bar parses");
    assert!(m.limbs.is_empty());
    assert_eq!(m.dyads.len(), 3);
    let arm = &m.dyads[0];
    assert_eq!(arm.name, "arm1");
    assert_eq!(arm.axis, [0.0, -1.0, 0.0]);
    let (sin, cos) = (-156f64).to_radians().sin_cos();
    assert!((arm.zero[0] - cos).abs() < 1e-15 && (arm.zero[2] - sin).abs() < 1e-15);
    assert_eq!((arm.proximal, arm.distal), (0.20, 0.25));
    assert_eq!(arm.branch, Branch::Positive);
    assert_eq!(arm.joints, [EndJoint::Revolute; 3]);
    assert_eq!(arm.proximal_link.com_distance, 0.08);
    assert_eq!(arm.distal_link.inertia_perpendicular, 1.1e-3);
    let driven: Vec<Driven> = m.actuators.iter().map(|a| a.driven).collect();
    assert_eq!(driven, [Driven::Dyad(0), Driven::Dyad(1), Driven::Dyad(2)]);
    // At home P is the origin, 0.25 m from each motor: k = 0.1, ρ = 0.25,
    // margin = (ρ² − k²)/b² = 0.84.
    assert!((arm.margin([0.0; 3]) - 0.84).abs() < 1e-12);
}

#[test]
fn zero_not_perpendicular_to_the_axis_is_located() {
    let text = edit(
        "zero = [\"cos(-36*deg)\", 0, \"sin(-36*deg)\"]",
        "zero = [\"cos(-36*deg)\", 0.5, \"sin(-36*deg)\"]",
    );
    let err = parse(&text).unwrap_err();
    assert!(
        err.contains("`zero` of dyad `arm2` is not perpendicular"),
        "{err}"
    );
    assert!(err.contains("five_bar.toml:"), "{err}");
}

#[test]
fn non_positive_lengths_are_located() {
    let text = edit(
        "zero = [\"cos(84*deg)\", 0, \"sin(84*deg)\"]\nproximal = \"a\"",
        "zero = [\"cos(84*deg)\", 0, \"sin(84*deg)\"]\nproximal = -0.2",
    );
    let err = parse(&text).unwrap_err();
    assert!(
        err.contains("proximal length of dyad `arm3` must be positive, found -0.2"),
        "{err}"
    );
}

#[test]
fn a_home_out_of_reach_is_located() {
    // Cranks of 0.20 m and distal links of 0.02 m reach [0.18, 0.22] m; the motors are
    // 0.25 m away.
    let text = edit("\nb = 0.25 ", "\nb = 0.02 ");
    let err = parse(&text).unwrap_err();
    assert!(
        err.contains("at home, dyad `arm1` cannot reach its far point: |P − B| = 0.250000 m"),
        "{err}"
    );
    assert!(err.contains("[0.180000, 0.220000]"), "{err}");
}

#[test]
fn a_home_at_the_fold_is_located() {
    // a + b = 0.25 = |P − B|: stretched out, the crank and the distal link aligned.
    let text = edit("\nb = 0.25 ", "\nb = 0.05 ");
    let err = parse(&text).unwrap_err();
    assert!(
        err.contains("dyad `arm1` is at its own singularity"),
        "{err}"
    );
}

#[test]
fn length_limb_fields_on_a_dyad_and_dyad_fields_on_a_length_limb_are_errors() {
    let text = edit(
        "name = \"arm1\"\nkind = \"dyad\"",
        "name = \"arm1\"\nkind = \"dyad\"\nlower_link = { mass = 1, com = 0.1, inertia_perpendicular = 0.01 }",
    );
    let err = parse(&text).unwrap_err();
    assert!(err.contains("a dyad limb has no `lower_link`"), "{err}");
    let text = edit(
        "name = \"arm2\"\nkind = \"dyad\"",
        "name = \"arm2\"\nkind = \"length\"",
    );
    let err = parse(&text).unwrap_err();
    assert!(err.contains("a length limb has no `axis`"), "{err}");
    let text = edit(
        "name = \"arm3\"\nkind = \"dyad\"",
        "name = \"arm3\"\nkind = \"crank\"",
    );
    let err = parse(&text).unwrap_err();
    assert!(err.contains("unknown limb kind `crank`"), "{err}");
}

#[test]
fn a_dyad_needs_three_joints_the_first_revolute() {
    // Only the driven joint must be revolute: arm3 (the last arm, before `# Direct`) as an
    // RUS arm parses and keeps its joints, and nothing else changes.
    let links = "proximal_link = { mass = 0.30, com = 0.08, inertia = 1.2e-3 }\n\
                 distal_link = { mass = 0.20, com = 0.12, inertia_perpendicular = 1.1e-3 }\n\n# Direct";
    let text = edit(
        &format!("joints = [\"revolute\", \"revolute\", \"revolute\"]\n{links}"),
        &format!("joints = [\"revolute\", \"universal\", \"spherical\"]\n{links}"),
    );
    let rus = parse(&text).expect("an RUS arm parses");
    let rrr = parse(FIVE_BAR).expect("the five-bar parses");
    assert_eq!(
        rus.dyads[2].joints,
        [EndJoint::Revolute, EndJoint::Universal, EndJoint::Spherical]
    );
    for i in 0..2 {
        assert_eq!(rus.dyads[i].joints, rrr.dyads[i].joints, "arm{}", i + 1);
    }
    assert_eq!(rus.dyads[2].name, "arm3");
    assert_eq!(rus.dyads[2].axis, rrr.dyads[2].axis);
    let text = FIVE_BAR.replacen(
        "joints = [\"revolute\", \"revolute\", \"revolute\"]",
        "joints = [\"spherical\", \"revolute\", \"revolute\"]",
        1,
    );
    let err = parse(&text).unwrap_err();
    assert!(
        err.contains("the driven joint of dyad `arm1` is not revolute"),
        "{err}"
    );
    let text = FIVE_BAR.replacen(
        "joints = [\"revolute\", \"revolute\", \"revolute\"]",
        "joints = [\"revolute\", \"revolute\"]",
        1,
    );
    let err = parse(&text).unwrap_err();
    assert!(
        err.contains("a dyad's `joints` needs 3 joints, found 2"),
        "{err}"
    );
}
