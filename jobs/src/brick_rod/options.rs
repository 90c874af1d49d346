//! What the job runs: its options and the named scenarios (the two default
//! profiles, or one scenario file).

use std::path::PathBuf;

use lagrangian_models::brick_rod::BrickRodParams;

use super::scenario::{Initial, Profile, Scenario, Simulation, SwingFreeCoast};
use super::{DEFAULT_BANG_BURN, DEFAULT_DISTANCE, DEFAULT_START, DEFAULT_THRUST};

/// What to run and where to write.
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// A scenario file to run instead of the two default profiles.
    pub scenario: Option<PathBuf>,
    /// Output directory, created if missing.
    pub out: PathBuf,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            scenario: None,
            out: PathBuf::from("out"),
        }
    }
}

/// A named scenario: `name` prefixes its output files.
#[derive(Debug, Clone, PartialEq)]
pub struct Job {
    /// File-name prefix and column title (`bang-coast-bang`, or the scenario file's stem).
    pub name: String,
    /// How errors name the job: the scenario file, or `default profile NAME`.
    pub label: String,
    /// What to simulate.
    pub scenario: Scenario,
}

/// Coast that makes a bang-coast-bang of `thrust` per thruster and `burn`
/// move the centre of mass by `distance`:
/// `coast = distance (mb + 2 mr) / (2 thrust burn) − burn`.
pub fn coast_for_distance(p: &BrickRodParams, thrust: f64, burn: f64, distance: f64) -> f64 {
    distance * (p.mb + 2.0 * p.mr) / (2.0 * thrust * burn) - burn
}

/// The two default jobs: [`jobs_with`] the default thrust and distance.
pub fn default_jobs() -> Vec<Job> {
    jobs_with(DEFAULT_THRUST, DEFAULT_DISTANCE, "")
}

/// A bang-coast-bang whose burn ([`DEFAULT_BANG_BURN`]) is not a whole number
/// of periods and a swing-free profile whose burn is one symmetric period,
/// with the same `thrust` per thruster and the same rigid-body `distance`,
/// the default parameters and integration; `suffix` is appended to the names.
pub fn jobs_with(thrust: f64, distance: f64, suffix: &str) -> Vec<Job> {
    let parameters = BrickRodParams::default();
    let simulation = Simulation::default();
    let scenario = |profile| Scenario {
        parameters,
        initial: Initial::default(),
        profile,
        simulation,
        flexible: None,
    };
    vec![
        Job {
            name: format!("bang-coast-bang{suffix}"),
            label: format!("default profile bang-coast-bang{suffix}"),
            scenario: scenario(Profile::BangCoastBang {
                thrust,
                burn: DEFAULT_BANG_BURN,
                coast: coast_for_distance(&parameters, thrust, DEFAULT_BANG_BURN, distance),
                start: DEFAULT_START,
            }),
        },
        Job {
            name: format!("swing-free{suffix}"),
            label: format!("default profile swing-free{suffix}"),
            scenario: scenario(Profile::SwingFree {
                thrust,
                periods: 1,
                coast: SwingFreeCoast::Distance(distance),
                start: DEFAULT_START,
            }),
        },
    ]
}
