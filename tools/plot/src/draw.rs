//! A picture of a mechanism at a configuration ([`crate::Drawing`]): every body's
//! frame (x red, y green, z blue) and its points, each moving body as the filled outline
//! of its points (the end effector's highlighted), the fixed base's points as black
//! squares, each length limb as a line from its base end to its far end, each dyad as its
//! crank and its distal link, every tree joint's centre as a ring (a filled dot where an
//! actuator drives its coordinate); labels from the spec:
//! bodies, points, limbs with their actuator's number. Limbs are coloured by role: position
//! actuators blue, the redundant (force-controlled) drives orange, passive limbs grey.
//!
//! A planar mechanism (every point of it, over its coordinate ranges, in one plane
//! perpendicular to a world axis) gets one view of that plane; a spatial one three
//! orthographic views (front x–z, side y–z, top x–y) and an isometric one.

use crate::{Drawing, Ink, Point3, Primitive, Scene, View};
use nalgebra::Vector3;
use parakin_model::tree_kinematics::{RigidTransform, body_poses};
use parakin_model::{Driven, Dyad, Mechanism, Role};

/// Position actuators' limbs.
const POSITION: Ink = Ink::solid(31, 119, 180);
/// The redundant (force-controlled) drives' limbs.
const REDUNDANT: Ink = Ink::solid(255, 127, 14);
/// Limbs no actuator drives.
const PASSIVE: Ink = Ink::solid(127, 127, 127);
/// Moving bodies' outlines.
const BODY: Ink = Ink::solid(120, 144, 156);
/// The end effector's outline.
const END_EFFECTOR: Ink = Ink::solid(44, 160, 44);
/// Text and the base.
const DARK: Ink = Ink::solid(30, 30, 30);
/// Frame axes x, y, z.
const AXES: [Ink; 3] = [
    Ink::solid(214, 39, 40),
    Ink::solid(44, 160, 44),
    Ink::solid(31, 119, 180),
];

fn point(v: &Vector3<f64>) -> Point3 {
    [v.x, v.y, v.z]
}

/// The crank tip of `dyad` with its far point at `p` (base frame), in its assembly
/// `branch`: B + a·(cos θ·z + sin θ·(n × z)) with |P − tip| = b, the solution whose
/// n · (crank × (P − tip)) has the branch's sign; `None` where P is out of reach.
pub fn crank_tip(dyad: &Dyad, p: &Vector3<f64>) -> Option<Vector3<f64>> {
    let b = Vector3::from(dyad.from.point);
    let n = Vector3::from(dyad.axis);
    let z = Vector3::from(dyad.zero);
    let w = n.cross(&z);
    let d = p - b;
    let (a, l) = (dyad.proximal, dyad.distal);
    let k = (d.norm_squared() + a * a - l * l) / (2.0 * a);
    let (dz, dw) = (d.dot(&z), d.dot(&w));
    let rho = dz.hypot(dw);
    if !(rho > 0.0) || k.abs() > rho {
        return None;
    }
    let phi = dw.atan2(dz);
    let spread = (k / rho).clamp(-1.0, 1.0).acos();
    [phi + spread, phi - spread]
        .into_iter()
        .map(|theta| b + a * (theta.cos() * z + theta.sin() * w))
        .find(|tip| {
            let crank = tip - b;
            n.dot(&crank.cross(&(p - tip))) * dyad.branch.sign() >= 0.0
        })
}

/// A limb's, dyad's or coordinate's actuator: its label (`#4 leg4`, `#3 load_leg (leg3)`)
/// and colour.
fn actuator_of(m: &Mechanism, driven: Driven) -> (Option<String>, Ink) {
    let names = parakin_model::names::Names::of(m);
    match m.actuators.iter().position(|a| a.driven == driven) {
        None => (None, PASSIVE),
        Some(i) => (
            Some(names.actuator(i)),
            match m.actuators.get(i).map_or(Role::Position, |a| a.role) {
                Role::Position => POSITION,
                Role::Force => REDUNDANT,
            },
        ),
    }
}

