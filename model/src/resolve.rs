//! Name and parameter resolution: turns the [`raw`](crate::raw) spec into a [`Draft`], in
//! which every parameter and value is a number and every reference an index, still carrying
//! the spans [`validate`](crate::validate) needs for its diagnostics.
//!
//! Parameters are evaluated in dependency order (declaration order does not matter); cycles
//! and unknown names are errors. Everything this phase finds is reported together; an item
//! that depends on one already in error is skipped silently, so one mistake gives one
//! diagnostic.

use std::collections::HashMap;

use crate::diagnostic::{Diags, Source, Span};
use crate::expr::{self, Expr};
use crate::mechanism::{Branch, Driven, EndJoint, Role};
use crate::raw::{self, SStr, SVal, SVec, Value};
use crate::suggest;

/// The largest magnitude of a value in a spec (after evaluating its expression). SI values
/// of a mechanism stay far below it: a drive's stiffness, the largest, reaches 1e9 N/m on a
/// stiff machine axis, and the bound leaves three decades above that; above it, squares
/// and products in the kinematics and the mass matrix lose all precision or overflow, and
/// the failure would show far from its cause.
pub(crate) const MAX_MAGNITUDE: f64 = 1e12;

/// A number with the span it was written at.
#[derive(Debug, Clone)]
pub(crate) struct Num {
    pub(crate) v: f64,
    pub(crate) span: Span,
}

/// A 3-vector with the span it was written at.
#[derive(Debug, Clone)]
pub(crate) struct Vec3 {
    pub(crate) v: [f64; 3],
    pub(crate) span: Span,
}

/// A name with the span it was written at.
#[derive(Debug, Clone)]
pub(crate) struct Named {
    pub(crate) name: String,
    pub(crate) span: Span,
}

/// A reference resolved to an index, with the span of the reference.
#[derive(Debug, Clone)]
pub(crate) struct Ref {
    pub(crate) index: usize,
    pub(crate) span: Span,
}

/// The spec with names and parameters resolved; indices are in spec order.
#[derive(Debug)]
pub(crate) struct Draft {
    pub(crate) name: Named,
    pub(crate) description: String,
    pub(crate) gravity: [f64; 3],
    pub(crate) parameters: Vec<(String, f64)>,
    pub(crate) coordinates: Vec<DCoordinate>,
    pub(crate) bodies: Vec<DBody>,
    pub(crate) joints: Vec<DJoint>,
    pub(crate) limbs: Vec<DLimb>,
    /// The `[points]` that resolved, by name, in spec order.
    pub(crate) points: Vec<(String, DPoint)>,
    pub(crate) drives: Vec<DDrive>,
    pub(crate) actuators: Vec<DActuator>,
    /// `end_effector`, where given.
    pub(crate) end_effector: Option<Ref>,
    /// Where to point a problem of the spec as a whole (the mechanism name).
    pub(crate) whole: Span,
}

/// A coordinate.
#[derive(Debug)]
pub(crate) struct DCoordinate {
    pub(crate) name: Named,
    pub(crate) home: Num,
    /// `[min, max]` and the span of the list, where given.
    pub(crate) range: Option<([Num; 2], Span)>,
}

/// A body.
#[derive(Debug)]
pub(crate) struct DBody {
    pub(crate) name: Named,
    /// The span of `fixed = true`, for the fixed body.
    pub(crate) fixed: Option<Span>,
    /// Mass properties of a moving body.
    pub(crate) inertia: Option<DInertia>,
}

/// Mass properties as written.
#[derive(Debug)]
pub(crate) struct DInertia {
    pub(crate) mass: Num,
    pub(crate) com: [f64; 3],
    pub(crate) tensor: [[f64; 3]; 3],
    pub(crate) tensor_span: Span,
}

/// A joint.
#[derive(Debug)]
pub(crate) struct DJoint {
    pub(crate) name: Named,
    pub(crate) parent: Ref,
    pub(crate) child: Ref,
    pub(crate) parent_point: [f64; 3],
    pub(crate) child_point: [f64; 3],
    pub(crate) kind: DJointKind,
}

/// A joint's motion; axes not yet normalised.
#[derive(Debug)]
pub(crate) enum DJointKind {
    Revolute {
        axis: Vec3,
        coordinate: Ref,
    },
    Prismatic {
        axis: Vec3,
        coordinate: Ref,
    },
    Universal {
        axes: [Vec3; 2],
        coordinates: [Ref; 2],
    },
    Free {
        coordinates: [Ref; 6],
    },
}

impl DJointKind {
    /// The coordinates the joint uses.
    pub(crate) fn coordinates(&self) -> &[Ref] {
        match self {
            DJointKind::Revolute { coordinate, .. } | DJointKind::Prismatic { coordinate, .. } => {
                std::slice::from_ref(coordinate)
            }
            DJointKind::Universal { coordinates, .. } => coordinates,
            DJointKind::Free { coordinates } => coordinates,
        }
    }
}

/// A point on a body.
#[derive(Debug, Clone)]
pub(crate) struct DPoint {
    pub(crate) body: usize,
    pub(crate) at: [f64; 3],
}

/// A limb.
#[derive(Debug)]
pub(crate) struct DLimb {
    pub(crate) name: Named,
    pub(crate) from: (DPoint, Span),
    pub(crate) to: (DPoint, Span),
    pub(crate) kind: DLimbKind,
}

/// What kind of limb, with the fields of that kind.
#[derive(Debug)]
pub(crate) enum DLimbKind {
    Length {
        end_joints: [EndJoint; 2],
        lower: DLink,
        upper: DLink,
    },
    Dyad(DDyad),
}

/// A dyad limb's own fields.
#[derive(Debug)]
pub(crate) struct DDyad {
    pub(crate) axis: Vec3,
    pub(crate) zero: Vec3,
    pub(crate) proximal: Num,
    pub(crate) distal: Num,
    pub(crate) branch: Branch,
    pub(crate) joints: ([EndJoint; 3], Span),
    pub(crate) crank: DCrank,
    pub(crate) distal_link: DLink,
}

/// A dyad's crank as written.
#[derive(Debug, Clone)]
pub(crate) struct DCrank {
    pub(crate) mass: Num,
    pub(crate) com: Num,
    pub(crate) inertia: Num,
}

