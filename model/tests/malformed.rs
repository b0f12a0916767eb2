//! Malformed specs: each case is a small edit of the reference spec, and asserts the message
//! and the exact line and column of the diagnostic.

use parakin_model::{REFERENCE_SPEC, SpecError, parse};

const FILE: &str = "three_platform.toml";

/// The reference spec with `from` (which must occur exactly once) replaced by `to`.
fn edit(from: &str, to: &str) -> String {
    edits(&[(from, to)])
}

/// The reference spec with several unique replacements.
fn edits(pairs: &[(&str, &str)]) -> String {
    let mut s = REFERENCE_SPEC.to_string();
    for (from, to) in pairs {
        assert_eq!(s.matches(from).count(), 1, "`{from}` must occur once");
        s = s.replacen(from, to, 1);
    }
    s
}

fn errors(src: &str) -> SpecError {
    match parse(src, FILE) {
        Ok(_) => panic!("the edited spec parsed"),
        Err(e) => e,
    }
}

/// 1-based line and column of the start of `needle` (unique in `src`), plus `offset` chars.
fn at(src: &str, needle: &str, offset: usize) -> (usize, usize) {
    assert_eq!(src.matches(needle).count(), 1, "`{needle}` must occur once");
    let start = src.find(needle).unwrap_or(0);
    let before = &src[..start];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let column = src[line_start..start].chars().count() + 1 + offset;
    (line, column)
}

/// Asserts the spec fails with exactly `count` diagnostics, one of which contains
/// `message` at `position`; returns that diagnostic's hint.
#[track_caller]
fn expect(src: &str, count: usize, message: &str, position: (usize, usize)) -> Option<String> {
    let e = errors(src);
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
    assert_eq!(d.file, FILE);
    let prefix = format!("{FILE}:{}:{}: error: ", d.line, d.column);
    assert!(all.contains(&prefix), "{all}");
    d.hint.clone()
}

#[test]
fn toml_syntax_error() {
    let src = edit("a1 = 0.306", "a1 = = 0.306");
    expect(&src, 1, "extra `=`", at(&src, "= 0.306", 0));
}

#[test]
fn unknown_field() {
    let src = edit("name = \"B5\"\n", "name = \"B5\"\ndamping = 1\n");
    let hint = expect(
        &src,
        1,
        "unknown field `damping`",
        at(&src, "damping = 1", 0),
    );
    let hint = hint.unwrap_or_default();
    assert!(hint.contains("`parent_point`"), "{hint}");
    assert!(hint.starts_with("allowed fields are: "), "{hint}");
}

#[test]
fn unknown_top_level_table() {
    let src = edit("[limb_links]", "[limb_link]");
    let hint = expect(
        &src,
        1,
        "unknown field `limb_link`",
        at(&src, "limb_link]", 0),
    );
    assert!(hint.unwrap_or_default().contains("`limb_links`"));
}

#[test]
fn unknown_body() {
    let src = edit("parent = \"B\"", "parent = \"Bx\"");
    let hint = expect(&src, 1, "unknown body `Bx`", at(&src, "\"Bx\"", 0));
    assert_eq!(
        hint.as_deref(),
        Some("did you mean `B`? bodies are: D, upr_lower, upr_upper, B, A")
    );
}

#[test]
fn unknown_parameter_in_expression() {
    let src = edit("k3 = \"k1*(1 + lambda1)\"", "k3 = \"k1*(1 + lambda3)\"");
    let hint = expect(
        &src,
        1,
        "unknown parameter `lambda3`",
        at(&src, "lambda3", 0),
    );
    assert!(
        hint.unwrap_or_default()
            .starts_with("did you mean `lambda1`?")
    );
}

#[test]
fn unknown_parameter_outside_parameters() {
    let src = edit("\"-l8\"", "\"-l9\"");
    expect(&src, 1, "unknown parameter `l9`", at(&src, "l9", 0));
}

#[test]
fn expression_syntax_error() {
    let src = edit("\"2*k3/sqrt(3)\"", "\"2*k3//sqrt(3)\"");
    // The second `/`, inside the string.
    expect(
        &src,
        1,
        "expected a number, a name or `(`, found `/`",
        at(&src, "//sqrt", 1),
    );
}