/// The scene of `m` at `q`: the primitives drawn `ghost` (faint, unlabelled) or in full.
fn pose_scene(m: &Mechanism, q: &[f64], ghost: bool, size: f64) -> Result<Scene, String> {
    let poses = body_poses(m, q).map_err(|e| e.to_string())?;
    let pose = |b: usize| poses.get(b).copied().unwrap_or(RigidTransform::IDENTITY);
    let world = |b: usize, p: [f64; 3]| Vector3::from(pose(b).apply(p));
    let fade = |ink: Ink| {
        if ghost {
            ink.faded(ink.alpha * 0.2)
        } else {
            ink
        }
    };
    let mut items = Vec::new();
    let mut labels = Vec::new();

    // Every body's points: named points, joint centres, limb ends.
    let mut on_body: Vec<Vec<Point3>> = vec![Vec::new(); m.bodies.len()];
    let mut add = |b: usize, p: Vector3<f64>| {
        if let Some(list) = on_body.get_mut(b) {
            list.push(point(&p));
        }
    };
    for np in &m.points {
        add(np.at.body, world(np.at.body, np.at.point));
    }
    for j in &m.joints {
        add(j.parent, world(j.parent, j.parent_point));
        add(j.child, world(j.child, j.child_point));
    }
    for l in &m.limbs {
        add(l.from.body, world(l.from.body, l.from.point));
        add(l.to.body, world(l.to.body, l.to.point));
    }
    for d in &m.dyads {
        add(d.from.body, world(d.from.body, d.from.point));
        add(d.to.body, world(d.to.body, d.to.point));
    }
    for (b, points) in on_body.iter().enumerate().skip(1) {
        let mut outline = points.clone();
        outline.push(pose(b).translation);
        let ink = if b == m.end_effector {
            END_EFFECTOR
        } else {
            BODY
        };
        items.push(Primitive::Outline {
            points: outline,
            fill: fade(ink.faded(0.25)),
            edge: fade(ink),
        });
    }

    // Tree joints: a ring at the centre, a thin line from the parent's origin.
    for j in &m.joints {
        let centre = point(&world(j.parent, j.parent_point));
        items.push(Primitive::Line {
            from: pose(j.parent).translation,
            to: centre,
            ink: fade(BODY.faded(0.6)),
            width: 1,
        });
        items.push(Primitive::Dot {
            at: centre,
            ink: fade(DARK),
            radius: 5,
            filled: false,
        });
    }

    // Limbs and dyads.
    for (i, l) in m.limbs.iter().enumerate() {
        let (from, to) = (
            point(&world(l.from.body, l.from.point)),
            point(&world(l.to.body, l.to.point)),
        );
        let (number, ink) = actuator_of(m, Driven::Limb(i));
        items.push(Primitive::Line {
            from,
            to,
            ink: fade(ink),
            width: 4,
        });
        let mid = point(&(0.5 * (Vector3::from(from) + Vector3::from(to))));
        let text = number.unwrap_or_else(|| l.name.clone());
        labels.push((mid, text, ink, false));
    }
    for (i, d) in m.dyads.iter().enumerate() {
        let b = world(d.from.body, d.from.point);
        let p = world(d.to.body, d.to.point);
        let (number, ink) = actuator_of(m, Driven::Dyad(i));
        let text = number.unwrap_or_else(|| d.name.clone());
        match crank_tip(d, &p) {
            Some(tip) => {
                items.push(Primitive::Line {
                    from: point(&b),
                    to: point(&tip),
                    ink: fade(ink),
                    width: 6,
                });
                items.push(Primitive::Line {
                    from: point(&tip),
                    to: point(&p),
                    ink: fade(ink.faded(0.7)),
                    width: 3,
                });
                items.push(Primitive::Dot {
                    at: point(&tip),
                    ink: fade(ink),
                    radius: 4,
                    filled: true,
                });
                labels.push((point(&(0.5 * (b + tip))), text + " crank", ink, false));
            }
            None => {
                items.push(Primitive::Line {
                    from: point(&b),
                    to: point(&p),
                    ink: fade(Ink::solid(214, 39, 40)),
                    width: 2,
                });
                labels.push((point(&p), text + " out of reach", ink, false));
            }
        }
    }

    // Motors in tree joints: a dot at the joint's centre, in the actuator's colour.
    for c in 0..m.coordinates.len() {
        let (Some(number), ink) = actuator_of(m, Driven::Coordinate(c)) else {
            continue;
        };
        let joint = m
            .joints
            .iter()
            .find(|j| j.kind.motions().iter().any(|motion| motion.coordinate == c));
        if let Some(j) = joint {
            let centre = point(&world(j.parent, j.parent_point));
            items.push(Primitive::Dot {
                at: centre,
                ink: fade(ink),
                radius: 7,
                filled: true,
            });
            labels.push((
                centre,
                format!("{number}: motor of `{}`", j.name),
                ink,
                false,
            ));
        }
    }

    // Points: the base's as squares, the others as dots.
    for np in &m.points {
        let at = point(&world(np.at.body, np.at.point));
        if np.at.body == 0 {
            items.push(Primitive::Square {
                at,
                ink: fade(DARK),
            });
        } else {
            items.push(Primitive::Dot {
                at,
                ink: fade(DARK),
                radius: 4,
                filled: true,
            });
        }
        labels.push((at, np.name.clone(), Ink::solid(90, 90, 90), false));
    }

    // Frames, then the bodies' names at their origins.
    for b in 0..m.bodies.len() {
        let pose = pose(b);
        for (unit, ink) in [Vector3::x(), Vector3::y(), Vector3::z()].iter().zip(&AXES) {
            let unit = unit * (size * 0.07);
            items.push(Primitive::Line {
                from: pose.translation,
                to: pose.apply(unit.into()),
                ink: fade(*ink),
                width: 2,
            });
        }
    }
    if !ghost {
        for (at, text, ink, bold) in labels {
            items.push(Primitive::Label {
                at,
                text,
                ink,
                bold,
            });
        }
        for (b, body) in m.bodies.iter().enumerate() {
            let origin = pose(b).translation;
            let text = if b == 0 {
                format!("{} (fixed base)", body.name)
            } else if b == m.end_effector {
                format!("{} (end effector)", body.name)
            } else {
                body.name.clone()
            };
            items.push(Primitive::Label {
                at: origin,
                text,
                ink: if b == m.end_effector {
                    END_EFFECTOR
                } else {
                    DARK
                },
                bold: true,
            });
        }
    }
    Ok(Scene { items })
}