/// A limb link.
#[derive(Debug, Clone)]
pub(crate) struct DLink {
    pub(crate) mass: Num,
    pub(crate) com: Num,
    pub(crate) inertia: Num,
}

/// A transmission as written.
#[derive(Debug, Clone)]
pub(crate) enum DTransmission {
    BallScrew { lead: Num },
    Gear { ratio: Num },
}

/// A drive.
#[derive(Debug, Clone)]
pub(crate) struct DDrive {
    pub(crate) name: Named,
    pub(crate) transmission: DTransmission,
    pub(crate) efficiency: Num,
    pub(crate) rotor_inertia: Num,
    pub(crate) viscous_damping: Num,
    pub(crate) coulomb_friction: Num,
    pub(crate) stiffness: Num,
    pub(crate) damping: Num,
}

/// An actuator.
#[derive(Debug)]
pub(crate) struct DActuator {
    pub(crate) number: (i64, Span),
    pub(crate) name: Named,
    pub(crate) driven: Driven,
    pub(crate) role: Role,
    /// Span of the `role` value.
    pub(crate) role_span: Span,
    pub(crate) limit: Num,
    /// Index into [`Draft::drives`].
    pub(crate) drive: Option<usize>,
    /// `stroke = [min, max]` and the span of the list, where given.
    pub(crate) stroke: Option<([Num; 2], Span)>,
}

/// A namespace of declared names (`bodies`).
struct Namespace {
    singular: &'static str,
    plural: &'static str,
    index: HashMap<String, (usize, Span)>,
    names: Vec<String>,
}

impl Namespace {
    fn new(singular: &'static str, plural: &'static str) -> Self {
        Namespace {
            singular,
            plural,
            index: HashMap::new(),
            names: Vec::new(),
        }
    }

    fn get(&self, name: &str) -> Option<usize> {
        self.index.get(name).map(|(i, _)| *i)
    }
}

/// A parameter definition while the parameters are resolved.
enum ParamDef {
    Number(f64),
    Expr(Expr, Option<usize>),
    Failed,
}

struct Resolver<'s, 't> {
    source: &'s Source<'t>,
    diags: Diags,
    /// Parameter values; `None` for a parameter whose definition is in error.
    params: HashMap<String, Option<f64>>,
    param_names: Vec<String>,
}

/// Byte offset in the file of the first character of a string value's text, when the string
/// is written without escapes (so that offsets inside the text map one to one).
pub(crate) fn text_base(source: &str, span: &Span, text: &str) -> Option<usize> {
    let raw = source.get(span.clone())?;
    for quote in ["\"\"\"", "'''", "\"", "'"] {
        let q = quote.len();
        if raw.len() >= 2 * q && raw.starts_with(quote) && raw.ends_with(quote) {
            let inner = &raw[q..raw.len() - q];
            if inner == text {
                return Some(span.start + q);
            }
            if q == 3 {
                for newline in ["\n", "\r\n"] {
                    if inner.strip_prefix(newline) == Some(text) {
                        return Some(span.start + q + newline.len());
                    }
                }
            }
            return None;
        }
    }
    None
}

/// Maps a span inside an expression's text to the file.
pub(crate) fn map_span(base: Option<usize>, whole: &Span, inner: &Span) -> Span {
    match base {
        Some(b) => b + inner.start..b + inner.end,
        None => whole.clone(),
    }
}

/// Resolves a parsed spec; `Err` with every problem this phase found.
pub(crate) fn resolve(spec: &raw::Spec, source: &Source) -> Result<Draft, Diags> {
    let mut r = Resolver {
        source,
        diags: Diags::default(),
        params: HashMap::new(),
        param_names: Vec::new(),
    };
    let draft = r.spec(spec);
    match draft {
        Some(draft) if r.diags.is_empty() => Ok(draft),
        Some(_) => Err(r.diags),
        None => {
            if r.diags.is_empty() {
                // Every failure reports before it returns `None`; keep the error visible
                // should one ever not.
                r.diags.error(
                    0..0,
                    "internal error: resolution failed without a diagnostic",
                );
            }
            Err(r.diags)
        }
    }
}

impl Resolver<'_, '_> {
    // ---- names ---------------------------------------------------------------------------

    /// Declares `name` in `ns`; reports a duplicate or a name that is not an identifier.
    fn declare(&mut self, ns: &mut Namespace, name: &SStr, index: usize) {
        let text = name.get_ref();
        let span = name.span();
        if !expr::is_identifier(text) {
            self.diags.error_hint(
                span.clone(),
                format!("{} name `{text}` is not an identifier", ns.singular),
                "names are ASCII letters, digits and `_`, not starting with a digit",
            );
        }
        if let Some((_, first)) = ns.index.get(text) {
            let line = self.source.line(first.start);
            self.diags.error_hint(
                span,
                format!("duplicate {} name `{text}`", ns.singular),
                format!("the first {} `{text}` is at line {line}", ns.singular),
            );
            return;
        }
        ns.index.insert(text.clone(), (index, span));
        ns.names.push(text.clone());
    }

    /// Looks a reference up in `ns`, reporting an unknown name.
    fn lookup(&mut self, ns: &Namespace, name: &SStr) -> Option<Ref> {
        match ns.get(name.get_ref()) {
            Some(index) => Some(Ref {
                index,
                span: name.span(),
            }),
            None => {
                let known: Vec<&str> = ns.names.iter().map(String::as_str).collect();
                self.diags.error_hint(
                    name.span(),
                    format!("unknown {} `{}`", ns.singular, name.get_ref()),
                    suggest::unknown_hint(name.get_ref(), ns.plural, &known),
                );
                None
            }
        }
    }

    /// Checks a string against a fixed set of choices.
    fn choice<T: Copy>(&mut self, what: &str, value: &SStr, choices: &[(&str, T)]) -> Option<T> {
        if let Some((_, v)) = choices.iter().find(|(n, _)| n == value.get_ref()) {
            return Some(*v);
        }
        let names: Vec<String> = choices.iter().map(|(n, _)| format!("\"{n}\"")).collect();
        self.diags.error_hint(
            value.span(),
            format!("unknown {what} `{}`", value.get_ref()),
            format!("{what} is one of {}", names.join(", ")),
        );
        None
    }