#[test]
fn expression_unclosed_parenthesis() {
    let src = edit("\"2*k3/sqrt(3)\"", "\"2*k3/sqrt(3\"");
    expect(
        &src,
        1,
        "expected `)`, found the end of the expression",
        at(&src, "(3\"", 2),
    );
}

#[test]
fn duplicate_name() {
    let src = edit("name = \"B6\"", "name = \"B5\"");
    let hint = expect(
        &src,
        1,
        "duplicate joint name `B5`",
        at(&src, "\"B5\"\ntype = \"revolute\"\nparent = \"B\"", 0),
    );
    let first_line = at(REFERENCE_SPEC, "name = \"B5\"", 0).0;
    assert_eq!(
        hint,
        Some(format!("the first joint `B5` is at line {first_line}"))
    );
}

#[test]
fn duplicate_coordinate_name() {
    let src = edit("name = \"phi\"", "name = \"beta\"");
    // The duplicate, and `phi` used by D5 is now unknown.
    expect(
        &src,
        2,
        "duplicate coordinate name `beta`",
        at(
            &src,
            "\"beta\"\nhome = 0\nrange = [-0.2, 0.2]\n\n[[coordinate]]\nname = \"s\"",
            0,
        ),
    );
}

#[test]
fn zero_length_axis() {
    let src = edit("axis = [1, 0, 0]", "axis = [0, 0, 0]");
    expect(
        &src,
        1,
        "axis has zero length",
        at(&src, "axis = [0, 0, 0]", 7),
    );
}

#[test]
fn body_not_reached() {
    let src = edit(
        "[[body]]\nname = \"A\"",
        "[[body]]\nname = \"E\"\nmass = 1\ncom = [0, 0, 0]\ninertia = [1, 1, 1]\n\n[[body]]\nname = \"A\"",
    );
    let hint = expect(
        &src,
        1,
        "body `E` is not reached from the fixed body `D`",
        at(&src, "\"E\"", 0),
    );
    assert!(
        hint.unwrap_or_default()
            .contains("no joint has it as its child")
    );
}

#[test]
fn cycle_in_the_tree() {
    let src = edit("parent = \"upr_lower\"", "parent = \"A\"");
    expect(
        &src,
        1,
        "joints `upr_slider`, `B5`, `B6` form a cycle: `A` -> `upr_upper` -> `B` -> `A`",
        at(&src, "\"upr_slider\"", 0),
    );
}

#[test]
fn joint_with_the_fixed_body_as_child() {
    let src = edit("child = \"upr_lower\"", "child = \"D\"");
    expect(
        &src,
        1,
        "joint `D5` has the fixed body `D` as its child",
        at(&src, "child = \"D\"", 8),
    );
}

#[test]
fn body_with_two_parent_joints() {
    let src = edit("child = \"A\"", "child = \"upr_upper\"");
    // upr_upper is the child of upr_slider and B6; tree errors stop the reachability check.
    expect(
        &src,
        1,
        "body `upr_upper` is already the child of joint `upr_slider`",
        at(&src, "child = \"upr_upper\"\naxis = [0, 1, 0]", 8),
    );
}

#[test]
fn cycle_in_the_parameters() {
    let src = edit("k1 = 0.359", "k1 = \"k3 / 1.446\"");
    let hint = expect(
        &src,
        1,
        "parameters form a cycle: `k1` -> `k3` -> `k1`",
        at(&src, "k3 = \"k1*", 6),
    );
    assert!(hint.unwrap_or_default().contains("cannot depend on itself"));
}

#[test]
fn parameter_depending_on_itself() {
    let src = edit("g = 9.81", "g = \"2*g\"");
    expect(
        &src,
        1,
        "parameters form a cycle: `g` -> `g`",
        at(&src, "\"2*g\"", 3),
    );
}

#[test]
fn limb_with_both_ends_on_one_body() {
    let src = edit("to = \"B1\"", "to = \"D2\"");
    expect(
        &src,
        1,
        "limb `l3` has both ends on body `D`",
        at(&src, "to = \"D2\"", 5),
    );
}