/// Every point the drawing can show at `q`: the bodies' origins and every attachment.
fn extent_points(m: &Mechanism, q: &[f64]) -> Vec<Vector3<f64>> {
    let Ok(poses) = body_poses(m, q) else {
        return Vec::new();
    };
    let world = |b: usize, p: [f64; 3]| Vector3::from(poses.get(b).map_or(p, |pose| pose.apply(p)));
    let mut out: Vec<Vector3<f64>> = poses.iter().map(|p| Vector3::from(p.translation)).collect();
    out.extend(m.points.iter().map(|p| world(p.at.body, p.at.point)));
    out.extend(m.joints.iter().map(|j| world(j.parent, j.parent_point)));
    for l in &m.limbs {
        out.push(world(l.from.body, l.from.point));
        out.push(world(l.to.body, l.to.point));
    }
    for d in &m.dyads {
        out.push(world(d.from.body, d.from.point));
        out.push(world(d.to.body, d.to.point));
    }
    out
}

/// Home, and each coordinate at both ends of its range (the others at home).
fn probe_configurations(m: &Mechanism) -> Vec<Vec<f64>> {
    let home = m.home();
    let mut out = vec![home.clone()];
    for (i, c) in m.coordinates.iter().enumerate() {
        for end in c.range {
            let mut q = home.clone();
            if let Some(v) = q.get_mut(i) {
                *v = end;
            }
            out.push(q);
        }
    }
    out
}

/// The world axis (0 x, 1 y, 2 z) the mechanism never moves along and all its points
/// share a value of, if any: then it is planar, in the plane of the other two.
pub fn plane_normal(m: &Mechanism) -> Option<usize> {
    let points: Vec<Vector3<f64>> = probe_configurations(m)
        .iter()
        .flat_map(|q| extent_points(m, q))
        .collect();
    let spread = |k: usize| {
        let (lo, hi) = points.iter().fold((f64::MAX, f64::MIN), |(lo, hi), p| {
            (lo.min(p[k]), hi.max(p[k]))
        });
        hi - lo
    };
    let size = (0..3).map(spread).fold(0.0, f64::max);
    (0..3).find(|&k| spread(k) <= 1e-9 * size.max(1e-9))
}

/// The views of `m`: its plane's for a planar mechanism, else front, side, top and
/// isometric.
pub fn views(m: &Mechanism) -> (Vec<View>, usize) {
    const X: Point3 = [1.0, 0.0, 0.0];
    const Y: Point3 = [0.0, 1.0, 0.0];
    const Z: Point3 = [0.0, 0.0, 1.0];
    let view = |title: &str, right: Point3, up: Point3, x: &str, y: &str| View {
        title: title.into(),
        right,
        up,
        x_label: x.into(),
        y_label: y.into(),
    };
    match plane_normal(m) {
        Some(0) => (vec![view("the y–z plane", Y, Z, "y (m)", "z (m)")], 1),
        Some(1) => (vec![view("the x–z plane", X, Z, "x (m)", "z (m)")], 1),
        Some(_) => (vec![view("the x–y plane", X, Y, "x (m)", "y (m)")], 1),
        None => {
            let s2 = std::f64::consts::FRAC_1_SQRT_2;
            let s6 = 1.0 / 6f64.sqrt();
            (
                vec![
                    view("front (x–z, looking along +y)", X, Z, "x (m)", "z (m)"),
                    view("side (y–z, looking along −x)", Y, Z, "y (m)", "z (m)"),
                    view("top (x–y, looking down)", X, Y, "x (m)", "y (m)"),
                    view(
                        "isometric (from +x, +y, +z)",
                        [-s2, s2, 0.0],
                        [-s6, -s6, 2.0 * s6],
                        "",
                        "",
                    ),
                ],
                2,
            )
        }
    }
}