    // ---- values --------------------------------------------------------------------------

    /// Parses an expression written as a string value, reporting syntax errors.
    fn parse_expr(&mut self, text: &str, span: &Span) -> Option<(Expr, Option<usize>)> {
        let base = text_base(self.source.text, span, text);
        match expr::parse(text) {
            Ok(e) => Some((e, base)),
            Err(e) => {
                self.diags
                    .push(map_span(base, span, &e.span), e.message, e.hint);
                None
            }
        }
    }

    /// Reports each name of `e` that is not a parameter; true if all are known.
    fn check_names(&mut self, e: &Expr, base: Option<usize>, span: &Span) -> bool {
        let mut ok = true;
        for (name, inner) in e.names() {
            if !self.params.contains_key(name) {
                let known: Vec<&str> = self.param_names.iter().map(String::as_str).collect();
                self.diags.error_hint(
                    map_span(base, span, &inner),
                    format!("unknown parameter `{name}`"),
                    suggest::unknown_hint(name, "parameters", &known),
                );
                ok = false;
            }
        }
        ok
    }

    /// Evaluates an expression whose names are all known; `None` (reported) if it is not
    /// finite, `None` (silently) if it uses a parameter that is itself in error.
    fn eval(&mut self, e: &Expr, base: Option<usize>, span: &Span) -> Option<f64> {
        let params = &self.params;
        if e.names()
            .any(|(name, _)| params.get(name).copied().flatten().is_none())
        {
            return None;
        }
        let lookup = |name: &str| params.get(name).copied().flatten();
        match e.eval(&lookup) {
            Ok(v) => Some(v),
            Err(err) => {
                self.diags
                    .push(map_span(base, span, &err.span), err.message, err.hint);
                None
            }
        }
    }

    /// A number or expression value, finite and at most [`MAX_MAGNITUDE`] in magnitude.
    fn num(&mut self, value: &SVal) -> Option<Num> {
        let span = value.span();
        let v = match value.get_ref() {
            Value::Number(v) => {
                if !v.is_finite() {
                    self.diags.error(span, format!("value `{v}` is not finite"));
                    return None;
                }
                *v
            }
            Value::Expr(text) => {
                let (e, base) = self.parse_expr(text, &span)?;
                if !self.check_names(&e, base, &span) {
                    return None;
                }
                self.eval(&e, base, &span)?
            }
        };
        if v.abs() > MAX_MAGNITUDE {
            self.diags.error_hint(
                span,
                format!("value {v:e} is too large: magnitudes above {MAX_MAGNITUDE:e} are refused"),
                "parakin's units are SI (m, kg, s, N, rad); a value this large is no physical \
                 dimension and would overflow the kinematics and dynamics",
            );
            return None;
        }
        Some(Num { v, span })
    }

    /// An optional `what = [min, max]`: `Some(None)` when not given, `Some(Some(..))` with
    /// the two numbers and the span of the list, `None` after an error (reported here or,
    /// for a bad number, by [`Self::num`]). The order of min and max is checked later.
    fn interval(&mut self, what: &str, value: Option<&SVec>) -> Option<Option<([Num; 2], Span)>> {
        let Some(list) = value else {
            return Some(None);
        };
        match list.get_ref().as_slice() {
            [lo, hi] => match (self.num(lo), self.num(hi)) {
                (Some(lo), Some(hi)) => Some(Some(([lo, hi], list.span()))),
                _ => None,
            },
            other => {
                self.diags.error_hint(
                    list.span(),
                    format!("`{what}` needs 2 values, found {}", other.len()),
                    format!("write `{what} = [min, max]`"),
                );
                None
            }
        }
    }

    /// A list of exactly `N` numbers.
    fn vector<const N: usize>(&mut self, what: &str, value: &SVec) -> Option<[f64; N]> {
        let items = value.get_ref();
        if items.len() != N {
            self.diags.error_hint(
                value.span(),
                format!("`{what}` needs {N} values, found {}", items.len()),
                format!("write `{what} = [{}]`", vec!["0"; N].join(", ")),
            );
            return None;
        }
        let mut out = [0.0; N];
        let mut ok = true;
        for (slot, item) in out.iter_mut().zip(items) {
            match self.num(item) {
                Some(n) => *slot = n.v,
                None => ok = false,
            }
        }
        ok.then_some(out)
    }

    fn vec3(&mut self, what: &str, value: &SVec) -> Option<Vec3> {
        let v = self.vector::<3>(what, value)?;
        Some(Vec3 {
            v,
            span: value.span(),
        })
    }

    /// An optional point, default the origin.
    fn point(&mut self, what: &str, value: &Option<SVec>) -> Option<[f64; 3]> {
        match value {
            Some(v) => self.vector::<3>(what, v),
            None => Some([0.0; 3]),
        }
    }

    // ---- parameters ----------------------------------------------------------------------

