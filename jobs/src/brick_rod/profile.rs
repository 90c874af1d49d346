//! The thrust profile of a scenario, built before any file is written.

use lagrangian::runtime::{input::BangCoastBang, input::ProfileError, input::SwingFree};
use lagrangian_models::brick_rod::BrickRods;

use super::AppError;
use super::scenario::{Profile, Scenario, SwingFreeCoast};

/// The thrust profile of a scenario, as the input of every model.
#[derive(Debug, Clone, PartialEq)]
pub struct BuiltProfile {
    /// The profile (a swing-free one is a bang-coast-bang with a computed burn and coast).
    pub input: BangCoastBang<2>,
    /// `bang-coast-bang` or `swing-free`.
    pub kind: &'static str,
    /// For swing-free: the period of the excited (symmetric) mode (s).
    pub period: Option<f64>,
}

/// Builds the scenario's profile; a swing-free one from the linearization of
/// the generated model at rest. `name` (the job's label) only names it in the error.
pub fn build_profile(name: &str, scenario: &Scenario) -> Result<BuiltProfile, AppError> {
    let error = |source: ProfileError| AppError::Profile {
        scenario: name.to_owned(),
        field: profile_field(&source),
        source,
    };
    match scenario.profile {
        Profile::BangCoastBang {
            thrust,
            burn,
            coast,
            start,
        } => {
            let input = BangCoastBang::new(thrust, burn, coast)
                .and_then(|p| p.starting_at(start))
                .map_err(error)?;
            Ok(BuiltProfile {
                input,
                kind: "bang-coast-bang",
                period: None,
            })
        }
        Profile::SwingFree {
            thrust,
            periods,
            coast,
            start,
        } => {
            let builder = SwingFree::builder::<3>(thrust)
                .periods(periods)
                .start(start);
            let builder = match coast {
                SwingFreeCoast::Distance(d) => builder.distance(d),
                SwingFreeCoast::Coast(c) => builder.coast(c),
            };
            let system = BrickRods::from(scenario.parameters);
            let profile = builder.build(&system).map_err(error)?;
            Ok(BuiltProfile {
                input: *profile.profile(),
                kind: "swing-free",
                period: Some(profile.period()),
            })
        }
    }
}

/// The scenario field a profile error is about.
fn profile_field(e: &ProfileError) -> String {
    let field = match e {
        ProfileError::InvalidTime { name, .. } | ProfileError::NonFinite { name, .. } => name,
        ProfileError::ZeroPeriods => "periods",
        ProfileError::DistanceTooShort { .. }
        | ProfileError::WrongDirection { .. }
        | ProfileError::NoAcceleration { .. }
        | ProfileError::NoRigidMode => "distance",
        ProfileError::NoExcitedMode { .. } => "kind",
        ProfileError::Modal(_) => return "parameters".into(),
    };
    format!("profile.{field}")
}