/// The drawing of `m` at `q`, with faint poses at each of `ghosts` beneath it.
pub fn drawing(
    m: &Mechanism,
    q: &[f64],
    ghosts: &[Vec<f64>],
    what: &str,
) -> Result<Drawing, String> {
    let points: Vec<Vector3<f64>> = std::iter::once(q.to_vec())
        .chain(ghosts.iter().cloned())
        .flat_map(|q| extent_points(m, &q))
        .collect();
    let size = (0..3)
        .map(|k| {
            let (lo, hi) = points.iter().fold((f64::MAX, f64::MIN), |(lo, hi), p| {
                (lo.min(p[k]), hi.max(p[k]))
            });
            hi - lo
        })
        .fold(0.0, f64::max)
        .max(1e-3);
    let mut scene = Scene::default();
    for g in ghosts {
        scene.items.extend(pose_scene(m, g, true, size)?.items);
    }
    scene.items.extend(pose_scene(m, q, false, size)?.items);
    let (views, columns) = views(m);
    let kind = if columns == 1 { "planar" } else { "spatial" };
    Ok(Drawing {
        title: format!(
            "{}: {kind}, {} DOF, {} actuators — {what}",
            m.name,
            m.dof(),
            m.actuators.len()
        ),
        views,
        columns,
        scene,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(name: &str) -> Mechanism {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../model/specs")
            .join(name);
        parakin_model::load(&path).expect("spec")
    }

    #[test]
    fn planar_machines_are_found_and_spatial_ones_are_not() {
        assert_eq!(plane_normal(&spec("planar_3rpr.toml")), Some(1));
        assert_eq!(plane_normal(&spec("hexapod.toml")), None);
        assert_eq!(plane_normal(&parakin_model::reference()), None);
    }

    /// Every spec of model/specs is drawn, as PNG and as SVG: planar ones in one view,
    /// spatial ones in four, every body, point and actuated limb labelled.
    #[test]
    fn every_spec_is_drawn() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../model/specs");
        let out = std::env::temp_dir().join(format!("parakin-draw-{}", std::process::id()));
        std::fs::create_dir_all(&out).expect("temp dir");
        let mut drawn = 0;
        for entry in std::fs::read_dir(&dir).expect("specs") {
            let path = entry.expect("entry").path();
            if path.extension().is_none_or(|e| e != "toml") {
                continue;
            }
            let m = parakin_model::load(&path).expect("spec");
            let d = drawing(&m, &m.home(), &[], "at home").expect("drawing");
            assert_eq!(
                d.views.len(),
                if plane_normal(&m).is_some() { 1 } else { 4 },
                "{}",
                m.name
            );
            let labels: Vec<&str> = d
                .scene
                .items
                .iter()
                .filter_map(|i| match i {
                    Primitive::Label { text, .. } => Some(text.as_str()),
                    _ => None,
                })
                .collect();
            for b in &m.bodies {
                assert!(
                    labels.iter().any(|l| l.starts_with(&b.name)),
                    "{}: {}",
                    m.name,
                    b.name
                );
            }
            for p in &m.points {
                assert!(labels.contains(&p.name.as_str()), "{}: {}", m.name, p.name);
            }
            for a in &m.actuators {
                let number = format!("#{} ", a.number);
                assert!(
                    labels.iter().any(|l| l.starts_with(&number)),
                    "{}: #{}",
                    m.name,
                    a.number
                );
            }
            let png = out.join(format!("{}.png", m.name));
            crate::write_drawing(&png, &d, 1000, 900).expect("png");
            let bytes = std::fs::read(&png).expect("read");
            assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
            let svg = out.join(format!("{}.svg", m.name));
            crate::write_drawing(&svg, &d, 1000, 900).expect("svg");
            let text = std::fs::read_to_string(&svg).expect("read");
            assert!(
                text.starts_with("<svg") && text.contains(&m.bodies[0].name),
                "{}",
                m.name
            );
            drawn += 1;
        }
        assert!(drawn >= 7, "only {drawn} specs");
        std::fs::remove_dir_all(&out).expect("cleanup");
    }

    /// The crank tip lies a crank from B and a distal link from P, on the dyad's branch.
    #[test]
    fn crank_tips_close_the_dyad() {
        let m = spec("five_bar_redundant.toml");
        let poses = body_poses(&m, &m.home()).expect("poses");
        for d in &m.dyads {
            let p = Vector3::from(poses[d.to.body].apply(d.to.point));
            let tip = crank_tip(d, &p).expect("in reach at home");
            let b = Vector3::from(d.from.point);
            assert!(((tip - b).norm() - d.proximal).abs() < 1e-9);
            assert!(((p - tip).norm() - d.distal).abs() < 1e-9);
            let n = Vector3::from(d.axis);
            assert!(n.dot(&(tip - b).cross(&(p - tip))) * d.branch.sign() > 0.0);
        }
    }
}
