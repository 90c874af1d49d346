//! The scenario file's shape, as serde reads it (`Raw*`, unknown keys
//! refused), and its checks into a [`Scenario`]: every field finite and in
//! range, the errors naming the field.

use super::*;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawScenario {
    #[serde(default)]
    parameters: RawParameters,
    #[serde(default)]
    initial: Initial,
    profile: RawProfile,
    #[serde(default)]
    simulation: RawSimulation,
    flexible: Option<RawFlexible>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFlexible {
    modes: i64,
    material: Option<String>,
    youngs_modulus: Option<f64>,
    density: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields, default)]
struct RawParameters {
    mb: f64,
    w: f64,
    l: f64,
    r: f64,
    /// `None` when the file does not give it: the default, or the material's
    /// ρ π r² l with a `[flexible]` table.
    mr: Option<f64>,
    g: f64,
}

impl Default for RawParameters {
    fn default() -> Self {
        let BrickRodParams { mb, w, l, r, g, .. } = BrickRodParams::default();
        Self {
            mb,
            w,
            l,
            r,
            mr: None,
            g,
        }
    }
}

#[derive(Deserialize, Clone, Copy, PartialEq)]
#[serde(rename_all = "kebab-case")]
enum ProfileKind {
    BangCoastBang,
    SwingFree,
}

impl ProfileKind {
    fn name(self) -> &'static str {
        match self {
            ProfileKind::BangCoastBang => "bang-coast-bang",
            ProfileKind::SwingFree => "swing-free",
        }
    }
}

/// One flat table for both kinds, so that serde's errors point at the
/// offending key (an internally tagged enum would report the whole table); the
/// fields a kind does not use are refused in `check`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawProfile {
    kind: ProfileKind,
    thrust: f64,
    #[serde(default)]
    start: f64,
    burn: Option<f64>,
    coast: Option<f64>,
    periods: Option<i64>,
    distance: Option<f64>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawSimulation {
    t_end: Option<f64>,
    #[serde(default, deserialize_with = "method_kind")]
    integrator: Option<MethodKind>,
    rtol: Option<f64>,
    atol: Option<f64>,
    dt: Option<f64>,
    output_dt: Option<f64>,
    max_steps: Option<u64>,
    max_output_rows: Option<u64>,
}

/// The runtime's integrator names, as an unknown variant of an enum would be
/// refused.
fn method_kind<'de, D: serde::Deserializer<'de>>(de: D) -> Result<Option<MethodKind>, D::Error> {
    let name = String::deserialize(de)?;
    name.parse()
        .map(Some)
        .map_err(|_| serde::de::Error::unknown_variant(&name, &MethodKind::NAMES))
}

pub(super) fn parse(source: &str) -> Result<RawScenario, ScenarioErrorKind> {
    let parse_error = |field: String, error: toml::de::Error| {
        // serde reports a missing field at its table: name the field itself.
        let field = match error
            .message()
            .strip_prefix("missing field `")
            .and_then(|m| m.strip_suffix('`'))
        {
            Some(missing) if field.is_empty() || field == "." => missing.to_owned(),
            Some(missing) => format!("{field}.{missing}"),
            None if field == "." => String::new(),
            None => field,
        };
        ScenarioErrorKind::Parse {
            field,
            error: Box::new(error),
        }
    };
    let de = toml::Deserializer::parse(source).map_err(|e| parse_error(String::new(), e))?;
    serde_path_to_error::deserialize(de).map_err(|e| {
        let field = e.path().to_string();
        parse_error(field, e.into_inner())
    })
}

/// A semantic error: the field's dotted path and what is wrong with it.
type Invalid = (String, String);

fn invalid(field: &str, message: impl Into<String>) -> Invalid {
    (field.to_owned(), message.into())
}

fn finite(field: &str, value: f64) -> Result<f64, Invalid> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(invalid(
            field,
            format!("must be finite, got {}", Num(value)),
        ))
    }
}

fn non_negative(field: &str, value: f64) -> Result<f64, Invalid> {
    if finite(field, value)? >= 0.0 {
        Ok(value)
    } else {
        Err(invalid(
            field,
            format!("must not be negative, got {}", Num(value)),
        ))
    }
}