    // The indices are those of `entries`, into vectors of its length (`defs`, `deps`,
    // `values`, `state`, ...), and the depth-first search's own stack positions: an
    // invariant of the algorithm, whatever the spec says.
    #[allow(clippy::indexing_slicing)]
    fn parameters(&mut self, entries: &raw::Entries<SVal>) -> Option<Vec<(String, f64)>> {
        let entries = &entries.0;
        let mut defs: Vec<ParamDef> = Vec::with_capacity(entries.len());
        let mut index: HashMap<&str, usize> = HashMap::new();
        for (i, (key, value)) in entries.iter().enumerate() {
            let name = key.get_ref();
            if !expr::is_identifier(name) {
                self.diags.error_hint(
                    key.span(),
                    format!("parameter name `{name}` is not an identifier"),
                    "expressions can only refer to names of ASCII letters, digits and `_`, \
                     not starting with a digit",
                );
            } else if expr::is_reserved(name) {
                self.diags.error_hint(
                    key.span(),
                    format!("parameter name `{name}` is reserved"),
                    "`pi` and the function names sqrt, sin, cos, tan, atan, atan2, abs cannot \
                     name parameters",
                );
            }
            index.insert(name.as_str(), i);
            self.param_names.push(name.clone());
            let def = match value.get_ref() {
                Value::Number(v) if v.is_finite() => ParamDef::Number(*v),
                Value::Number(v) => {
                    self.diags
                        .error(value.span(), format!("value `{v}` is not finite"));
                    ParamDef::Failed
                }
                Value::Expr(text) => match self.parse_expr(text, &value.span()) {
                    Some((e, base)) => ParamDef::Expr(e, base),
                    None => ParamDef::Failed,
                },
            };
            defs.push(def);
        }

        // Dependencies, reporting unknown names.
        let known: Vec<&str> = self.param_names.iter().map(String::as_str).collect();
        let mut deps: Vec<Vec<(usize, Span)>> = vec![Vec::new(); defs.len()];
        for (i, def) in defs.iter_mut().enumerate() {
            let ParamDef::Expr(e, base) = def else {
                continue;
            };
            let span = entries[i].1.span();
            let mut ok = true;
            for (name, inner) in e.names() {
                let at = map_span(*base, &span, &inner);
                match index.get(name) {
                    Some(&d) => deps[i].push((d, at)),
                    None => {
                        self.diags.error_hint(
                            at,
                            format!("unknown parameter `{name}`"),
                            suggest::unknown_hint(name, "parameters", &known),
                        );
                        ok = false;
                    }
                }
            }
            if !ok {
                *def = ParamDef::Failed;
            }
        }

        // Depth-first, iteratively: cycles, then values in dependency order.
        const NEW: u8 = 0;
        const ACTIVE: u8 = 1;
        const DONE: u8 = 2;
        let n = defs.len();
        let mut state = vec![NEW; n];
        let mut stack_pos = vec![usize::MAX; n];
        let mut failed: Vec<bool> = defs.iter().map(|d| matches!(d, ParamDef::Failed)).collect();
        let mut values: Vec<Option<f64>> = vec![None; n];
        for root in 0..n {
            if state[root] != NEW {
                continue;
            }
            let mut stack: Vec<(usize, usize)> = vec![(root, 0)];
            state[root] = ACTIVE;
            stack_pos[root] = 0;
            while let Some(top) = stack.last_mut() {
                let (node, next) = *top;
                if next < deps[node].len() {
                    top.1 += 1;
                    let (d, ref at) = deps[node][next];
                    match state[d] {
                        NEW => {
                            state[d] = ACTIVE;
                            stack_pos[d] = stack.len();
                            stack.push((d, 0));
                        }
                        ACTIVE => {
                            let cycle: Vec<usize> =
                                stack[stack_pos[d]..].iter().map(|(p, _)| *p).collect();
                            let mut path: Vec<String> = cycle
                                .iter()
                                .map(|&p| format!("`{}`", entries[p].0.get_ref()))
                                .collect();
                            path.push(format!("`{}`", entries[d].0.get_ref()));
                            if path.len() > 12 {
                                let last = path.len() - 1;
                                path.splice(10..last, ["...".to_string()]);
                            }
                            self.diags.error_hint(
                                at.clone(),
                                format!("parameters form a cycle: {}", path.join(" -> ")),
                                "a parameter cannot depend on itself, directly or through others",
                            );
                            for p in cycle {
                                failed[p] = true;
                            }
                        }
                        _ => {}
                    }
                } else {
                    stack.pop();
                    state[node] = DONE;
                    if failed[node] {
                        continue;
                    }
                    if deps[node].iter().any(|(d, _)| values[*d].is_none()) {
                        failed[node] = true;
                        continue;
                    }
                    values[node] = match &defs[node] {
                        ParamDef::Number(v) => Some(*v),
                        ParamDef::Expr(e, base) => {
                            let lookup = |name: &str| index.get(name).and_then(|&d| values[d]);
                            match e.eval(&lookup) {
                                Ok(v) => Some(v),
                                Err(err) => {
                                    let span = entries[node].1.span();
                                    self.diags.push(
                                        map_span(*base, &span, &err.span),
                                        err.message,
                                        err.hint,
                                    );
                                    None
                                }
                            }
                        }
                        ParamDef::Failed => None,
                    };
                    failed[node] = values[node].is_none();
                }
            }
        }
        for (i, (key, _)) in entries.iter().enumerate() {
            // The first definition of a name wins; TOML rejects duplicate keys anyway.
            self.params
                .entry(key.get_ref().clone())
                .or_insert(values[i]);
        }
        let resolved: Option<Vec<(String, f64)>> = entries
            .iter()
            .zip(&values)
            .map(|((key, _), v)| v.map(|v| (key.get_ref().clone(), v)))
            .collect();
        resolved
    }

    // ---- the spec ------------------------------------------------------------------------

