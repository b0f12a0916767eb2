//! The export checked without MuJoCo: well-formed XML, element counts, loops closed at
//! home, MuJoCo's joint semantics reproducing the model's kinematics at any configuration,
//! escaping, refused inputs.

use super::bodies::rotation;
use super::{MjcfOptions, mjcf};
use crate::{ExportError, number};
use nalgebra::{Isometry3, Point3, Quaternion, Translation3, Unit, UnitQuaternion, Vector3};
use parakin_model::tree_kinematics::body_poses;
use parakin_model::{Driven, Mechanism};
use parakin_sim::evaluator::{Evaluator, Reference};

/// An element of a parsed document.
#[derive(Debug)]
struct Node {
    name: String,
    attributes: Vec<(String, String)>,
    children: Vec<Node>,
}

impl Node {
    fn attr(&self, key: &str) -> Option<&str> {
        self.attributes
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }

    fn numbers(&self, key: &str) -> Vec<f64> {
        self.attr(key)
            .unwrap_or_else(|| panic!("<{}> has no `{key}`", self.name))
            .split_whitespace()
            .map(|x| x.parse().expect("a number"))
            .collect()
    }

    /// Every descendant named `name`, in document order.
    fn all<'a>(&'a self, name: &str, out: &mut Vec<&'a Node>) {
        for c in &self.children {
            if c.name == name {
                out.push(c);
            }
            c.all(name, out);
        }
    }

    fn count(&self, name: &str) -> usize {
        let mut v = Vec::new();
        self.all(name, &mut v);
        v.len()
    }

    fn find(&self, name: &str, key: &str, value: &str) -> &Node {
        let mut v = Vec::new();
        self.all(name, &mut v);
        let hits: Vec<&Node> = v
            .into_iter()
            .filter(|n| n.attr(key) == Some(value))
            .collect();
        assert_eq!(hits.len(), 1, "<{name} {key}=\"{value}\">");
        hits[0]
    }
}

fn unescape(s: &str) -> Result<String, String> {
    let mut out = String::new();
    let mut rest = s;
    while let Some(i) = rest.find(['&', '<']) {
        out.push_str(&rest[..i]);
        if rest[i..].starts_with('<') {
            return Err(format!("raw `<` in `{s}`"));
        }
        let end = rest[i..].find(';').ok_or(format!("bare `&` in `{s}`"))? + i;
        let entity = &rest[i + 1..end];
        out.push(match entity {
            "amp" => '&',
            "lt" => '<',
            "gt" => '>',
            "quot" => '"',
            "apos" => '\'',
            e if e.starts_with('#') => e[1..]
                .parse::<u32>()
                .ok()
                .and_then(char::from_u32)
                .ok_or(format!("bad character reference &{e};"))?,
            e => return Err(format!("unknown entity &{e};")),
        });
        rest = &rest[end + 1..];
    }
    out.push_str(rest);
    Ok(out)
}