#[test]
fn actuator_count_below_dof() {
    let cut = REFERENCE_SPEC
        .find("[[actuator]]\nnumber = 5")
        .unwrap_or(REFERENCE_SPEC.len());
    let src = REFERENCE_SPEC[..cut].to_string();
    expect(
        &src,
        1,
        "actuator count 4 is below the 5 degrees of freedom",
        at(&src, "number = 4", 9),
    );
}

#[test]
fn actuator_numbering_gap() {
    let src = edit("number = 7", "number = 8");
    expect(
        &src,
        1,
        "actuator number 8 leaves a gap: 7 is missing",
        at(&src, "number = 8", 9),
    );
}

#[test]
fn duplicate_actuator_number() {
    let src = edit("number = 7", "number = 6");
    let hint = expect(
        &src,
        1,
        "duplicate actuator number 6",
        at(&src, "6\nlimb = \"l2\"", 0),
    );
    let first = at(REFERENCE_SPEC, "number = 6", 0).0;
    assert_eq!(
        hint,
        Some(format!("the first actuator #6 is at line {first}"))
    );
}

#[test]
fn actuator_number_zero() {
    let src = edit("number = 1\n", "number = 0\n");
    // Zero is not positive, and then 1 is missing.
    expect(
        &src,
        1,
        "actuator number 0 is not positive",
        at(&src, "number = 0", 9),
    );
}

#[test]
fn coordinate_used_twice() {
    let src = edit(
        "coordinate = \"theta\"\n# The joint",
        "coordinate = \"psi\"\n# The joint",
    );
    let hint = expect(
        &src,
        2,
        "coordinate `psi` is already used by joint `B5`",
        at(&src, "\"psi\"\n# The joint", 0),
    );
    assert!(hint.unwrap_or_default().contains("line 114"));
    expect(
        &src,
        2,
        "coordinate `theta` is not used by any joint",
        at(&src, "\"theta\"\nhome", 0),
    );
}

#[test]
fn unused_coordinate() {
    let src = edit(
        "[[body]]\nname = \"D\"",
        "[[coordinate]]\nname = \"spare\"\nhome = 0\n\n[[body]]\nname = \"D\"",
    );
    // And, counted as a degree of freedom, it has no position actuator.
    expect(
        &src,
        2,
        "coordinate `spare` is not used by any joint",
        at(&src, "\"spare\"", 0),
    );
}

#[test]
fn negative_mass() {
    let src = edit("mass = 4.0", "mass = -4.0");
    expect(
        &src,
        1,
        "mass of body `B` must not be negative, found -4",
        at(&src, "-4.0", 0),
    );
}