impl RawScenario {
    pub(super) fn check(self) -> Result<Scenario, Invalid> {
        let RawParameters { mb, w, l, r, mr, g } = self.parameters;
        let flexible = self.flexible.map(RawFlexible::check).transpose()?;
        let mr = match (mr, &flexible) {
            (Some(_), Some(_)) => {
                return Err(invalid(
                    "parameters.mr",
                    "is not a setting beside a [flexible] table: the rod mass is the \
                     material's density × π r² l",
                ));
            }
            (Some(mr), None) => mr,
            (None, None) => BrickRodParams::default().mr,
            // Replaced below, once r and l are checked.
            (None, Some(_)) => 1.0,
        };
        let mut parameters = BrickRodParams { mb, w, l, r, mr, g };
        parameters.validate().map_err(|e| {
            invalid(
                &format!("parameters.{}", e.field),
                format!("{}, got {}", e.reason, Num(e.value)),
            )
        })?;
        let i = &self.initial;
        for (name, value) in [
            ("x", i.x),
            ("theta1", i.theta1),
            ("theta2", i.theta2),
            ("x_dot", i.x_dot),
            ("theta1_dot", i.theta1_dot),
            ("theta2_dot", i.theta2_dot),
        ] {
            finite(&format!("initial.{name}"), value)?;
        }
        if let Some(f) = &flexible {
            parameters.mr = f.params(&parameters).rod_mass();
        }
        Ok(Scenario {
            parameters,
            initial: self.initial,
            profile: self.profile.check()?,
            simulation: self.simulation.check()?,
            flexible,
        })
    }
}

impl RawFlexible {
    fn check(self) -> Result<Flexible, Invalid> {
        let modes = match self.modes {
            m @ 1..=6 => m as usize,
            m => {
                return Err(invalid(
                    "flexible.modes",
                    format!("must be a whole number from 1 to {MAX_MODES}, got {m}"),
                ));
            }
        };
        let positive = |field: &str, value: f64| -> Result<f64, Invalid> {
            if finite(field, value)? > 0.0 {
                Ok(value)
            } else {
                Err(invalid(
                    field,
                    format!("must be positive, got {}", Num(value)),
                ))
            }
        };
        match (self.material, self.youngs_modulus, self.density) {
            (Some(name), None, None) => {
                let material = Material::from_name(&name).ok_or_else(|| {
                    invalid(
                        "flexible.material",
                        format!(
                            "must be one of {}, got {name:?}",
                            Material::NAMES.map(|n| format!("{n:?}")).join(", ")
                        ),
                    )
                })?;
                Ok(Flexible {
                    modes,
                    material: Some(material),
                    youngs_modulus: material.youngs_modulus(),
                    density: material.density(),
                })
            }
            (Some(_), e, _) => Err(invalid(
                if e.is_some() {
                    "flexible.youngs_modulus"
                } else {
                    "flexible.density"
                },
                "is given beside `flexible.material`: give the material or both \
                 youngs_modulus and density",
            )),
            (None, Some(e), Some(d)) => Ok(Flexible {
                modes,
                material: None,
                youngs_modulus: positive("flexible.youngs_modulus", e)?,
                density: positive("flexible.density", d)?,
            }),
            (None, None, _) => Err(invalid(
                "flexible.youngs_modulus",
                "or `flexible.material` is required by a [flexible] table",
            )),
            (None, Some(_), None) => Err(invalid(
                "flexible.density",
                "is required beside `flexible.youngs_modulus`",
            )),
        }
    }
}

