//! The reference spec parses and means what `shared/reference-mechanism.md` says.

use parakin_model::{
    Driven, EndJoint, JointKind, Mechanism, REFERENCE_SPEC, REFERENCE_SPEC_NAME, Role,
    Transmission, load, parse, reference,
};

fn close(actual: f64, expected: f64, what: &str) {
    assert!(
        (actual - expected).abs() < 1e-6,
        "{what}: {actual} != {expected}"
    );
}

fn close3(actual: [f64; 3], expected: [f64; 3], what: &str) {
    for i in 0..3 {
        close(actual[i], expected[i], &format!("{what}[{i}]"));
    }
}

fn mech() -> Mechanism {
    match parse(REFERENCE_SPEC, REFERENCE_SPEC_NAME) {
        Ok(m) => m,
        Err(e) => panic!("reference spec does not parse:\n{e}"),
    }
}

fn limb<'m>(m: &'m Mechanism, name: &str) -> &'m parakin_model::Limb {
    m.limbs
        .iter()
        .find(|l| l.name == name)
        .unwrap_or_else(|| panic!("no limb {name}"))
}

#[test]
fn reference_parses() {
    let m = mech();
    assert_eq!(m, reference());
    assert_eq!(m.name, "three_platform");
    assert!(m.description.contains("7 actuators, 5 DOF"));
    close3(m.gravity, [0.0, 0.0, -9.81], "gravity");
}

#[test]
fn parameters() {
    let m = mech();
    let p = |n: &str| m.parameter(n).unwrap_or_else(|| panic!("no parameter {n}"));
    close(p("lambda1"), 0.446165, "lambda1");
    close(p("lambda2"), 0.428571, "lambda2");
    close(p("k3"), 0.519173, "k3");
    close(p("a3"), 0.599490, "a3");
    // Declaration order is kept.
    let names: Vec<&str> = m.parameters.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(&names[..4], ["g", "a1", "b1", "k1"]);
    assert_eq!(names.len(), 18);
}

#[test]
fn coordinates() {
    let m = mech();
    let names: Vec<&str> = m.coordinates.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["beta", "phi", "s", "psi", "theta"]);
    assert_eq!(m.dof(), 5);
    assert_eq!(m.home(), [0.0, 0.0, 0.3, 0.0, 0.0]);
    assert_eq!(m.coordinates[2].range, [0.26, 0.34]);
    assert_eq!(m.coordinates[4].range, [-0.3, 0.3]);
}

#[test]
fn bodies() {
    let m = mech();
    let names: Vec<&str> = m.bodies.iter().map(|b| b.name.as_str()).collect();
    assert_eq!(names, ["D", "upr_lower", "upr_upper", "B", "A"]);
    assert!(m.bodies[0].inertia.is_none());
    let a = m.bodies[4]
        .inertia
        .unwrap_or_else(|| panic!("A has inertia"));
    assert_eq!(a.mass, 6.0);
    close3(a.com, [-0.030, 0.0, -0.020], "A com");
    assert_eq!(
        a.inertia_com,
        [[0.15, 0.0, 0.0], [0.0, 0.12, 0.0], [0.0, 0.0, 0.26]]
    );
    let ul = m.bodies[1]
        .inertia
        .unwrap_or_else(|| panic!("upr_lower has inertia"));
    assert_eq!(ul.inertia_com[2][2], 0.0);
}

#[test]
fn joints() {
    let m = mech();
    let names: Vec<&str> = m.joints.iter().map(|j| j.name.as_str()).collect();
    assert_eq!(names, ["D5", "upr_slider", "B5", "B6"]);
    let parents: Vec<(usize, usize)> = m.joints.iter().map(|j| (j.parent, j.child)).collect();
    assert_eq!(parents, [(0, 1), (1, 2), (2, 3), (3, 4)]);
    assert_eq!(
        m.joints[0].kind,
        JointKind::Universal {
            axes: [[0.0, 1.0, 0.0], [1.0, 0.0, 0.0]],
            coordinates: [0, 1]
        }
    );
    assert_eq!(
        m.joints[1].kind,
        JointKind::Prismatic {
            axis: [0.0, 0.0, 1.0],
            coordinate: 2
        }
    );
    assert_eq!(
        m.joints[3].kind,
        JointKind::Revolute {
            axis: [0.0, 1.0, 0.0],
            coordinate: 4
        }
    );
    close3(
        m.joints[3].child_point,
        [-0.346116, 0.0, -0.275],
        "B6 child_point",
    );
    assert_eq!(m.joints[3].parent_point, [0.0; 3]);
}

