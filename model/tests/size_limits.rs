//! The size limits of a spec: a mechanism at [`MAX_COORDINATES`], [`MAX_ACTUATORS`] and
//! [`MAX_LIMBS`] validates, and one item past any of them is refused at that item.

use parakin_model::{MAX_ACTUATORS, MAX_COORDINATES, MAX_LIMBS, parse};

const FILE: &str = "star.toml";

/// A star of `dof` carts, each on its own rail (x) from the frame and pushed by one
/// position limb, with `passive` more limbs spread over the carts and `extra_actuators`
/// force actuators on the first passive limbs.
fn star(dof: usize, passive: usize, extra_actuators: usize) -> String {
    let mut s = String::from(
        "[mechanism]\nname = \"star\"\ndescription = \"carts on rails\"\n\
         gravity = [0, 0, -9.81]\nend_effector = \"cart0\"\n\n\
         [limb_links]\nlower = { mass = 0.6, com = 0.12, inertia_perpendicular = 0.003 }\n\
         upper = { mass = 0.3, com = 0.10, inertia_perpendicular = 0.0015 }\n\n\
         [[body]]\nname = \"frame\"\nfixed = true\n\n",
    );
    for i in 0..dof {
        s += &format!(
            "[[coordinate]]\nname = \"x{i}\"\nhome = 0\nrange = [-0.05, 0.05]\n\n\
             [[body]]\nname = \"cart{i}\"\nmass = 1\ncom = [0, 0, 0]\ninertia = [0.01, 0.01, 0.01]\n\n\
             [[joint]]\nname = \"rail{i}\"\ntype = \"prismatic\"\nparent = \"frame\"\n\
             child = \"cart{i}\"\naxis = [1, 0, 0]\ncoordinate = \"x{i}\"\n\n"
        );
    }
    s += "[points]\n";
    for i in 0..dof {
        s += &format!(
            "pusher{i} = {{ body = \"frame\", at = [-0.5, 0, {i}] }}\n\
             cart{i} = {{ body = \"cart{i}\", at = [0, 0, {i}] }}\n"
        );
    }
    for k in 0..passive {
        s += &format!(
            "anchor{k} = {{ body = \"frame\", at = [0.5, {}, {}] }}\n",
            k % 3,
            k % dof
        );
    }
    s += "\n";
    let limb = |name: String, from: String, to: String| {
        format!(
            "[[limb]]\nname = \"{name}\"\nfrom = \"{from}\"\nto = \"{to}\"\n\
             joints = [\"spherical\", \"spherical\"]\n\n"
        )
    };
    for i in 0..dof {
        s += &limb(format!("push{i}"), format!("pusher{i}"), format!("cart{i}"));
    }
    for k in 0..passive {
        s += &limb(
            format!("passive{k}"),
            format!("anchor{k}"),
            format!("cart{}", k % dof),
        );
    }
    let actuator = |number: usize, limb: String, role: &str| {
        format!(
            "[[actuator]]\nnumber = {number}\nlimb = \"{limb}\"\nrole = \"{role}\"\n\
             limit = 500\nstroke = [0.1, 2]\n\n"
        )
    };
    for i in 0..dof {
        s += &actuator(i + 1, format!("push{i}"), "position");
    }
    for k in 0..extra_actuators {
        s += &actuator(dof + k + 1, format!("passive{k}"), "force");
    }
    s
}

/// Line and column of the `k`-th (0-based) occurrence of `needle`, plus `offset` chars.
fn nth(src: &str, needle: &str, k: usize, offset: usize) -> (usize, usize) {
    let (start, _) = src.match_indices(needle).nth(k).expect("the needle occurs");
    let before = &src[..start];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, start - line_start + 1 + offset)
}

/// Asserts that `src` fails with one diagnostic that contains `message`, at `position`.
#[track_caller]
fn refused(src: &str, message: &str, position: (usize, usize)) {
    let e = parse(src, FILE).expect_err("the spec is refused");
    let all = e.to_string();
    assert_eq!(e.diagnostics().len(), 1, "{all}");
    let d = &e.diagnostics()[0];
    assert!(d.message.contains(message), "{all}");
    assert_eq!((d.line, d.column), position, "{all}");
}

#[test]
fn a_mechanism_at_every_limit_validates() {
    let src = star(
        MAX_COORDINATES,
        MAX_LIMBS - MAX_COORDINATES,
        MAX_ACTUATORS - MAX_COORDINATES,
    );
    let m = parse(&src, FILE).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(m.coordinates.len(), MAX_COORDINATES);
    assert_eq!(m.limbs.len(), MAX_LIMBS);
    assert_eq!(m.actuators.len(), MAX_ACTUATORS);
}

#[test]
fn one_coordinate_too_many_is_located_at_that_coordinate() {
    // Every coordinate has its position actuator, so the actuators are one too many too;
    // they are the star's only other problem.
    let src = star(MAX_COORDINATES + 1, 0, 0);
    let e = parse(&src, FILE).expect_err("refused");
    let all = e.to_string();
    assert_eq!(e.diagnostics().len(), 2, "{all}");
    let message = format!(
        "{} coordinates: parakin supports at most {MAX_COORDINATES}, and this is number {}",
        MAX_COORDINATES + 1,
        MAX_COORDINATES + 1
    );
    let d = e
        .diagnostics()
        .iter()
        .find(|d| d.message == message)
        .unwrap_or_else(|| panic!("{all}"));
    let name = format!("name = \"x{MAX_COORDINATES}\"");
    assert_eq!((d.line, d.column), nth(&src, &name, 0, 7), "{all}");
}

#[test]
fn one_actuator_too_many_is_located_at_its_number() {
    let src = star(4, MAX_ACTUATORS - 3, MAX_ACTUATORS - 3);
    refused(
        &src,
        &format!(
            "{} actuators: parakin supports at most {MAX_ACTUATORS}",
            MAX_ACTUATORS + 1
        ),
        nth(&src, &format!("number = {}", MAX_ACTUATORS + 1), 0, 9),
    );
}

#[test]
fn one_limb_too_many_is_located_at_its_name() {
    let src = star(4, MAX_LIMBS - 3, 0);
    let name = format!("name = \"passive{}\"", MAX_LIMBS - 4);
    refused(
        &src,
        &format!(
            "{} limbs: parakin supports at most {MAX_LIMBS}",
            MAX_LIMBS + 1
        ),
        nth(&src, &name, 0, 7),
    );
}

#[test]
fn a_megabyte_of_limbs_gives_one_error() {
    // Nearly the largest spec the parser reads, nearly all of it passive limbs: one error
    // for the limbs past the limit, not one per limb.
    let mut passive = 1;
    while star(4, passive * 2, 0).len() < parakin_model::MAX_SPEC_BYTES {
        passive *= 2;
    }
    assert!(passive > 1000, "{passive} limbs");
    let src = star(4, passive, 0);
    refused(
        &src,
        &format!(
            "{} limbs: parakin supports at most {MAX_LIMBS}",
            passive + 4
        ),
        nth(&src, &format!("name = \"passive{}\"", MAX_LIMBS - 4), 0, 7),
    );
}

#[test]
fn a_mechanism_without_coordinates_is_refused_at_its_name() {
    let src = "[mechanism]\nname = \"base_only\"\ndescription = \"x\"\n\
               gravity = [0, 0, -9.81]\n\n[[body]]\nname = \"frame\"\nfixed = true\n";
    refused(
        src,
        "the mechanism has no coordinates: nothing can move",
        (2, 8),
    );
}