impl RawProfile {
    fn check(self) -> Result<Profile, Invalid> {
        let kind = self.kind.name();
        let unused = |field: &str| {
            invalid(
                &format!("profile.{field}"),
                format!("is not a setting of kind = \"{kind}\""),
            )
        };
        let required = |field: &str| {
            invalid(
                &format!("profile.{field}"),
                format!("is required by kind = \"{kind}\""),
            )
        };
        let thrust = finite("profile.thrust", self.thrust)?;
        let start = non_negative("profile.start", self.start)?;
        match self.kind {
            ProfileKind::BangCoastBang => {
                if self.periods.is_some() {
                    return Err(unused("periods"));
                }
                if self.distance.is_some() {
                    return Err(unused("distance"));
                }
                let burn = self.burn.ok_or_else(|| required("burn"))?;
                let coast = self.coast.ok_or_else(|| required("coast"))?;
                Ok(Profile::BangCoastBang {
                    thrust,
                    burn: non_negative("profile.burn", burn)?,
                    coast: non_negative("profile.coast", coast)?,
                    start,
                })
            }
            ProfileKind::SwingFree => {
                if self.burn.is_some() {
                    return Err(invalid(
                        "profile.burn",
                        "is not a setting of kind = \"swing-free\": the burn is \
                         `periods` periods of the symmetric mode",
                    ));
                }
                let periods = match self.periods.unwrap_or(1) {
                    p @ 1..=1_000_000 => p as u32,
                    p => {
                        return Err(invalid(
                            "profile.periods",
                            format!("must be a whole number from 1 to 1000000, got {p}"),
                        ));
                    }
                };
                let coast = match (self.distance, self.coast) {
                    (Some(d), None) => SwingFreeCoast::Distance(finite("profile.distance", d)?),
                    (None, Some(c)) => SwingFreeCoast::Coast(non_negative("profile.coast", c)?),
                    (Some(_), Some(_)) => {
                        return Err(invalid(
                            "profile.distance",
                            "and `profile.coast` are both given: a swing-free profile \
                             takes exactly one of them",
                        ));
                    }
                    (None, None) => {
                        return Err(invalid(
                            "profile.distance",
                            "or `profile.coast` is required by kind = \"swing-free\"",
                        ));
                    }
                };
                Ok(Profile::SwingFree {
                    thrust,
                    periods,
                    coast,
                    start,
                })
            }
        }
    }
}

impl RawSimulation {
    /// The scenario's own rules (which settings go with which integrator, and
    /// the intervals within the run), then the runtime's checks of the
    /// settings, each error named by its field.
    fn check(self) -> Result<Simulation, Invalid> {
        let defaults = Simulation::default();
        let t_end = self.t_end.unwrap_or(defaults.t_end);
        let kind = self.integrator.unwrap_or(MethodKind::Dopri5);
        let name = kind.name();
        let method = if kind.is_adaptive() {
            if self.dt.is_some() {
                return Err(invalid(
                    "simulation.dt",
                    format!(
                        "only applies to the fixed-step integrators; {name} chooses its own \
                         steps from rtol and atol"
                    ),
                ));
            }
            let (rtol, atol) = (
                self.rtol.unwrap_or(DEFAULT_RTOL),
                self.atol.unwrap_or(DEFAULT_ATOL),
            );
            match kind {
                MethodKind::Radau5 => Method::Radau5 {
                    rtol,
                    atol,
                    initial_step: None,
                    max_step: None,
                },
                _ => Method::dopri5(rtol, atol),
            }
        } else {
            for (field, value) in [("rtol", self.rtol), ("atol", self.atol)] {
                if value.is_some() {
                    return Err(invalid(
                        &format!("simulation.{field}"),
                        format!(
                            "only applies to the adaptive integrators, not to the fixed-step \"{name}\""
                        ),
                    ));
                }
            }
            let dt = self.dt.ok_or_else(|| {
                invalid(
                    "simulation.dt",
                    format!("is required by the fixed-step integrator \"{name}\""),
                )
            })?;
            match kind {
                MethodKind::Rk4 => Method::Rk4 { dt },
                _ => Method::GaussLegendre { dt },
            }
        };
        let simulation = Simulation {
            t_end,
            method,
            output_dt: self.output_dt.unwrap_or(defaults.output_dt),
            max_steps: self.max_steps.unwrap_or(defaults.max_steps),
            max_output_rows: self.max_output_rows.unwrap_or(defaults.max_output_rows),
        };
        if simulation.max_output_rows == 0 {
            return Err(invalid(
                "simulation.max_output_rows",
                "must be at least 1, got 0",
            ));
        }
        simulation.solver().map_err(|e| match e {
            SimError::InvalidOption { option, reason } => {
                let field = if option == "t_span" { "t_end" } else { option };
                invalid(&format!("simulation.{field}"), reason)
            }
            other => invalid("simulation", other.to_string()),
        })?;
        let dt = match method {
            Method::Rk4 { dt } | Method::GaussLegendre { dt } => Some(dt),
            Method::Dopri5 { .. } | Method::Radau5 { .. } => None,
        };
        for (field, value) in [("output_dt", Some(simulation.output_dt)), ("dt", dt)] {
            if let Some(value) = value.filter(|&v| v > t_end) {
                return Err(invalid(
                    &format!("simulation.{field}"),
                    format!(
                        "must not exceed simulation.t_end = {}, got {}",
                        Num(t_end),
                        Num(value)
                    ),
                ));
            }
        }
        Ok(simulation)
    }
}