#[test]
fn a_massless_body_is_valid() {
    // A massless carriage is allowed by validation; whether every coordinate still moves
    // some inertia is the code generator's check of M at home.
    let src = edit("mass = 4.0", "mass = 0");
    let src = src.replacen("inertia = [0.012, 0.016, 0.027]", "inertia = [0, 0, 0]", 1);
    parakin_model::parse(&src, FILE).unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn division_by_zero() {
    let src = edit(
        "\"(2*a2 + b2) / (3*(a2 + b2))\"",
        "\"(2*a2 + b2) / (3*(a2 - a2))\"",
    );
    // The whole division, from its first character inside the string.
    expect(
        &src,
        1,
        "division by zero",
        at(&src, "(2*a2 + b2) / (3*(a2 - a2))", 0),
    );
}

#[test]
fn division_by_zero_in_a_value() {
    let src = edit("limit = 60", "limit = \"60 * (1/(g - g))\"");
    expect(&src, 1, "division by zero", at(&src, "1/(g - g)", 0));
}

#[test]
fn square_root_of_a_negative_number() {
    let src = edit("\"2*k3/sqrt(3)\"", "\"2*k3/sqrt(-3)\"");
    expect(
        &src,
        1,
        "square root of a negative number",
        at(&src, "sqrt(-3)", 0),
    );
}

#[test]
fn home_outside_range() {
    let src = edit("home = 0.300", "home = 0.400");
    expect(
        &src,
        1,
        "home 0.4 of coordinate `s` is outside its range [0.26, 0.34]",
        at(&src, "0.400", 0),
    );
}

#[test]
fn empty_range() {
    let src = edit("range = [0.26, 0.34]", "range = [0.34, 0.26]");
    expect(
        &src,
        1,
        "range of coordinate `s` is empty",
        at(&src, "[0.34, 0.26]", 0),
    );
}

#[test]
fn both_limb_and_coordinate() {
    let src = edit("limb = \"l3\"", "limb = \"l3\"\ncoordinate = \"beta\"");
    expect(
        &src,
        1,
        "actuator #1 has both `limb` and `coordinate`",
        at(&src, "\"beta\"\nrole", 0),
    );
}

#[test]
fn unknown_drive() {
    let src = edit("drive = \"joint_gear\"", "drive = \"joint_gears\"");
    let hint = expect(
        &src,
        1,
        "unknown drive `joint_gears`",
        at(&src, "\"joint_gears\"", 0),
    );
    assert_eq!(
        hint.as_deref(),
        Some("did you mean `joint_gear`? drives are: ball_screw, joint_gear")
    );
}

#[test]
fn two_fixed_bodies() {
    let src = edit(
        "[[body]]\nname = \"B\"",
        "[[body]]\nname = \"E\"\nfixed = true\n\n[[body]]\nname = \"B\"",
    );
    let hint = expect(
        &src,
        1,
        "body `E` is fixed, but `D` is fixed already",
        at(&src, "true\n\n[[body]]\nname = \"B\"", 0),
    );
    assert!(hint.unwrap_or_default().contains("line 64"));
}

#[test]
fn no_fixed_body() {
    let src = edit(
        "fixed = true\n",
        "mass = 1\ncom = [0, 0, 0]\ninertia = [1, 1, 1]\n",
    );
    expect(&src, 1, "no fixed body", at(&src, "name = \"D\"\n", 7));
}

#[test]
fn wrong_vector_length() {
    let src = edit("com = [0, 0, 0]", "com = [0, 0]");
    let hint = expect(
        &src,
        1,
        "`com` needs 3 values, found 2",
        at(&src, "[0, 0]", 0),
    );
    assert_eq!(hint.as_deref(), Some("write `com = [0, 0, 0]`"));
}

#[test]
fn wrong_inertia_length() {
    let src = edit(
        "inertia = [0.012, 0.016, 0.027]",
        "inertia = [0.012, 0.016]",
    );
    expect(
        &src,
        1,
        "`inertia` needs 3 or 6 values, found 2",
        at(&src, "[0.012, 0.016]", 0),
    );
}

#[test]
fn inertia_not_positive_semidefinite() {
    let src = edit(
        "inertia = [0.012, 0.016, 0.027]",
        "inertia = [0.012, 0.016, 0.027, 0.1, 0, 0]",
    );
    expect(
        &src,
        1,
        "inertia of body `B` is not positive semidefinite",
        at(&src, "[0.012, 0.016, 0.027, 0.1", 0),
    );
}

#[test]
fn inertia_triangle_inequality() {
    let src = edit(
        "inertia = [0.012, 0.016, 0.027]",
        "inertia = [0.012, 0.016, 0.030]",
    );
    expect(
        &src,
        1,
        "violates the triangle inequality: Ixx + Iyy = 0.028 < Izz = 0.03",
        at(&src, "[0.012, 0.016, 0.030]", 0),
    );
}

#[test]
fn type_mismatch() {
    let src = edit("mass = 4.0", "mass = true");
    expect(
        &src,
        1,
        "expected a number or a string holding an expression",
        at(&src, "true\ncom", 0),
    );
}

#[test]
fn unknown_joint_type() {
    let src = edit("type = \"prismatic\"", "type = \"sliding\"");
    let hint = expect(
        &src,
        1,
        "unknown joint type `sliding`",
        at(&src, "\"sliding\"", 0),
    );
    assert!(hint.unwrap_or_default().contains("\"prismatic\""));
}

#[test]
fn field_of_another_joint_type() {
    let src = edit("axis = [0, 0, 1]", "axes = [[0, 0, 1], [1, 0, 0]]");
    // `axes` does not apply to a prismatic joint, which lacks its `axis`.
    expect(
        &src,
        2,
        "a prismatic joint has no `axes`",
        at(&src, "[[0, 0, 1]", 0),
    );
}

#[test]
fn unknown_point() {
    let src = edit("from = \"D4\"", "from = \"D7\"");
    expect(&src, 1, "unknown point `D7`", at(&src, "\"D7\"", 0));
}

#[test]
fn unknown_coordinate() {
    let src = edit("coordinate = \"psi\"", "coordinate = \"psy\"");
    let hint = expect(&src, 1, "unknown coordinate `psy`", at(&src, "\"psy\"", 0));
    assert!(hint.unwrap_or_default().starts_with("did you mean `psi`?"));
}

#[test]
fn limb_without_links() {
    let src = edit("lower = { mass", "# lower = { mass");
    expect(
        &src,
        6,
        "limb `l3` has no lower link",
        at(&src, "\"l3\"\nfrom", 0),
    );
}

#[test]
fn bad_efficiency() {
    let src = edit(
        "ratio = 100\nefficiency = 0.9",
        "ratio = 100\nefficiency = 1.5",
    );
    expect(
        &src,
        1,
        "efficiency of drive `joint_gear` must be in (0, 1], found 1.5",
        at(&src, "1.5", 0),
    );
}

#[test]
fn transmission_without_its_ratio() {
    let src = edit("ratio = 100\n", "");
    expect(
        &src,
        1,
        "a gear transmission needs `ratio`",
        at(&src, "\"gear\"", 0),
    );
}

#[test]
fn bad_mechanism_name() {
    let src = edit("name = \"three_platform\"", "name = \"ThreePlatform\"");
    expect(
        &src,
        1,
        "mechanism name `ThreePlatform` is not a snake_case Rust identifier",
        at(&src, "\"ThreePlatform\"", 0),
    );
}

#[test]
fn missing_field() {
    let src = edit(
        "role = \"force\"\nlimit = 1000\ndrive = \"ball_screw\"\n\n[[actuator]]\nnumber = 7",
        "limit = 1000\ndrive = \"ball_screw\"\n\n[[actuator]]\nnumber = 7",
    );
    let e = errors(&src);
    assert_eq!(e.diagnostics().len(), 1, "{e}");
    assert!(
        e.diagnostics()[0].message.contains("missing field `role`"),
        "{e}"
    );
}

#[test]
fn expression_nested_too_deeply() {
    let deep = format!("\"{}1{}\"", "(".repeat(200), ")".repeat(200));
    let src = edit("g = 9.81", &format!("g = {deep}"));
    expect(&src, 1, "nested too deeply", at(&src, "g = \"(", 5 + 64));
}

#[test]
fn several_errors_of_one_phase_are_reported_together() {
    let src = edits(&[
        ("parent = \"B\"", "parent = \"Bx\""),
        ("\"-l8\"", "\"-l9\""),
        ("drive = \"joint_gear\"", "drive = \"joint_gears\""),
        ("from = \"D4\"", "from = \"D7\""),
    ]);
    let e = errors(&src);
    let messages: Vec<&str> = e.diagnostics().iter().map(|d| d.message.as_str()).collect();
    assert_eq!(
        messages,
        [
            "unknown body `Bx`",
            "unknown parameter `l9`",
            "unknown point `D7`",
            "unknown drive `joint_gears`",
        ]
    );
    let text = e.to_string();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 4);
    let (line, column) = at(&src, "\"Bx\"", 0);
    assert!(
        lines[0].starts_with(&format!(
            "{FILE}:{line}:{column}: error: unknown body `Bx` — hint: did you mean `B`?"
        )),
        "{}",
        lines[0]
    );
}

