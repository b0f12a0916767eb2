//! Plant inertial parameters π_plant: helpers to derive them from the spec's nominal π.
//!
//! Every inertial parameter of a body (mass m, first moments h = m·c, the inertia tensor I
//! about the body origin) and of a limb link (μ₀ = m, μ₁, μ₂) is linear in that body's mass
//! at fixed geometry, so scaling the whole vector by a factor scales every mass while keeping
//! every centre of mass and radius of gyration.

/// A bad request to a parameter helper.
#[derive(Debug, Clone, PartialEq)]
pub enum ParameterError {
    /// No parameter named `BODY.mass` exists (the base, a limb link, or a misspelling).
    UnknownBody {
        /// The body name asked for.
        body: String,
    },
    /// A scale factor or mass that is not finite, or negative (or zero for a scale).
    InvalidValue {
        /// What the value was for.
        what: &'static str,
        /// The value.
        value: f64,
    },
}

impl std::fmt::Display for ParameterError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ParameterError::UnknownBody { body } => {
                write!(
                    f,
                    "no inertial parameter `{body}.mass`: not a moving body of the spec"
                )
            }
            ParameterError::InvalidValue { what, value } => write!(f, "invalid {what}: {value}"),
        }
    }
}

impl std::error::Error for ParameterError {}

/// π scaled by `factor`: every body's and limb link's mass times `factor`, geometry kept
/// (π is linear in mass). `factor` must be finite and > 0.
pub fn scale_masses<const P: usize>(
    params: &[f64; P],
    factor: f64,
) -> Result<[f64; P], ParameterError> {
    if !(factor.is_finite() && factor > 0.0) {
        return Err(ParameterError::InvalidValue {
            what: "mass scale factor",
            value: factor,
        });
    }
    let mut out = *params;
    for p in &mut out {
        *p *= factor;
    }
    Ok(out)
}

/// π with a point mass `mass` (kg, finite, ≥ 0) added at the origin of body `body`.
///
/// A point mass m at the body origin has first moment m·0 = 0 and inertia 0 about the
/// origin, so it adds only to the parameter named `BODY.mass` in `names` (use
/// `M::PARAMETER_NAMES`); an unknown body is an error, never silently ignored.
pub fn add_point_mass<const P: usize>(
    params: &[f64; P],
    names: &[&str; P],
    body: &str,
    mass: f64,
) -> Result<[f64; P], ParameterError> {
    if !(mass.is_finite() && mass >= 0.0) {
        return Err(ParameterError::InvalidValue {
            what: "point mass",
            value: mass,
        });
    }
    let mut out = *params;
    let parameter = out
        .iter_mut()
        .zip(names)
        .find_map(|(p, n)| (n.strip_suffix(".mass") == Some(body)).then_some(p))
        .ok_or_else(|| ParameterError::UnknownBody {
            body: body.to_string(),
        })?;
    *parameter += mass;
    Ok(out)
}
