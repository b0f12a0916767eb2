//! The spec as written: serde structs mirroring the TOML, with spans on everything a
//! diagnostic may point at. Unknown fields are rejected here; names, parameters and values
//! are checked later.

use std::fmt;
use std::marker::PhantomData;

use serde::Deserialize;
use serde::de::{self, Deserializer, MapAccess, Visitor};
use toml::Spanned;

use crate::diagnostic::{Diags, Span};

/// A number as written: a TOML number or a string holding an expression.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Value {
    /// A TOML integer or float.
    Number(f64),
    /// A string, to be parsed as an expression.
    Expr(String),
}

impl<'de> Deserialize<'de> for Value {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct ValueVisitor;
        impl Visitor<'_> for ValueVisitor {
            type Value = Value;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a number or a string holding an expression")
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Value, E> {
                Ok(Value::Number(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Value, E> {
                Ok(Value::Number(v as f64))
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Value, E> {
                Ok(Value::Number(v))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Value, E> {
                Ok(Value::Expr(v.to_string()))
            }
            fn visit_string<E: de::Error>(self, v: String) -> Result<Value, E> {
                Ok(Value::Expr(v))
            }
        }
        deserializer.deserialize_any(ValueVisitor)
    }
}

/// A spanned value.
pub(crate) type SVal = Spanned<Value>;
/// A spanned list of spanned values (a vector).
pub(crate) type SVec = Spanned<Vec<SVal>>;
/// A spanned string (a name or a reference to one).
pub(crate) type SStr = Spanned<String>;

/// A TOML table read as an ordered list of (spanned key, value), for `[parameters]`,
/// `[points]` and `[drives]`. TOML itself rejects duplicate keys.
#[derive(Debug)]
pub(crate) struct Entries<V>(pub(crate) Vec<(SStr, V)>);

impl<V> Default for Entries<V> {
    fn default() -> Self {
        Entries(Vec::new())
    }
}

impl<'de, V: Deserialize<'de>> Deserialize<'de> for Entries<V> {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct EntriesVisitor<V>(PhantomData<V>);
        impl<'de, V: Deserialize<'de>> Visitor<'de> for EntriesVisitor<V> {
            type Value = Entries<V>;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a table")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Entries<V>, A::Error> {
                let mut entries = Vec::new();
                while let Some(key) = map.next_key::<SStr>()? {
                    let value = map.next_value::<V>()?;
                    entries.push((key, value));
                }
                Ok(Entries(entries))
            }
        }
        deserializer.deserialize_map(EntriesVisitor(PhantomData))
    }
}

/// The whole spec file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Spec {
    pub(crate) mechanism: Spanned<MechanismSection>,
    #[serde(default)]
    pub(crate) parameters: Entries<SVal>,
    #[serde(default)]
    pub(crate) coordinate: Vec<Spanned<Coordinate>>,
    #[serde(default)]
    pub(crate) body: Vec<Spanned<Body>>,
    #[serde(default)]
    pub(crate) joint: Vec<Spanned<Joint>>,
    #[serde(default)]
    pub(crate) points: Entries<Point>,
    #[serde(default)]
    pub(crate) limb_links: Option<LimbLinks>,
    #[serde(default)]
    pub(crate) limb: Vec<Spanned<Limb>>,
    #[serde(default)]
    pub(crate) drives: Entries<Spanned<Drive>>,
    #[serde(default)]
    pub(crate) actuator: Vec<Spanned<Actuator>>,
}

/// `[mechanism]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct MechanismSection {
    pub(crate) name: SStr,
    #[serde(default)]
    pub(crate) description: Option<String>,
    pub(crate) gravity: SVec,
    /// The body that carries the tool or payload (default: the deepest in the tree).
    #[serde(default)]
    pub(crate) end_effector: Option<SStr>,
}

/// `[[coordinate]]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Coordinate {
    pub(crate) name: SStr,
    pub(crate) home: SVal,
    #[serde(default)]
    pub(crate) range: Option<SVec>,
}

/// `[[body]]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Body {
    pub(crate) name: SStr,
    #[serde(default)]
    pub(crate) fixed: Option<Spanned<bool>>,
    #[serde(default)]
    pub(crate) mass: Option<SVal>,
    #[serde(default)]
    pub(crate) com: Option<SVec>,
    #[serde(default)]
    pub(crate) inertia: Option<SVec>,
}

/// `[[joint]]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Joint {
    pub(crate) name: SStr,
    #[serde(rename = "type")]
    pub(crate) kind: SStr,
    pub(crate) parent: SStr,
    pub(crate) child: SStr,
    #[serde(default)]
    pub(crate) parent_point: Option<SVec>,
    #[serde(default)]
    pub(crate) child_point: Option<SVec>,
    #[serde(default)]
    pub(crate) axis: Option<SVec>,
    #[serde(default)]
    pub(crate) axes: Option<Spanned<Vec<SVec>>>,
    #[serde(default)]
    pub(crate) coordinate: Option<SStr>,
    #[serde(default)]
    pub(crate) coordinates: Option<Spanned<Vec<SStr>>>,
}