#[test]
fn several_validation_errors_are_reported_together() {
    let src = edits(&[
        ("mass = 4.0", "mass = -4.0"),
        ("axis = [1, 0, 0]", "axis = [0, 0, 0]"),
        ("number = 7", "number = 6"),
    ]);
    let e = errors(&src);
    assert_eq!(e.diagnostics().len(), 3, "{e}");
}

#[test]
fn renders_with_miette() {
    let src = edits(&[
        ("parent = \"B\"", "parent = \"Bx\""),
        ("\"-l8\"", "\"-l9\""),
    ]);
    let e = errors(&src);
    let mut out = String::new();
    miette::GraphicalReportHandler::new_themed(miette::GraphicalTheme::unicode_nocolor())
        .render_report(&mut out, &e)
        .unwrap_or_else(|_| panic!("render"));
    assert!(out.contains("unknown body `Bx`"), "{out}");
    assert!(out.contains("did you mean `B`?"), "{out}");
    assert!(out.contains("parent = \"Bx\""), "{out}");
    let single = errors(&edit("parent = \"B\"", "parent = \"Bx\""));
    let mut out = String::new();
    miette::GraphicalReportHandler::new_themed(miette::GraphicalTheme::unicode_nocolor())
        .render_report(&mut out, &single)
        .unwrap_or_else(|_| panic!("render"));
    assert!(out.contains(&format!("[{FILE}:")), "{out}");
    assert!(out.contains("help: did you mean `B`?"), "{out}");
}