/// A minimal, strict XML parser for the writer's output: elements, attributes in
/// double quotes, comments, whitespace between elements (no text content).
fn parse(xml: &str) -> Result<Node, String> {
    let name_end = |s: &str| {
        s.find(|c: char| c.is_whitespace() || c == '>' || c == '/' || c == '=')
            .unwrap_or(s.len())
    };
    let mut stack = vec![Node {
        name: "#document".into(),
        attributes: vec![],
        children: vec![],
    }];
    let mut rest = xml.trim_start();
    while !rest.is_empty() {
        if let Some(r) = rest.strip_prefix("<!--") {
            let end = r.find("-->").ok_or("unterminated comment")?;
            if r[..end].contains("--") {
                return Err("`--` inside a comment".into());
            }
            rest = &r[end + 3..];
        } else if let Some(r) = rest.strip_prefix("</") {
            let n = name_end(r);
            let name = &r[..n];
            let r = r[n..].trim_start();
            rest = r.strip_prefix('>').ok_or("bad end tag")?;
            let node = stack.pop().ok_or("unbalanced")?;
            if node.name != name {
                return Err(format!("</{name}> closes <{}>", node.name));
            }
            stack.last_mut().ok_or("unbalanced")?.children.push(node);
        } else if let Some(r) = rest.strip_prefix('<') {
            let n = name_end(r);
            let mut node = Node {
                name: r[..n].to_string(),
                attributes: vec![],
                children: vec![],
            };
            if node.name.is_empty() {
                return Err("empty element name".into());
            }
            let mut r = &r[n..];
            loop {
                r = r.trim_start();
                if let Some(after) = r.strip_prefix("/>") {
                    stack.last_mut().ok_or("unbalanced")?.children.push(node);
                    rest = after;
                    break;
                }
                if let Some(after) = r.strip_prefix('>') {
                    stack.push(node);
                    rest = after;
                    break;
                }
                let k = name_end(r);
                let key = r[..k].to_string();
                let after = r[k..]
                    .strip_prefix("=\"")
                    .ok_or(format!("attribute `{key}` is not `key=\"value\"`"))?;
                let end = after.find('"').ok_or("unterminated attribute")?;
                if key.is_empty() || node.attributes.iter().any(|(x, _)| *x == key) {
                    return Err(format!("empty or duplicate attribute `{key}`"));
                }
                node.attributes.push((key, unescape(&after[..end])?));
                r = &after[end + 1..];
            }
        } else {
            return Err(format!("text content at `{}`", &rest[..rest.len().min(20)]));
        }
        rest = rest.trim_start();
    }
    let mut doc = stack.pop().ok_or("unbalanced")?;
    if !stack.is_empty() || doc.children.len() != 1 {
        return Err("not exactly one root element, or an element left open".into());
    }
    Ok(doc.children.remove(0))
}

fn vec3(v: &[f64]) -> Vector3<f64> {
    Vector3::new(v[0], v[1], v[2])
}

/// World poses of every body and site of a parsed MJCF model, by MuJoCo's kinematics
/// (bodies at pos/quat; each body's joints applied in order: a hinge rotates about its
/// `pos` and `axis` in the current local frame by qpos − ref, a slide translates along
/// its local axis by qpos − ref; balls at identity), with `qpos` for the named joints
/// (the others at their ref).
fn mujoco_poses(root: &Node, qpos: &[(String, f64)]) -> Vec<(String, Isometry3<f64>)> {
    fn walk(
        node: &Node,
        parent: Isometry3<f64>,
        qpos: &[(String, f64)],
        out: &mut Vec<(String, Isometry3<f64>)>,
    ) {
        for c in &node.children {
            match c.name.as_str() {
                "body" => {
                    let q = if c.attr("quat").is_some() {
                        c.numbers("quat")
                    } else {
                        vec![1.0, 0.0, 0.0, 0.0]
                    };
                    let rot =
                        UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3]));
                    let mut pose = parent
                        * Isometry3::from_parts(Translation3::from(vec3(&c.numbers("pos"))), rot);
                    for j in c.children.iter().filter(|j| j.name == "joint") {
                        let name = j.attr("name").expect("named joint");
                        let kind = j.attr("type").expect("joint type");
                        if kind == "ball" {
                            continue;
                        }
                        let value = qpos
                            .iter()
                            .find(|(n, _)| n == name)
                            .map(|(_, v)| *v)
                            .unwrap_or(j.numbers("ref")[0]);
                        let delta = value - j.numbers("ref")[0];
                        let axis = vec3(&j.numbers("axis"));
                        let anchor_local = vec3(&j.numbers("pos"));
                        if kind == "hinge" {
                            let anchor = pose * Point3::from(anchor_local);
                            pose.rotation *=
                                UnitQuaternion::from_axis_angle(&Unit::new_normalize(axis), delta);
                            pose.translation.vector = anchor.coords - pose.rotation * anchor_local;
                        } else {
                            assert_eq!(kind, "slide");
                            pose.translation.vector += pose.rotation * axis * delta;
                        }
                    }
                    out.push((c.attr("name").expect("named body").to_string(), pose));
                    walk(c, pose, qpos, out);
                }
                "site" => {
                    let at = parent * Point3::from(vec3(&c.numbers("pos")));
                    let p = Isometry3::translation(at.x, at.y, at.z);
                    out.push((format!("site:{}", c.attr("name").expect("named site")), p));
                }
                _ => {}
            }
        }
    }
    let mut out = Vec::new();
    let mut wb = Vec::new();
    root.all("worldbody", &mut wb);
    assert_eq!(wb.len(), 1, "one worldbody");
    walk(wb[0], Isometry3::identity(), qpos, &mut out);
    out
}

