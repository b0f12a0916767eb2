//! Features of the spec format the reference spec does not exercise.

use parakin_model::{Driven, JointKind, Role, parse};

const PENDULUM: &str = r#"
[mechanism]
name = "pendulum"
gravity = [0, 0, -9.81]

[parameters]
len = "2*half"          # declared before what it uses
half = 0.5
angle = "atan2(1, 1) * 4 / pi"

[[coordinate]]
name = "q"
home = 0.1              # no range: [home - 0.2, home + 0.2]

[[body]]
name = "link"
mass = 1
com = [0, 0, "-half"]
inertia = [0.1, 0.2, 0.25, 0.001, 0.002, 0.003]

[[body]]
name = "ground"         # the fixed body need not come first
fixed = true

[[joint]]
name = "hinge"
type = "revolute"
parent = "ground"
child = "link"
parent_point = [0, 0, "len"]
axis = [0, 2, 0]        # normalised
coordinate = "q"

[[actuator]]
number = 1
coordinate = "q"
role = "position"
limit = 10
"#;

#[test]
fn minimal_spec() {
    let m = parse(PENDULUM, "pendulum.toml").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(m.name, "pendulum");
    assert_eq!(m.description, "");
    assert_eq!(
        m.parameters,
        [
            ("len".to_string(), 1.0),
            ("half".to_string(), 0.5),
            ("angle".to_string(), 1.0)
        ]
    );
    let range = m.coordinates[0].range;
    assert!((range[0] + 0.1).abs() < 1e-15 && (range[1] - 0.3).abs() < 1e-15);
    assert_eq!(m.bodies[0].name, "ground");
    assert_eq!(m.bodies[1].name, "link");
    let link = m.bodies[1].inertia.unwrap_or_else(|| panic!("inertia"));
    assert_eq!(link.com, [0.0, 0.0, -0.5]);
    assert_eq!(
        link.inertia_com,
        [
            [0.1, 0.001, 0.002],
            [0.001, 0.2, 0.003],
            [0.002, 0.003, 0.25]
        ]
    );
    let j = &m.joints[0];
    assert_eq!((j.parent, j.child), (0, 1));
    assert_eq!(j.parent_point, [0.0, 0.0, 1.0]);
    assert_eq!(
        j.kind,
        JointKind::Revolute {
            axis: [0.0, 1.0, 0.0],
            coordinate: 0
        }
    );
    let a = &m.actuators[0];
    assert_eq!(a.name, "q");
    assert_eq!(a.driven, Driven::Coordinate(0));
    assert_eq!(a.role, Role::Position);
    assert!(a.drive.is_none());
    assert!(m.limbs.is_empty());
}

const TREE: &str = r#"
[mechanism]
name = "tree"
description = "joints written leaves first"
gravity = [0, 0, 0]

[[coordinate]]
name = "u1"
home = 0
[[coordinate]]
name = "u2"
home = 0
[[coordinate]]
name = "x"
home = 0
[[coordinate]]
name = "y"
home = 0
[[coordinate]]
name = "z"
home = 0
[[coordinate]]
name = "rx"
home = 0
[[coordinate]]
name = "ry"
home = 0
[[coordinate]]
name = "rz"
home = 0
[[coordinate]]
name = "p"
home = 0.5
range = [0, 1]

[[body]]
name = "c"
mass = 1
com = [0, 0, 0]
inertia = [1, 1, 1]
[[body]]
name = "b"
mass = 1
com = [0, 0, 0]
inertia = [1, 1, 1]
[[body]]
name = "base"
fixed = true
[[body]]
name = "a"
mass = 1
com = [0, 0, 0]
inertia = [1, 1, 1]
[[body]]
name = "f"
mass = 1
com = [0, 0, 0]
inertia = [1, 1, 1]

[[joint]]
name = "jc"
type = "prismatic"
parent = "b"
child = "c"
axis = [0, 0, -3]
coordinate = "p"
[[joint]]
name = "jb"
type = "universal"
parent = "a"
child = "b"
axes = [[1, 0, 0], [0, 1, 0]]
coordinates = ["u1", "u2"]
[[joint]]
name = "jf"
type = "free"
parent = "base"
child = "f"
coordinates = ["x", "y", "z", "rx", "ry", "rz"]
[[joint]]
name = "ja"
type = "free"
parent = "f"
child = "a"
coordinates = ["x", "y", "z", "rx", "ry", "rz"]

[points]
p1 = { body = "base", at = [0, 0, 0] }
p2 = { body = "c", at = [0, 0, 1] }

[limb_links]
upper = { mass = 1, com = 0.5, inertia_perpendicular = 0.1 }

