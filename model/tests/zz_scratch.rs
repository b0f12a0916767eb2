use parakin_model::{REFERENCE_SPEC, parse};
#[test]
fn show() {
    let cases: &[(&str, &str)] = &[
        ("a1 = 0.306", "a1 = = 0.306"),
        ("name = \"B5\"\n", "name = \"B5\"\ndamping = 1\n"),
        ("[limb_links]", "[limb_link]"),
        ("mass = 4.0", "mass = true"),
        ("number = 1\n", "number = 1.5\n"),
        (
            "role = \"force\"\nlimit = 1000\ndrive = \"ball_screw\"\n\n[[actuator]]\nnumber = 7",
            "limit = 1000\ndrive = \"ball_screw\"\n\n[[actuator]]\nnumber = 7",
        ),
        ("[mechanism]", "[mechanismx]"),
        (
            "gravity = [0, 0, \"-g\"]",
            "gravity = [0, 0, \"-g\"]\ngravity = 1",
        ),
        ("D1 = {", "D2 = {"),
        ("fixed = true", "fixed = 1"),
        (
            "joints = [\"universal\", \"spherical\"]\n\n[[limb]]\nname = \"l4\"",
            "joints = [\"universal\", \"sphere\"]\n\n[[limb]]\nname = \"l4\"",
        ),
        ("k1 = 0.359", "k1 = \"k3 / 1.446\""),
    ];
    for (a, b) in cases {
        let src = REFERENCE_SPEC.replacen(a, b, 1);
        match parse(&src, "t.toml") {
            Ok(_) => println!("OK?? {b}"),
            Err(e) => println!("{e}\n"),
        }
    }
    let src = REFERENCE_SPEC
        .replacen("parent = \"B\"", "parent = \"Bx\"", 1)
        .replacen("\"-l8\"", "\"-l9\"", 1);
    let e = parse(&src, "t.toml").unwrap_err();
    let mut out = String::new();
    miette::GraphicalReportHandler::new_themed(miette::GraphicalTheme::unicode_nocolor())
        .render_report(&mut out, &e)
        .unwrap();
    println!("{out}");
}