fn pose_of<'a>(poses: &'a [(String, Isometry3<f64>)], name: &str) -> &'a Isometry3<f64> {
    &poses
        .iter()
        .find(|(n, _)| n == name)
        .unwrap_or_else(|| panic!("no {name}"))
        .1
}

fn hexapod() -> Mechanism {
    let text = include_str!("../../../../model/specs/hexapod.toml");
    parakin_model::parse(text, "model/specs/hexapod.toml").expect("hexapod spec parses")
}

fn export(m: &Mechanism) -> Node {
    let xml = mjcf(m, &MjcfOptions::default()).expect("exports");
    parse(&xml).unwrap_or_else(|e| panic!("not well-formed XML: {e}\n{xml}"))
}

#[test]
fn reference_export_has_every_element() {
    let m = parakin_model::reference();
    let root = export(&m);
    assert_eq!(root.name, "mujoco");
    assert_eq!(root.attr("model"), Some("three_platform"));
    // 4 tree bodies + 2 per limb; 5 tree joints + ball and slide per limb.
    assert_eq!(root.count("body"), 4 + 2 * 6);
    assert_eq!(root.count("joint"), 5 + 2 * 6);
    assert_eq!(root.count("connect"), 6);
    assert_eq!(root.count("motor"), 7);
    // Sites in the model (the <default> holds one more).
    assert_eq!(root.count("site"), 3 * 6 + 1);
    assert_eq!(root.count("inertial"), 4 + 2 * 6);
    let mut joints = Vec::new();
    root.all("joint", &mut joints);
    let names: Vec<&str> = joints.iter().filter_map(|j| j.attr("name")).collect();
    assert_eq!(&names[..5], ["beta", "phi", "s", "psi", "theta"]);
    let kinds: Vec<&str> = joints[..5].iter().filter_map(|j| j.attr("type")).collect();
    assert_eq!(kinds, ["hinge", "hinge", "slide", "hinge", "hinge"]);
    for kind in ["ball", "slide"] {
        let n = joints
            .iter()
            .filter(|j| j.attr("type") == Some(kind))
            .count();
        assert_eq!(n, 6 + usize::from(kind == "slide"), "{kind}");
    }
    let mut motors = Vec::new();
    root.all("motor", &mut motors);
    let targets: Vec<&str> = motors.iter().filter_map(|a| a.attr("joint")).collect();
    assert_eq!(
        targets,
        [
            "l3.slide", "l4.slide", "l5.slide", "l6.slide", "theta", "l1.slide", "l2.slide"
        ]
    );
    assert!(
        motors
            .iter()
            .all(|a| a.attr("gear") == Some("1") && a.attr("ctrlrange").is_none())
    );
    let mut option = Vec::new();
    root.all("option", &mut option);
    assert_eq!(option[0].numbers("gravity"), [0.0, 0.0, -9.81]);
    let mut flags = Vec::new();
    root.all("flag", &mut flags);
    assert_eq!(flags[0].attr("contact"), Some("disable"));
    // Zero axial inertias are floored, the rest passed through.
    let upr = root.find("body", "name", "upr_lower");
    let inertial = upr
        .children
        .iter()
        .find(|c| c.name == "inertial")
        .expect("inertial");
    assert_eq!(inertial.numbers("diaginertia"), [0.002, 0.002, 1e-8]);
    assert_eq!(inertial.numbers("pos"), [0.0, 0.0, 0.08]);
    let a = root.find("body", "name", "A");
    let inertial = a
        .children
        .iter()
        .find(|c| c.name == "inertial")
        .expect("inertial");
    assert_eq!(inertial.numbers("mass"), [6.0]);
    assert_eq!(inertial.numbers("diaginertia"), [0.15, 0.12, 0.26]);
}