/// The reference spec with actuator #5 (`theta`) given `stroke = …` (written as is).
fn with_stroke(stroke: &str) -> String {
    edit(
        "limit = 60\ndrive = \"joint_gear\"",
        &format!("limit = 60\ndrive = \"joint_gear\"\nstroke = {stroke}"),
    )
}

#[test]
fn stroke_is_parsed_and_defaults_to_unbounded() {
    let m = parse(&with_stroke("[\"-0.25\", 0.25]"), FILE).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(m.actuators[4].stroke, Some([-0.25, 0.25]));
    assert_eq!(m.actuators[4].stroke_or_unbounded(), [-0.25, 0.25]);
    assert_eq!(m.actuators[0].stroke, None);
    assert_eq!(
        m.actuators[0].stroke_or_unbounded(),
        [f64::NEG_INFINITY, f64::INFINITY]
    );
    // Expressions in the parameters work as everywhere else.
    let m = parse(&with_stroke("[\"-l8\", \"l8\"]"), FILE).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(m.actuators[4].stroke, Some([-0.275, 0.275]));
}

#[test]
fn empty_stroke() {
    let src = with_stroke("[0.3, -0.3]");
    let hint = expect(
        &src,
        1,
        "stroke of actuator #5 is empty: min 0.3 is not below max -0.3",
        at(&src, "[0.3, -0.3]", 0),
    );
    assert!(hint.unwrap_or_default().contains("min < max"));
    let src = with_stroke("[0.3, 0.3]");
    expect(
        &src,
        1,
        "stroke of actuator #5 is empty",
        at(&src, "[0.3, 0.3]", 0),
    );
}

#[test]
fn stroke_needs_two_values() {
    let src = with_stroke("[0.3]");
    let hint = expect(
        &src,
        1,
        "`stroke` needs 2 values, found 1",
        at(&src, "[0.3]", 0),
    );
    assert_eq!(hint.as_deref(), Some("write `stroke = [min, max]`"));
}

#[test]
fn stroke_must_be_finite() {
    let src = with_stroke("[-inf, 0.3]");
    expect(&src, 1, "value `-inf` is not finite", at(&src, "-inf", 0));
    let src = with_stroke("[0, \"1/0\"]");
    let e = errors(&src);
    assert_eq!(e.diagnostics().len(), 1, "{e}");
    let d = &e.diagnostics()[0];
    // Inside the string: at the expression's first character.
    assert_eq!((d.line, d.column), at(&src, "\"1/0\"", 1), "{e}");
    assert!(d.message.contains("division by zero"), "{e}");
}

#[test]
fn stroke_is_a_list_of_numbers() {
    let src = with_stroke("0.3");
    let e = errors(&src);
    assert_eq!(e.diagnostics().len(), 1, "{e}");
    assert_eq!(
        e.diagnostics()[0].line,
        at(&src, "stroke = 0.3", 0).0,
        "{e}"
    );
}