/// An entry of `[points]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Point {
    pub(crate) body: SStr,
    pub(crate) at: SVec,
}

/// `[limb_links]`: the default links of every limb.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct LimbLinks {
    #[serde(default)]
    pub(crate) lower: Option<Spanned<LimbLink>>,
    #[serde(default)]
    pub(crate) upper: Option<Spanned<LimbLink>>,
}

/// One limb link's mass properties.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct LimbLink {
    pub(crate) mass: SVal,
    pub(crate) com: SVal,
    pub(crate) inertia_perpendicular: SVal,
}

/// A dyad's crank: mass, centre of mass along the crank from the pivot, and the inertia
/// about the axis through the centre of mass parallel to the driven joint's axis.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct CrankLink {
    pub(crate) mass: SVal,
    pub(crate) com: SVal,
    pub(crate) inertia: SVal,
}

/// `[[limb]]`: a length limb (`kind = "length"`, the default) or a dyad (`kind = "dyad"`,
/// which takes `axis`, `zero`, `proximal`, `distal`, `branch`, `proximal_link` and
/// `distal_link` instead of `lower_link` and `upper_link`).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Limb {
    pub(crate) name: SStr,
    #[serde(default)]
    pub(crate) kind: Option<SStr>,
    pub(crate) from: SStr,
    pub(crate) to: SStr,
    pub(crate) joints: Spanned<Vec<SStr>>,
    #[serde(default)]
    pub(crate) lower_link: Option<Spanned<LimbLink>>,
    #[serde(default)]
    pub(crate) upper_link: Option<Spanned<LimbLink>>,
    #[serde(default)]
    pub(crate) axis: Option<SVec>,
    #[serde(default)]
    pub(crate) zero: Option<SVec>,
    #[serde(default)]
    pub(crate) proximal: Option<SVal>,
    #[serde(default)]
    pub(crate) distal: Option<SVal>,
    #[serde(default)]
    pub(crate) branch: Option<SStr>,
    #[serde(default)]
    pub(crate) proximal_link: Option<Spanned<CrankLink>>,
    #[serde(default)]
    pub(crate) distal_link: Option<Spanned<LimbLink>>,
}

/// `[drives.NAME]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Drive {
    pub(crate) transmission: SStr,
    #[serde(default)]
    pub(crate) lead: Option<SVal>,
    #[serde(default)]
    pub(crate) ratio: Option<SVal>,
    pub(crate) efficiency: SVal,
    pub(crate) rotor_inertia: SVal,
    pub(crate) viscous_damping: SVal,
    pub(crate) coulomb_friction: SVal,
    pub(crate) stiffness: SVal,
    pub(crate) damping: SVal,
}

/// `[[actuator]]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Actuator {
    pub(crate) number: Spanned<i64>,
    #[serde(default)]
    pub(crate) name: Option<SStr>,
    #[serde(default)]
    pub(crate) limb: Option<SStr>,
    #[serde(default)]
    pub(crate) coordinate: Option<SStr>,
    pub(crate) role: SStr,
    pub(crate) limit: SVal,
    #[serde(default)]
    pub(crate) drive: Option<SStr>,
    #[serde(default)]
    pub(crate) stroke: Option<SVec>,
}

/// Parses the TOML into [`Spec`], turning a syntax or shape error into a diagnostic.
pub(crate) fn parse(source: &str, diags: &mut Diags) -> Option<Spec> {
    parse_as::<Spec>(source, diags)
}

/// Parses the TOML into `T`, turning a syntax or shape error into a diagnostic.
pub(crate) fn parse_as<T: serde::de::DeserializeOwned>(
    source: &str,
    diags: &mut Diags,
) -> Option<T> {
    match toml::from_str::<T>(source) {
        Ok(parsed) => Some(parsed),
        Err(error) => {
            let span: Span = error.span().unwrap_or(0..0);
            let (mut message, mut hint) = split_message(error.message());
            if message == "duplicate key" {
                if let Some(key) = source.get(span.clone()).filter(|k| !k.contains('\n')) {
                    message = format!("duplicate key `{}`", key.trim());
                }
                hint = Some("a key may appear only once in a table".to_string());
            }
            diags.push(span, message, hint);
            None
        }
    }
}

/// Splits serde's `unknown field `x`, expected one of `a`, `b`` into a message and a hint.
fn split_message(message: &str) -> (String, Option<String>) {
    let message = message.trim();
    if let Some(rest) = message.strip_prefix("unknown field ") {
        if let Some((field, expected)) = rest.split_once(", expected ") {
            let expected = expected.strip_prefix("one of ").unwrap_or(expected).trim();
            return (
                format!("unknown field {field}"),
                Some(format!("allowed fields are: {expected}")),
            );
        }
        if let Some((field, _)) = rest.split_once(", there are no fields") {
            return (
                format!("unknown field {field}"),
                Some("this table takes no fields".to_string()),
            );
        }
    }
    if let Some(field) = message.strip_prefix("missing field ") {
        return (
            format!("missing field {field}"),
            Some(format!("add {field} to this table")),
        );
    }
    (message.to_string(), None)
}