#[test]
fn home_pose_closes_every_loop_and_slides_start_at_the_limb_lengths() {
    let m = parakin_model::reference();
    let root = export(&m);
    let poses = mujoco_poses(&root, &[]);
    let lengths = Reference::default().actuator_coordinates(&m.home());
    for (i, a) in m.actuators.iter().enumerate() {
        let Driven::Limb(l) = a.driven else { continue };
        let name = &m.limbs[l].name;
        let end = pose_of(&poses, &format!("site:{name}.end"))
            .translation
            .vector;
        let to = pose_of(&poses, &format!("site:{name}.to"))
            .translation
            .vector;
        assert!((end - to).norm() < 1e-12, "{name}: {}", (end - to).norm());
        let slide = root.find("joint", "name", &format!("{name}.slide"));
        assert!(
            (slide.numbers("ref")[0] - lengths[i]).abs() < 1e-12,
            "{name}"
        );
    }
    for m in [hexapod()] {
        let root = export(&m);
        let poses = mujoco_poses(&root, &[]);
        for l in &m.limbs {
            let end = pose_of(&poses, &format!("site:{}.end", l.name))
                .translation
                .vector;
            let to = pose_of(&poses, &format!("site:{}.to", l.name))
                .translation
                .vector;
            assert!((end - to).norm() < 1e-12, "{}", l.name);
        }
    }
}

/// The MJCF tree, moved by MuJoCo's joint semantics with qpos = q, puts every body
/// where the data model's chain does — also with non-zero home values (the `ref` and
/// axis transformation) and for a free joint.
#[test]
fn mjcf_kinematics_match_the_model_at_any_configuration() {
    let mut tilted = parakin_model::reference();
    for (c, h) in tilted
        .coordinates
        .iter_mut()
        .zip([0.1, -0.15, 0.31, 0.07, 0.2])
    {
        c.home = h;
    }
    for m in [parakin_model::reference(), tilted, hexapod()] {
        let root = export(&m);
        for k in 0..4 {
            let q: Vec<f64> = m
                .coordinates
                .iter()
                .enumerate()
                .map(|(i, c)| {
                    let t = ((i * 7 + k * 3) % 11) as f64 / 10.0;
                    c.range[0] + t * (c.range[1] - c.range[0])
                })
                .collect();
            let named: Vec<(String, f64)> = m
                .coordinates
                .iter()
                .zip(&q)
                .map(|(c, v)| (c.name.clone(), *v))
                .collect();
            let mj = mujoco_poses(&root, &named);
            let model = body_poses(&m, &q).expect("poses");
            for (b, body) in m.bodies.iter().enumerate().skip(1) {
                let p = pose_of(&mj, &body.name);
                let dr = (p.rotation.to_rotation_matrix().matrix() - rotation(&model[b]).matrix())
                    .abs()
                    .max();
                let dp = (p.translation.vector - Vector3::from(model[b].translation)).norm();
                assert!(
                    dr < 1e-12 && dp < 1e-12,
                    "{} body {}: {dr} {dp}",
                    m.name,
                    body.name
                );
            }
        }
    }
}