    fn spec(&mut self, spec: &raw::Spec) -> Option<Draft> {
        let parameters = self.parameters(&spec.parameters);

        let m = spec.mechanism.get_ref();
        let gravity = self.vector::<3>("gravity", &m.gravity);

        let mut coordinate_ns = Namespace::new("coordinate", "coordinates");
        let mut coordinates = Vec::new();
        for (i, c) in spec.coordinate.iter().enumerate() {
            let c = c.get_ref();
            self.declare(&mut coordinate_ns, &c.name, i);
            let home = self.num(&c.home);
            let range = self.interval("range", c.range.as_ref());
            if let (Some(home), Some(range)) = (home, range) {
                coordinates.push(DCoordinate {
                    name: named(&c.name),
                    home,
                    range,
                });
            }
        }

        let mut body_ns = Namespace::new("body", "bodies");
        let mut bodies = Vec::new();
        for (i, b) in spec.body.iter().enumerate() {
            let span = b.span();
            let b = b.get_ref();
            self.declare(&mut body_ns, &b.name, i);
            if let Some(body) = self.body(b, span) {
                bodies.push(body);
            }
        }

        let mut point_ns = Namespace::new("point", "points");
        let mut points: Vec<Option<DPoint>> = Vec::new();
        for (i, (key, p)) in spec.points.0.iter().enumerate() {
            self.declare(&mut point_ns, key, i);
            let body = self.lookup(&body_ns, &p.body);
            let at = self.vector::<3>("at", &p.at);
            points.push(match (body, at) {
                (Some(body), Some(at)) => Some(DPoint {
                    body: body.index,
                    at,
                }),
                _ => None,
            });
        }

        let mut joint_ns = Namespace::new("joint", "joints");
        let mut joints = Vec::new();
        for (i, j) in spec.joint.iter().enumerate() {
            let span = j.span();
            let j = j.get_ref();
            self.declare(&mut joint_ns, &j.name, i);
            if let Some(joint) = self.joint(j, span, &body_ns, &coordinate_ns) {
                joints.push(joint);
            }
        }

        let default_lower = spec.limb_links.as_ref().and_then(|l| l.lower.as_ref());
        let default_upper = spec.limb_links.as_ref().and_then(|l| l.upper.as_ref());
        let default_lower = default_lower.map(|l| self.link(l.get_ref()));
        let default_upper = default_upper.map(|l| self.link(l.get_ref()));
        let mut limb_ns = Namespace::new("limb", "limbs");
        let mut limbs = Vec::new();
        for (i, l) in spec.limb.iter().enumerate() {
            let span = l.span();
            let l = l.get_ref();
            self.declare(&mut limb_ns, &l.name, i);
            let from = self.lookup(&point_ns, &l.from);
            let to = self.lookup(&point_ns, &l.to);
            let dyad = match &l.kind {
                None => Some(false),
                Some(kind) => self.choice("limb kind", kind, &[("length", false), ("dyad", true)]),
            };
            let kind = match dyad {
                Some(false) => self.length_limb(l, &default_lower, &default_upper),
                Some(true) => self.dyad(l, span).map(DLimbKind::Dyad),
                None => None,
            };
            let end = |r: Ref| points.get(r.index).cloned().flatten().map(|p| (p, r.span));
            let from = from.and_then(end);
            let to = to.and_then(end);
            if let (Some(from), Some(to), Some(kind)) = (from, to, kind) {
                limbs.push(DLimb {
                    name: named(&l.name),
                    from,
                    to,
                    kind,
                });
            }
        }

        let mut drive_ns = Namespace::new("drive", "drives");
        let mut drives: Vec<Option<DDrive>> = Vec::new();
        for (i, (key, d)) in spec.drives.0.iter().enumerate() {
            self.declare(&mut drive_ns, key, i);
            drives.push(self.drive(key, d.get_ref()));
        }

        let actuators = self.actuators(spec, &limb_ns, &coordinate_ns, &drive_ns);
        let end_effector = match &m.end_effector {
            None => Some(None),
            Some(name) => self.lookup(&body_ns, name).map(Some),
        };
        let drives: Option<Vec<DDrive>> = drives.into_iter().collect();

        Some(Draft {
            name: named(&m.name),
            description: m.description.clone().unwrap_or_default(),
            gravity: gravity?,
            parameters: parameters?,
            coordinates,
            bodies,
            joints,
            limbs,
            points: spec
                .points
                .0
                .iter()
                .zip(&points)
                .filter_map(|((key, _), p)| p.clone().map(|p| (key.get_ref().to_string(), p)))
                .collect(),
            drives: drives?,
            actuators: actuators?,
            end_effector: end_effector?,
            whole: m.name.span(),
        })
    }

    fn body(&mut self, b: &raw::Body, span: Span) -> Option<DBody> {
        let fixed = b.fixed.as_ref().filter(|f| *f.get_ref()).map(|f| f.span());
        if fixed.is_some() {
            let extra = [
                ("mass", b.mass.as_ref().map(|v| v.span())),
                ("com", b.com.as_ref().map(|v| v.span())),
                ("inertia", b.inertia.as_ref().map(|v| v.span())),
            ];
            let mut ok = true;
            for (field, at) in extra {
                if let Some(at) = at {
                    self.diags.error_hint(
                        at,
                        format!(
                            "the fixed body `{}` cannot have `{field}`",
                            b.name.get_ref()
                        ),
                        "the base does not move: remove its mass properties",
                    );
                    ok = false;
                }
            }
            return ok.then(|| DBody {
                name: named(&b.name),
                fixed,
                inertia: None,
            });
        }
        let mut missing = Vec::new();
        if b.mass.is_none() {
            missing.push("`mass`");
        }
        if b.com.is_none() {
            missing.push("`com`");
        }
        if b.inertia.is_none() {
            missing.push("`inertia`");
        }
        if !missing.is_empty() {
            self.diags.error_hint(
                span,
                format!(
                    "moving body `{}` is missing {}",
                    b.name.get_ref(),
                    missing.join(", ")
                ),
                "a moving body needs `mass`, `com` and `inertia`; the base needs `fixed = true`",
            );
            return None;
        }
        let mass = b.mass.as_ref().and_then(|m| self.num(m));
        let com = b.com.as_ref().and_then(|c| self.vector::<3>("com", c));
        let tensor = b.inertia.as_ref().and_then(|i| self.inertia(i));
        let tensor_span = b.inertia.as_ref().map(|i| i.span())?;
        Some(DBody {
            name: named(&b.name),
            fixed: None,
            inertia: Some(DInertia {
                mass: mass?,
                com: com?,
                tensor: tensor?,
                tensor_span,
            }),
        })
    }