[[limb]]
name = "strut"
from = "p1"
to = "p2"
joints = ["spherical", "universal"]
lower_link = { mass = 2, com = 0.25, inertia_perpendicular = 0.2 }
"#;

#[test]
fn joints_are_ordered_parent_first() {
    // `ja` reuses the free joint's coordinates: fix that first.
    let spec = TREE.replacen(
        "name = \"ja\"\ntype = \"free\"\nparent = \"f\"\nchild = \"a\"\ncoordinates = [\"x\", \"y\", \"z\", \"rx\", \"ry\", \"rz\"]",
        "name = \"ja\"\ntype = \"revolute\"\nparent = \"f\"\nchild = \"a\"\naxis = [0, 0, 1]\ncoordinate = \"q\"",
        1,
    );
    let spec = spec.replacen(
        "[[body]]\nname = \"c\"",
        "[[coordinate]]\nname = \"q\"\nhome = 0\n\n[[body]]\nname = \"c\"",
        1,
    );
    let spec = spec + "[[actuator]]\nnumber = 1\nlimb = \"strut\"\nrole = \"position\"\nlimit = 1\n"
        + &(2..=10)
            .map(|n| format!("[[actuator]]\nnumber = {n}\nname = \"m{n}\"\ncoordinate = \"{}\"\nrole = \"position\"\nlimit = 1\n",
                ["u1", "u2", "x", "y", "z", "rx", "ry", "rz", "q"][n - 2]))
            .collect::<String>();
    let m = parse(&spec, "tree.toml").unwrap_or_else(|e| panic!("{e}"));
    let bodies: Vec<&str> = m.bodies.iter().map(|b| b.name.as_str()).collect();
    assert_eq!(bodies, ["base", "c", "b", "a", "f"]);
    let joints: Vec<&str> = m.joints.iter().map(|j| j.name.as_str()).collect();
    assert_eq!(joints, ["jf", "ja", "jb", "jc"]);
    for (i, j) in m.joints.iter().enumerate() {
        assert!(
            j.parent == 0 || m.joints[..i].iter().any(|e| e.child == j.parent),
            "{} before its parent",
            j.name
        );
    }
    assert_eq!(
        m.joints[0].kind,
        JointKind::Free {
            coordinates: [2, 3, 4, 5, 6, 7]
        }
    );
    assert_eq!(
        m.joints[3].kind,
        JointKind::Prismatic {
            axis: [0.0, 0.0, -1.0],
            coordinate: 8
        }
    );
    let strut = &m.limbs[0];
    assert_eq!((strut.from.body, strut.to.body), (0, 1));
    assert_eq!(strut.lower_link.mass, 2.0);
    assert_eq!(strut.lower_link.com_distance, 0.25);
    assert_eq!(strut.upper_link.mass, 1.0);
    assert_eq!(m.actuators.len(), 10);
    assert_eq!(m.actuators[1].name, "m2");
}

#[test]
fn shared_coordinates_are_reported_once_each() {
    let spec = TREE.to_string();
    let e = parse(&spec, "tree.toml").expect_err("x..rz used twice");
    let used: Vec<&str> = e
        .diagnostics()
        .iter()
        .map(|d| d.message.as_str())
        .filter(|m| m.contains("already used by joint `jf`"))
        .collect();
    assert_eq!(used.len(), 6, "{e}");
}

#[test]
fn expressions_written_with_escapes_point_at_the_whole_string() {
    let spec = PENDULUM.replacen("len = \"2*half\"", "len = \"2*hal\\u0066 + nope\"", 1);
    let e = parse(&spec, "p.toml").expect_err("unknown name");
    let d = &e.diagnostics()[0];
    assert_eq!(d.message, "unknown parameter `nope`");
    // Offsets inside an escaped string do not map one to one: the whole value is marked.
    assert_eq!((d.line, d.column), (7, 7));
}

#[test]
fn literal_strings_map_columns() {
    let spec = PENDULUM.replacen("len = \"2*half\"", "len = '2*half + nope'", 1);
    let e = parse(&spec, "p.toml").expect_err("unknown name");
    let d = &e.diagnostics()[0];
    assert_eq!((d.line, d.column), (7, 17));
}

#[test]
fn non_finite_numbers_are_rejected() {
    let spec = PENDULUM.replacen("limit = 10", "limit = inf", 1);
    let e = parse(&spec, "p.toml").expect_err("inf");
    assert_eq!(e.diagnostics()[0].message, "value `inf` is not finite");
}

#[test]
fn reserved_parameter_names() {
    let spec = PENDULUM.replacen("half = 0.5", "half = 0.5\npi = 3", 1);
    let e = parse(&spec, "p.toml").expect_err("pi");
    assert_eq!(
        e.diagnostics()[0].message,
        "parameter name `pi` is reserved"
    );
}