#[test]
fn body_poses_give_the_kernels_limb_lengths() {
    let m = parakin_model::reference();
    let kernels = Reference::default();
    for k in 0..5 {
        let t = k as f64 / 4.0;
        let q = [
            0.2 - 0.4 * t,
            -0.15 + 0.3 * t * t,
            0.26 + 0.08 * t,
            0.1 - 0.3 * t,
            0.3 * t,
        ];
        let poses = body_poses(&m, &q).expect("poses");
        let lengths = kernels.actuator_coordinates(&q);
        for (i, a) in m.actuators.iter().enumerate() {
            let Driven::Limb(l) = a.driven else { continue };
            let limb = &m.limbs[l];
            let from = Vector3::from(poses[limb.from.body].apply(limb.from.point));
            let to = Vector3::from(poses[limb.to.body].apply(limb.to.point));
            assert!(
                ((to - from).norm() - lengths[i]).abs() < 1e-13,
                "{}",
                limb.name
            );
        }
    }
}

#[test]
fn free_joint_and_full_inertia() {
    let m = hexapod();
    let root = export(&m);
    assert_eq!(root.count("body"), 1 + 2 * 7);
    assert_eq!(root.count("connect"), 7);
    let platform = root.find("body", "name", "platform");
    let kinds: Vec<&str> = platform
        .children
        .iter()
        .filter(|c| c.name == "joint")
        .filter_map(|j| j.attr("type"))
        .collect();
    assert_eq!(
        kinds,
        ["slide", "slide", "slide", "hinge", "hinge", "hinge"]
    );
    let inertial = platform
        .children
        .iter()
        .find(|c| c.name == "inertial")
        .expect("inertial");
    assert_eq!(
        inertial.numbers("fullinertia"),
        [0.3, 0.32, 0.5, 0.01, -0.004, 0.006]
    );
}

#[test]
fn names_are_escaped() {
    let mut m = parakin_model::reference();
    let weird = "B\"<&>'\n x";
    m.bodies[3].name = weird.to_string();
    m.limbs[0].name = "l&3".to_string();
    let xml = mjcf(&m, &MjcfOptions::default()).expect("exports");
    assert!(!xml.contains(weird) && !xml.contains("l&3"));
    let root = parse(&xml).expect("well-formed");
    root.find("body", "name", weird);
    root.find("connect", "name", "l&3");
    root.find("joint", "name", "l&3.slide");
}

#[test]
fn bad_mechanisms_are_refused_with_a_reason() {
    let mut clash = parakin_model::reference();
    clash.bodies[1].name = "l3.lower".into();
    let err = mjcf(&clash, &MjcfOptions::default()).expect_err("clash");
    assert!(err.to_string().contains("l3.lower"), "{err}");

    let mut world = parakin_model::reference();
    world.bodies[2].name = "world".into();
    assert!(mjcf(&world, &MjcfOptions::default()).is_err());

    let mut degenerate = parakin_model::reference();
    // l1 ends where it starts at home: A1 moved onto C1.
    let home = body_poses(&degenerate, &degenerate.home()).expect("poses");
    let limb = &degenerate.limbs[4];
    let c1 = Vector3::from(home[limb.from.body].apply(limb.from.point));
    let to = home[limb.to.body];
    let on_a = to.unrotate((c1 - Vector3::from(to.translation)).into());
    degenerate.limbs[4].to.point = on_a;
    let err = mjcf(&degenerate, &MjcfOptions::default()).expect_err("degenerate");
    assert!(err.to_string().contains("l1"), "{err}");

    let mut negative = parakin_model::reference();
    if let Some(i) = negative.bodies[4].inertia.as_mut() {
        i.mass = -1.0;
    }
    assert!(matches!(
        mjcf(&negative, &MjcfOptions::default()),
        Err(ExportError::Invalid(_))
    ));
}

#[test]
fn a_massless_body_gets_the_floor_as_its_mass() {
    let mut massless = parakin_model::reference();
    let floor = MjcfOptions::default().min_inertia;
    if let Some(i) = massless.bodies[4].inertia.as_mut() {
        i.mass = 0.0;
    }
    let xml = mjcf(&massless, &MjcfOptions::default()).expect("a massless body exports");
    assert!(
        xml.contains(&format!("mass=\"{}\"", number(floor))),
        "{xml}"
    );
}