    fn inertia(&mut self, value: &SVec) -> Option<[[f64; 3]; 3]> {
        let items = value.get_ref();
        if items.len() != 3 && items.len() != 6 {
            self.diags.error_hint(
                value.span(),
                format!("`inertia` needs 3 or 6 values, found {}", items.len()),
                "write `inertia = [Ixx, Iyy, Izz]` or `[Ixx, Iyy, Izz, Ixy, Ixz, Iyz]` \
                 (about the centre of mass, body axes)",
            );
            return None;
        }
        let mut v = [0.0; 6];
        let mut ok = true;
        for (slot, item) in v.iter_mut().zip(items) {
            match self.num(item) {
                Some(n) => *slot = n.v,
                None => ok = false,
            }
        }
        let [xx, yy, zz, xy, xz, yz] = v;
        ok.then_some([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
    }

    fn joint(
        &mut self,
        j: &raw::Joint,
        span: Span,
        bodies: &Namespace,
        coordinates: &Namespace,
    ) -> Option<DJoint> {
        #[derive(Clone, Copy, PartialEq)]
        enum Type {
            Revolute,
            Prismatic,
            Universal,
            Free,
        }
        let ty = self.choice(
            "joint type",
            &j.kind,
            &[
                ("revolute", Type::Revolute),
                ("prismatic", Type::Prismatic),
                ("universal", Type::Universal),
                ("free", Type::Free),
            ],
        );
        let parent = self.lookup(bodies, &j.parent);
        let child = self.lookup(bodies, &j.child);
        let parent_point = self.point("parent_point", &j.parent_point);
        let child_point = self.point("child_point", &j.child_point);
        let ty = ty?;
        let type_name = j.kind.get_ref();

        // Fields the type does not use.
        let (wants_axis, wants_axes, wants_coordinate, wants_coordinates) = match ty {
            Type::Revolute | Type::Prismatic => (true, false, true, false),
            Type::Universal => (false, true, false, true),
            Type::Free => (false, false, false, true),
        };
        let present = [
            ("axis", j.axis.as_ref().map(|v| v.span()), wants_axis),
            ("axes", j.axes.as_ref().map(|v| v.span()), wants_axes),
            (
                "coordinate",
                j.coordinate.as_ref().map(|v| v.span()),
                wants_coordinate,
            ),
            (
                "coordinates",
                j.coordinates.as_ref().map(|v| v.span()),
                wants_coordinates,
            ),
        ];
        let mut ok = true;
        for (field, at, wanted) in &present {
            if let (Some(at), false) = (at, wanted) {
                let needs: Vec<&str> = present
                    .iter()
                    .filter(|(_, _, w)| *w)
                    .map(|(f, _, _)| *f)
                    .collect();
                self.diags.error_hint(
                    at.clone(),
                    format!("a {type_name} joint has no `{field}`"),
                    format!("a {type_name} joint takes `{}`", needs.join("` and `")),
                );
                ok = false;
            }
        }
        let missing: Vec<&str> = present
            .iter()
            .filter(|(_, at, wanted)| *wanted && at.is_none())
            .map(|(f, _, _)| *f)
            .collect();
        if !missing.is_empty() {
            self.diags.error(
                span,
                format!(
                    "{type_name} joint `{}` is missing `{}`",
                    j.name.get_ref(),
                    missing.join("` and `")
                ),
            );
            return None;
        }
        if !ok {
            return None;
        }

        let kind = match ty {
            Type::Revolute | Type::Prismatic => {
                let axis = j.axis.as_ref().and_then(|a| self.vec3("axis", a));
                let coordinate = j
                    .coordinate
                    .as_ref()
                    .and_then(|c| self.lookup(coordinates, c));
                let (axis, coordinate) = (axis?, coordinate?);
                if ty == Type::Revolute {
                    DJointKind::Revolute { axis, coordinate }
                } else {
                    DJointKind::Prismatic { axis, coordinate }
                }
            }
            Type::Universal => {
                let axes = j.axes.as_ref().and_then(|a| self.axes(a));
                let coords = j
                    .coordinates
                    .as_ref()
                    .and_then(|c| self.coordinate_list::<2>(c, coordinates));
                DJointKind::Universal {
                    axes: axes?,
                    coordinates: coords?,
                }
            }
            Type::Free => {
                let coords = j
                    .coordinates
                    .as_ref()
                    .and_then(|c| self.coordinate_list::<6>(c, coordinates));
                DJointKind::Free {
                    coordinates: coords?,
                }
            }
        };
        Some(DJoint {
            name: named(&j.name),
            parent: parent?,
            child: child?,
            parent_point: parent_point?,
            child_point: child_point?,
            kind,
        })
    }

    fn axes(&mut self, axes: &toml::Spanned<Vec<SVec>>) -> Option<[Vec3; 2]> {
        match axes.get_ref().as_slice() {
            [a, b] => {
                let a = self.vec3("axes", a);
                let b = self.vec3("axes", b);
                Some([a?, b?])
            }
            other => {
                self.diags.error_hint(
                    axes.span(),
                    format!("`axes` needs 2 axes, found {}", other.len()),
                    "write `axes = [[0, 1, 0], [1, 0, 0]]`",
                );
                None
            }
        }
    }

    fn coordinate_list<const N: usize>(
        &mut self,
        list: &toml::Spanned<Vec<SStr>>,
        coordinates: &Namespace,
    ) -> Option<[Ref; N]> {
        let items = list.get_ref();
        if items.len() != N {
            self.diags.error(
                list.span(),
                format!("`coordinates` needs {N} names, found {}", items.len()),
            );
            return None;
        }
        let refs: Vec<Option<Ref>> = items.iter().map(|c| self.lookup(coordinates, c)).collect();
        let refs: Option<Vec<Ref>> = refs.into_iter().collect();
        refs?.try_into().ok()
    }

    /// The fields of a length limb; reports the fields of a dyad.
    fn length_limb(
        &mut self,
        l: &raw::Limb,
        default_lower: &Option<Option<DLink>>,
        default_upper: &Option<Option<DLink>>,
    ) -> Option<DLimbKind> {
        let foreign = [
            ("axis", l.axis.as_ref().map(|v| v.span())),
            ("zero", l.zero.as_ref().map(|v| v.span())),
            ("proximal", l.proximal.as_ref().map(|v| v.span())),
            ("distal", l.distal.as_ref().map(|v| v.span())),
            ("branch", l.branch.as_ref().map(|v| v.span())),
            ("proximal_link", l.proximal_link.as_ref().map(|v| v.span())),
            ("distal_link", l.distal_link.as_ref().map(|v| v.span())),
        ];
        let mut ok = true;
        for (field, at) in foreign {
            if let Some(at) = at {
                self.diags.error_hint(
                    at,
                    format!("a length limb has no `{field}`"),
                    format!(
                        "`{field}` belongs to a dyad: add `kind = \"dyad\"` to limb `{}`",
                        l.name.get_ref()
                    ),
                );
                ok = false;
            }
        }
        let ends = self.end_joints(l);
        let lower = self.limb_link(l, "lower", &l.lower_link, default_lower);
        let upper = self.limb_link(l, "upper", &l.upper_link, default_upper);
        let (end_joints, lower, upper) = (ends?, lower?, upper?);
        ok.then_some(DLimbKind::Length {
            end_joints,
            lower,
            upper,
        })
    }

    /// The fields of a dyad limb; reports missing ones and those of a length limb.
    fn dyad(&mut self, l: &raw::Limb, span: Span) -> Option<DDyad> {
        let name = l.name.get_ref();
        let mut ok = true;
        for (field, at) in [
            ("lower_link", l.lower_link.as_ref().map(|v| v.span())),
            ("upper_link", l.upper_link.as_ref().map(|v| v.span())),
        ] {
            if let Some(at) = at {
                self.diags.error_hint(
                    at,
                    format!("a dyad limb has no `{field}`"),
                    "a dyad's links are `proximal_link = { mass, com, inertia }` and \
                     `distal_link = { mass, com, inertia_perpendicular }`",
                );
                ok = false;
            }
        }
        let missing: Vec<&str> = [
            ("axis", l.axis.is_none()),
            ("zero", l.zero.is_none()),
            ("proximal", l.proximal.is_none()),
            ("distal", l.distal.is_none()),
            ("branch", l.branch.is_none()),
            ("proximal_link", l.proximal_link.is_none()),
            ("distal_link", l.distal_link.is_none()),
        ]
        .iter()
        .filter(|(_, m)| *m)
        .map(|(f, _)| *f)
        .collect();
        if !missing.is_empty() {
            self.diags.error_hint(
                span,
                format!("dyad limb `{name}` is missing `{}`", missing.join("`, `")),
                "a dyad takes `axis`, `zero`, `proximal`, `distal`, `branch`, \
                 `proximal_link` and `distal_link`",
            );
            return None;
        }
        let axis = l.axis.as_ref().and_then(|v| self.vec3("axis", v));
        let zero = l.zero.as_ref().and_then(|v| self.vec3("zero", v));
        let proximal = l.proximal.as_ref().and_then(|v| self.num(v));
        let distal = l.distal.as_ref().and_then(|v| self.num(v));
        let branch = l.branch.as_ref().and_then(|b| {
            self.choice(
                "branch",
                b,
                &[
                    ("positive", Branch::Positive),
                    ("negative", Branch::Negative),
                ],
            )
        });
        let choices = [
            ("revolute", EndJoint::Revolute),
            ("universal", EndJoint::Universal),
            ("spherical", EndJoint::Spherical),
        ];
        let joints = match l.joints.get_ref().as_slice() {
            [a, b, c] => {
                let a = self.choice("dyad joint", a, &choices);
                let b = self.choice("dyad joint", b, &choices);
                let c = self.choice("dyad joint", c, &choices);
                match (a, b, c) {
                    (Some(EndJoint::Revolute), Some(b), Some(c)) => {
                        Some(([EndJoint::Revolute, b, c], l.joints.span()))
                    }
                    (Some(_), Some(_), Some(_)) => {
                        let first = l.joints.get_ref().first().map(|j| j.span());
                        self.diags.error_hint(
                            first.unwrap_or_else(|| l.joints.span()),
                            format!("the driven joint of dyad `{name}` is not revolute"),
                            "a dyad is driven at a revolute: `joints = [\"revolute\", …]`",
                        );
                        None
                    }
                    _ => None,
                }
            }
            other => {
                self.diags.error_hint(
                    l.joints.span(),
                    format!("a dyad's `joints` needs 3 joints, found {}", other.len()),
                    "write `joints = [\"revolute\", \"revolute\", \"revolute\"]` (RRR), \
                     `[\"revolute\", \"spherical\", \"spherical\"]` (RSS) or \
                     `[\"revolute\", \"universal\", \"spherical\"]` (RUS)",
                );
                None
            }
        };
        let crank = l.proximal_link.as_ref().and_then(|c| {
            let c = c.get_ref();
            let mass = self.num(&c.mass);
            let com = self.num(&c.com);
            let inertia = self.num(&c.inertia);
            Some(DCrank {
                mass: mass?,
                com: com?,
                inertia: inertia?,
            })
        });
        let distal_link = l.distal_link.as_ref().and_then(|d| self.link(d.get_ref()));
        let dyad = DDyad {
            axis: axis?,
            zero: zero?,
            proximal: proximal?,
            distal: distal?,
            branch: branch?,
            joints: joints?,
            crank: crank?,
            distal_link: distal_link?,
        };
        ok.then_some(dyad)
    }

    fn end_joints(&mut self, l: &raw::Limb) -> Option<[EndJoint; 2]> {
        let choices = [
            ("revolute", EndJoint::Revolute),
            ("universal", EndJoint::Universal),
            ("spherical", EndJoint::Spherical),
        ];
        match l.joints.get_ref().as_slice() {
            [a, b] => {
                let a = self.choice("limb end joint", a, &choices);
                let b = self.choice("limb end joint", b, &choices);
                Some([a?, b?])
            }
            other => {
                self.diags.error_hint(
                    l.joints.span(),
                    format!("`joints` needs 2 end joints, found {}", other.len()),
                    "write `joints = [\"universal\", \"spherical\"]` (the `from` end first)",
                );
                None
            }
        }
    }

    fn link(&mut self, l: &raw::LimbLink) -> Option<DLink> {
        let mass = self.num(&l.mass);
        let com = self.num(&l.com);
        let inertia = self.num(&l.inertia_perpendicular);
        Some(DLink {
            mass: mass?,
            com: com?,
            inertia: inertia?,
        })
    }

    /// A limb's own link, or the default; `Option<Option<_>>` for the default: outer `None`
    /// when there is no default, inner `None` when the default is in error.
    fn limb_link(
        &mut self,
        l: &raw::Limb,
        which: &str,
        own: &Option<toml::Spanned<raw::LimbLink>>,
        default: &Option<Option<DLink>>,
    ) -> Option<DLink> {
        if let Some(own) = own {
            return self.link(own.get_ref());
        }
        match default {
            Some(d) => d.clone(),
            None => {
                self.diags.error_hint(
                    l.name.span(),
                    format!("limb `{}` has no {which} link", l.name.get_ref()),
                    format!("give it `{which}_link = {{ mass, com, inertia_perpendicular }}` or set `{which}` in `[limb_links]`"),
                );
                None
            }
        }
    }

    fn drive(&mut self, key: &SStr, d: &raw::Drive) -> Option<DDrive> {
        #[derive(Clone, Copy, PartialEq)]
        enum T {
            BallScrew,
            Gear,
        }
        let t = self.choice(
            "transmission",
            &d.transmission,
            &[("ball_screw", T::BallScrew), ("gear", T::Gear)],
        );
        let transmission = t.and_then(|t| {
            let (needed, name, other, other_name) = match t {
                T::BallScrew => (&d.lead, "lead", &d.ratio, "ratio"),
                T::Gear => (&d.ratio, "ratio", &d.lead, "lead"),
            };
            let kind = d.transmission.get_ref();
            if let Some(other) = other {
                self.diags.error_hint(
                    other.span(),
                    format!("a {kind} transmission has no `{other_name}`"),
                    format!("a {kind} transmission takes `{name}`"),
                );
                return None;
            }
            let Some(needed) = needed else {
                self.diags.error(
                    d.transmission.span(),
                    format!("a {kind} transmission needs `{name}`"),
                );
                return None;
            };
            let v = self.num(needed)?;
            Some(match t {
                T::BallScrew => DTransmission::BallScrew { lead: v },
                T::Gear => DTransmission::Gear { ratio: v },
            })
        });
        let efficiency = self.num(&d.efficiency);
        let rotor_inertia = self.num(&d.rotor_inertia);
        let viscous_damping = self.num(&d.viscous_damping);
        let coulomb_friction = self.num(&d.coulomb_friction);
        let stiffness = self.num(&d.stiffness);
        let damping = self.num(&d.damping);
        Some(DDrive {
            name: named(key),
            transmission: transmission?,
            efficiency: efficiency?,
            rotor_inertia: rotor_inertia?,
            viscous_damping: viscous_damping?,
            coulomb_friction: coulomb_friction?,
            stiffness: stiffness?,
            damping: damping?,
        })
    }

    fn actuators(
        &mut self,
        spec: &raw::Spec,
        limbs: &Namespace,
        coordinates: &Namespace,
        drives: &Namespace,
    ) -> Option<Vec<DActuator>> {
        let mut names = Namespace::new("actuator", "actuators");
        // What each limb/coordinate is driven by: (number, span of the reference).
        let mut driven_by: HashMap<(bool, usize), (i64, Span)> = HashMap::new();
        let key = |d: &Driven| match *d {
            // Resolution refers to every limb by its spec index; validation splits them.
            Driven::Limb(i) | Driven::Dyad(i) => (true, i),
            Driven::Coordinate(i) => (false, i),
        };
        let mut out = Vec::new();
        let mut ok = true;
        for (i, a) in spec.actuator.iter().enumerate() {
            let a = a.get_ref();
            let number = *a.number.get_ref();
            let driven = match (&a.limb, &a.coordinate) {
                (Some(_), Some(c)) => {
                    self.diags.error_hint(
                        c.span(),
                        format!("actuator #{number} has both `limb` and `coordinate`"),
                        "an actuator drives exactly one limb or one coordinate",
                    );
                    None
                }
                (None, None) => {
                    self.diags.error_hint(
                        a.number.span(),
                        format!("actuator #{number} drives nothing"),
                        "give it `limb = \"...\"` or `coordinate = \"...\"`",
                    );
                    None
                }
                (Some(l), None) => self.lookup(limbs, l).map(|r| (Driven::Limb(r.index), l)),
                (None, Some(c)) => self
                    .lookup(coordinates, c)
                    .map(|r| (Driven::Coordinate(r.index), c)),
            };
            let mut driven_twice = false;
            if let Some((d, reference)) = &driven {
                if let Some((other, first)) = driven_by.get(&key(d)) {
                    let line = self.source.line(first.start);
                    self.diags.error_hint(
                        reference.span(),
                        format!(
                            "`{}` is already driven by actuator #{other}",
                            reference.get_ref()
                        ),
                        format!("actuator #{other} is at line {line}; each limb or coordinate has at most one actuator"),
                    );
                    driven_twice = true;
                } else {
                    driven_by.insert(key(d), (number, reference.span()));
                }
            }
            let name = match (&a.name, &driven) {
                (Some(n), _) => Some(n.clone()),
                (None, Some((_, reference))) => Some((*reference).clone()),
                (None, None) => None,
            };
            if let (Some(name), false) = (&name, driven_twice) {
                self.declare(&mut names, name, i);
            }
            let role = self.choice(
                "role",
                &a.role,
                &[("position", Role::Position), ("force", Role::Force)],
            );
            let limit = self.num(&a.limit);
            let drive = match &a.drive {
                None => Some(None),
                Some(d) => self.lookup(drives, d).map(|r| Some(r.index)),
            };
            let stroke = self.interval("stroke", a.stroke.as_ref());
            match (driven, name, role, limit, drive, stroke) {
                (
                    Some((driven, _)),
                    Some(name),
                    Some(role),
                    Some(limit),
                    Some(drive),
                    Some(stroke),
                ) => out.push(DActuator {
                    number: (number, a.number.span()),
                    name: named(&name),
                    driven,
                    role,
                    role_span: a.role.span(),
                    limit,
                    drive,
                    stroke,
                }),
                _ => ok = false,
            }
        }
        ok.then_some(out)
    }
}

fn named(s: &SStr) -> Named {
    Named {
        name: s.get_ref().clone(),
        span: s.span(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_base_maps_plain_strings_only() {
        let src = r#"a = "x+1"
b = 'y'
c = "q\tz"
d = """
w"""
"#;
        let find = |needle: &str| {
            let start = src.find(needle).unwrap_or(0);
            start..start + needle.len()
        };
        assert_eq!(text_base(src, &find("\"x+1\""), "x+1"), Some(5));
        assert_eq!(text_base(src, &find("'y'"), "y"), Some(15));
        assert_eq!(text_base(src, &find(r#""q\tz""#), "q\tz"), None);
        let d = find("\"\"\"\nw\"\"\"");
        assert_eq!(text_base(src, &d, "w"), Some(d.start + 4));
    }
}