#[test]
fn points_and_limbs() {
    let m = mech();
    let names: Vec<&str> = m.limbs.iter().map(|l| l.name.as_str()).collect();
    assert_eq!(names, ["l3", "l4", "l5", "l6", "l1", "l2"]);
    let l3 = limb(&m, "l3");
    assert_eq!((l3.from.body, l3.to.body), (0, 3));
    close3(l3.from.point, [0.160173, 0.299, 0.0], "D1");
    close3(l3.to.point, [0.122286, 0.051, 0.0], "B1");
    assert_eq!(l3.end_joints, [EndJoint::Universal, EndJoint::Spherical]);
    close3(limb(&m, "l4").from.point, [0.160173, -0.299, 0.0], "D2");
    close3(limb(&m, "l5").from.point, [-0.198827, 0.153, 0.0], "D3");
    close3(limb(&m, "l5").to.point, [-0.091714, 0.1275, 0.0], "B3");
    close3(limb(&m, "l6").to.point, [-0.091714, -0.1275, 0.0], "B4");
    let l1 = limb(&m, "l1");
    close(l1.from.point[0], 0.519173, "C1 x");
    close3(l1.from.point, [0.519173, 0.153, 0.0], "C1");
    close3(l1.to.point, [0.173058, 0.299745, 0.0], "A1");
    assert_eq!((l1.from.body, l1.to.body), (0, 4));
    assert_eq!(l1.end_joints, [EndJoint::Revolute, EndJoint::Revolute]);
    close3(limb(&m, "l2").to.point, [0.173058, -0.299745, 0.0], "A2");
    for l in &m.limbs {
        assert_eq!(l.lower_link.mass, 1.2);
        assert_eq!(l.lower_link.com_distance, 0.10);
        assert_eq!(l.lower_link.inertia_perpendicular, 0.004);
        assert_eq!(l.upper_link.mass, 0.5);
        assert_eq!(l.upper_link.com_distance, 0.12);
        assert_eq!(l.upper_link.inertia_perpendicular, 0.002);
    }
}

#[test]
fn home_limb_lengths() {
    // shared/reference-mechanism.md: at home l3…l6 = 0.391075, 0.391075, 0.319567, 0.319567
    // and l1 = l2 = 0.593430, with O_B = (0, 0, 0.3) and O_A = (0.346116, 0, 0.575).
    let m = mech();
    let origin = |body: usize| match body {
        0 => [0.0; 3],
        3 => [0.0, 0.0, 0.3],
        4 => [0.346116, 0.0, 0.575],
        _ => panic!("unexpected body {body}"),
    };
    let world = |a: &parakin_model::Attachment| {
        let o = origin(a.body);
        [o[0] + a.point[0], o[1] + a.point[1], o[2] + a.point[2]]
    };
    let expected = [0.391075, 0.391075, 0.319567, 0.319567, 0.593430, 0.593430];
    for (l, e) in m.limbs.iter().zip(expected) {
        let (a, b) = (world(&l.from), world(&l.to));
        let len = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt();
        close(len, e, &l.name);
    }
}

#[test]
fn actuators() {
    let m = mech();
    let numbers: Vec<u32> = m.actuators.iter().map(|a| a.number).collect();
    assert_eq!(numbers, [1, 2, 3, 4, 5, 6, 7]);
    let names: Vec<&str> = m.actuators.iter().map(|a| a.name.as_str()).collect();
    assert_eq!(names, ["l3", "l4", "l5", "l6", "theta", "l1", "l2"]);
    assert_eq!(m.actuators[0].driven, Driven::Limb(0));
    assert_eq!(m.actuators[4].driven, Driven::Coordinate(4));
    assert_eq!(m.actuators[5].driven, Driven::Limb(4));
    assert_eq!(m.actuators[6].driven, Driven::Limb(5));
    let roles: Vec<Role> = m.actuators.iter().map(|a| a.role).collect();
    assert_eq!(roles[..5], [Role::Position; 5]);
    assert_eq!(roles[5..], [Role::Force; 2]);
    assert_eq!(m.actuators[4].limit, 60.0);
    assert_eq!(m.actuators[0].limit, 1000.0);
    let screw = m.actuators[0]
        .drive
        .unwrap_or_else(|| panic!("#1 has a drive"));
    assert_eq!(screw.transmission, Transmission::BallScrew { lead: 0.005 });
    assert_eq!(screw.efficiency, 0.9);
    assert_eq!(screw.rotor_inertia, 2.0e-5);
    assert_eq!(screw.viscous_damping, 2.0e-4);
    assert_eq!(screw.coulomb_friction, 0.005);
    assert_eq!(screw.stiffness, 2.0e6);
    assert_eq!(screw.damping, 500.0);
    let gear = m.actuators[4]
        .drive
        .unwrap_or_else(|| panic!("#5 has a drive"));
    assert_eq!(gear.transmission, Transmission::Gear { ratio: 100.0 });
    assert_eq!(gear.stiffness, 2.0e4);
    assert_eq!(gear.damping, 5.0);
}

#[test]
fn load_reads_the_file() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("specs/three_platform.toml");
    let m = load(&path).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(m, mech());
}

#[test]
fn load_reports_a_missing_file() {
    let path = std::path::Path::new("/nonexistent/dir/spec.toml");
    let e = load(path).expect_err("missing file");
    let text = e.to_string();
    assert!(
        text.starts_with("/nonexistent/dir/spec.toml: error: cannot read the spec file"),
        "{text}"
    );
    assert_eq!(e.diagnostics().len(), 1);
}
