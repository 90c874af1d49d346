//! Scenario files of the brick-rod job: what to simulate, read from TOML.
//!
//! ```toml
//! [parameters]   # BrickRodParams; every field optional, defaults from brick-rod.md
//! mb = 2.0       # brick mass, kg
//! w = 0.3        # brick width, m
//! l = 1.0        # rod length, m
//! r = 0.025      # rod radius, m
//! mr = 0.5       # mass of one rod, kg
//! g = 9.81       # gravity, m/s²
//!
//! [initial]      # every field optional, default 0
//! x = 0.0        # brick position, m
//! theta1 = 0.0   # rod angles from the downward vertical, rad
//! theta2 = 0.0
//! x_dot = 0.0    # m/s
//! theta1_dot = 0.0  # rad/s
//! theta2_dot = 0.0
//!
//! [profile]      # required; both thrusters fire together (f1 = f2)
//! kind = "swing-free"   # or "bang-coast-bang"
//! thrust = 1.0   # N per thruster, required; zero and negative are valid
//! start = 0.0    # s, default 0
//! # bang-coast-bang: burn (s) and coast (s), both required
//! # swing-free: periods (whole number ≥ 1, default 1) and exactly one of
//! #   distance (m, target brick displacement) or coast (s)
//!
//! [simulation]   # every field optional
//! t_end = 20.0          # s, default 20
//! integrator = "dopri5" # "dopri5" (default), "radau5" (stiff), "rk4" or "gauss-legendre"
//! rtol = 1e-12          # dopri5 and radau5 only, default 1e-12
//! atol = 1e-14          # dopri5 and radau5 only, default 1e-14
//! # dt = 1e-3           # s, fixed step: required by rk4 and gauss-legendre, refused by dopri5 and radau5
//! output_dt = 0.01      # s, sampling interval of the output, default 0.01
//! max_steps = 10000000  # step budget of each model's run (accepted plus rejected
//!                       # steps), default the runtime's DEFAULT_MAX_STEPS
//!                       # (10000000); exhausting it is an error
//! max_output_rows = 10000000  # the most CSV rows (t_end / output_dt + 1) a run
//!                       # may write, default 10000000 (about 3.5 GB of CSV)
//!
//! [flexible]     # optional: also run the flexible rods (models/src/flexible.rs)
//! modes = 3      # assumed modes per rod, 1 to 6, required
//! material = "aluminium"  # or "steel"; or instead both of:
//! # youngs_modulus = 69e9  # Pa
//! # density = 2700.0       # kg/m³
//! ```
//!
//! With a `[flexible]` table the rod mass is the material's ρ π r² l (from
//! `parameters.r` and `parameters.l`) for every model, rigid and flexible, so
//! `parameters.mr` must not be given.
//!
//! A scenario file may be at most [`MAX_SCENARIO_BYTES`] long.
//!
//! Reading is strict: an unknown key, a value of the wrong type or a missing
//! required field is an error (serde's `deny_unknown_fields`), reported with the
//! file, the dotted path of the field (`profile.thrust`) and toml's line, column
//! and snippet. After parsing, [`Scenario`] checks the values and names the
//! field it rejects:
//!
//! - every number finite; masses, lengths and the radius positive, `g` not
//!   negative ([`BrickRodParams::validate`]);
//! - `burn`, `coast` and `start` not negative; `periods` a whole number ≥ 1;
//!   swing-free with exactly one of `distance` and `coast`; no field that the
//!   chosen `kind` does not use (`burn` in swing-free, `periods` or `distance` in
//!   bang-coast-bang);
//! - `dt` only with a fixed-step integrator (and then required), `rtol` and
//!   `atol` only with dopri5 and radau5; `output_dt` and `dt` at most `t_end`;
//! - the integration settings as the runtime's [`SolverBuilder::build`] checks
//!   them (the one place these rules live): `t_end` positive, `output_dt` and
//!   `dt` positive, `rtol` at least
//!   [`MIN_RTOL`](lagrangian::runtime::integrate::MIN_RTOL), `atol` not negative,
//!   `max_steps` at least 1, at most 10¹² output intervals;
//! - `max_output_rows` at least 1; whether the run's rows fit in it is checked
//!   by the job before it starts (`brick_rod::run`);
//! - `flexible.modes` a whole number from 1 to 6; exactly one of
//!   `flexible.material` (`"aluminium"` or `"steel"`) and the pair
//!   `flexible.youngs_modulus`, `flexible.density`, both finite and positive;
//!   no `parameters.mr` beside a `[flexible]` table.
//!
//! Whether a swing-free `distance` can be reached with the given thrust (it needs
//! a non-negative coast) is checked when the profile is built, not here.

use std::fmt;
use std::path::{Path, PathBuf};

use lagrangian::runtime::integrate::SimError;
use lagrangian::runtime::integrate::{
    DEFAULT_MAX_STEPS, Method, MethodKind, Solver, SolverBuilder,
};
use lagrangian_models::brick_rod::BrickRodParams;
use lagrangian_models::flexible::{FlexibleParams, Material};
use serde::Deserialize;

mod raw;

use raw::parse;

/// Default end time of the simulation (s).
pub const DEFAULT_T_END: f64 = 20.0;
/// Default relative tolerance of dopri5, in a scenario file and in the two
/// default profiles alike (one default: a scenario file used to get 1e-10):
/// DOPRI5's global error over the 20 s runs is then of order 1e-12, far below
/// the 1e-10 the model comparison must resolve. Measured on
/// `examples/scenarios/swing-free-distance.toml`: the energy balance closes to
/// 2.4e-12 J (2.5e-10 J at rtol 1e-10) for 2.5 times the steps (3,363 against
/// 1,331).
pub const DEFAULT_RTOL: f64 = 1e-12;
/// Default absolute tolerance of dopri5: [`DEFAULT_RTOL`] times 1e-2, for
/// states that pass through zero (angles, velocities of order 0.1 to 1).
pub const DEFAULT_ATOL: f64 = 1e-14;
/// Default sampling interval of the output (s).
pub const DEFAULT_OUTPUT_DT: f64 = 0.01;
/// Default of `simulation.max_output_rows`: ten million rows, about 3.5 GB of
/// CSV at [`CSV_BYTES_PER_ROW`](super::CSV_BYTES_PER_ROW); the default
/// profiles write 2,001.
pub const DEFAULT_MAX_OUTPUT_ROWS: u64 = 10_000_000;
/// The largest scenario file read (bytes): far above any real scenario
/// (the shipped ones are under 2 kB), and a bound on what `--scenario
/// /dev/zero` or a wrong file can make the job read.
pub const MAX_SCENARIO_BYTES: u64 = 1 << 20;

/// A number as messages print it: plainly when that is short, otherwise in
/// scientific notation (`1e308`, not 309 digits; `1e-320`, not 320 zeros).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Num(pub f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let x = self.0;
        if x == 0.0 || !x.is_finite() || (1e-3..1e16).contains(&x.abs()) {
            write!(f, "{x}")
        } else {
            write!(f, "{x:e}")
        }
    }
}

/// A checked scenario: parameters, initial state, thrust profile, integration.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// Physical parameters.
    pub parameters: BrickRodParams,
    /// Initial state.
    pub initial: Initial,
    /// Thrust profile, the same for both thrusters.
    pub profile: Profile,
    /// How to integrate and sample.
    pub simulation: Simulation,
    /// The flexible rods to run beside the rigid models, if any.
    pub flexible: Option<Flexible>,
}

/// The `[flexible]` table: the flexible rods' discretization and material.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Flexible {
    /// Assumed modes per rod, 1 to [`MAX_MODES`].
    pub modes: usize,
    /// The preset material, when given by name.
    pub material: Option<Material>,
    /// Young's modulus (Pa).
    pub youngs_modulus: f64,
    /// Density (kg/m³).
    pub density: f64,
}

/// The most assumed modes per rod (`FlexibleBrickRods1` … `6`).
pub const MAX_MODES: usize = 6;

impl Flexible {
    /// The flexible model's parameters with the scenario's brick, rods and
    /// gravity (the rod mass is ρ π r² l; `parameters.mr` is that already).
    pub fn params(&self, p: &BrickRodParams) -> FlexibleParams {
        FlexibleParams::with_material(p, self.youngs_modulus, self.density)
    }

    /// The material as the summary names it.
    pub fn describe(&self) -> String {
        match self.material {
            Some(m) => format!(
                "{} (E = {} Pa, density {} kg/m^3)",
                m.name(),
                Num(self.youngs_modulus),
                Num(self.density)
            ),
            None => format!(
                "E = {} Pa, density {} kg/m^3",
                Num(self.youngs_modulus),
                Num(self.density)
            ),
        }
    }
}

/// The initial state, in SI units (angles in radians from the downward
/// vertical); every field defaults to 0.
#[derive(Debug, Clone, Copy, PartialEq, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Initial {
    /// Brick position (m).
    pub x: f64,
    /// Angle of rod 1 (rad).
    pub theta1: f64,
    /// Angle of rod 2 (rad).
    pub theta2: f64,
    /// Brick velocity (m/s).
    pub x_dot: f64,
    /// Angular velocity of rod 1 (rad/s).
    pub theta1_dot: f64,
    /// Angular velocity of rod 2 (rad/s).
    pub theta2_dot: f64,
}

impl Initial {
    /// The coordinates q = [x, theta1, theta2].
    pub fn q(&self) -> [f64; 3] {
        [self.x, self.theta1, self.theta2]
    }

    /// The velocities q̇ = [x_dot, theta1_dot, theta2_dot].
    pub fn v(&self) -> [f64; 3] {
        [self.x_dot, self.theta1_dot, self.theta2_dot]
    }
}

/// The thrust profile of both thrusters (f1 = f2), times in seconds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Profile {
    /// `+thrust` for `burn` from `start`, zero for `coast`, `-thrust` for `burn`,
    /// then zero.
    BangCoastBang {
        /// Thrust of each thruster (N), any sign.
        thrust: f64,
        /// Duration of each pulse (s).
        burn: f64,
        /// Time between the pulses (s).
        coast: f64,
        /// Start of the first pulse (s).
        start: f64,
    },
    /// Bang-coast-bang with each pulse lasting a whole number of periods of the
    /// symmetric swinging mode (computed from the parameters when the profile is
    /// built).
    SwingFree {
        /// Thrust of each thruster (N), any sign.
        thrust: f64,
        /// Pulse duration, in periods of the symmetric mode (≥ 1).
        periods: u32,
        /// What sets the coast between the pulses.
        coast: SwingFreeCoast,
        /// Start of the first pulse (s).
        start: f64,
    },
}

impl Profile {
    /// Thrust of each thruster (N).
    pub fn thrust(&self) -> f64 {
        match *self {
            Profile::BangCoastBang { thrust, .. } | Profile::SwingFree { thrust, .. } => thrust,
        }
    }

    /// Start of the first pulse (s).
    pub fn start(&self) -> f64 {
        match *self {
            Profile::BangCoastBang { start, .. } | Profile::SwingFree { start, .. } => start,
        }
    }
}

/// How a swing-free profile's coast is given.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SwingFreeCoast {
    /// From a target brick displacement (m):
    /// `coast = distance (mb + 2 mr) / (2 thrust burn) − burn`.
    Distance(f64),
    /// Directly (s).
    Coast(f64),
}

/// Integration and output settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Simulation {
    /// End time (s); the simulation starts at t = 0.
    pub t_end: f64,
    /// The integrator and its settings.
    pub method: Method,
    /// Sampling interval of the output (s).
    pub output_dt: f64,
    /// Step budget of each model's run, accepted plus rejected steps (≥ 1).
    pub max_steps: u64,
    /// The most rows the run's CSV may have (≥ 1).
    pub max_output_rows: u64,
}

impl Default for Simulation {
    /// What a scenario file without a `[simulation]` table runs, and the
    /// default profiles: dopri5 at [`DEFAULT_RTOL`] and [`DEFAULT_ATOL`] for
    /// [`DEFAULT_T_END`], sampled every [`DEFAULT_OUTPUT_DT`], with the
    /// runtime's [`DEFAULT_MAX_STEPS`].
    fn default() -> Self {
        Simulation {
            t_end: DEFAULT_T_END,
            method: Method::dopri5(DEFAULT_RTOL, DEFAULT_ATOL),
            output_dt: DEFAULT_OUTPUT_DT,
            max_steps: DEFAULT_MAX_STEPS,
            max_output_rows: DEFAULT_MAX_OUTPUT_ROWS,
        }
    }
}

impl Simulation {
    /// The solver of these settings, from t = 0 to `t_end`, as the runtime's
    /// [`SolverBuilder::build`] checks them.
    pub fn solver(&self) -> Result<Solver, SimError> {
        self.builder().build()
    }

    /// The number of output samples (the CSV's rows): the times 0, output_dt,
    /// 2 output_dt, … below t_end, and t_end (an estimate within one row of
    /// the runtime's, which merges a last sliver interval into t_end).
    pub fn output_rows(&self) -> u64 {
        let intervals = (self.t_end / self.output_dt).ceil();
        // Saturates at u64::MAX for an infinite ratio.
        (intervals.max(1.0) as u64).saturating_add(1)
    }

    /// The runtime's builder with these settings.
    pub fn builder(&self) -> SolverBuilder {
        Solver::builder()
            .method(self.method)
            .t_span(0.0, self.t_end)
            .output_dt(self.output_dt)
            .max_steps(self.max_steps)
    }
}

/// Why a scenario could not be read.
#[derive(Debug)]
pub struct ScenarioError {
    file: PathBuf,
    kind: ScenarioErrorKind,
}

/// What went wrong, see [`ScenarioError`].
#[derive(Debug)]
pub enum ScenarioErrorKind {
    /// The file could not be read.
    Read(std::io::Error),
    /// The file is longer than [`MAX_SCENARIO_BYTES`].
    TooLarge {
        /// The limit, in bytes.
        limit: u64,
    },
    /// The file is not valid TOML or does not have the scenario's shape
    /// (unknown key, wrong type, missing field).
    Parse {
        /// Dotted path of the field (`parameters.mb`), empty for the whole file.
        field: String,
        /// toml's error, with line, column and snippet.
        error: Box<toml::de::Error>,
    },
    /// A value is out of range or inconsistent with another.
    Invalid {
        /// Dotted path of the field (`simulation.t_end`).
        field: String,
        /// What is wrong with it.
        message: String,
    },
}

impl ScenarioError {
    /// The file the scenario was read from (or the name given to
    /// [`Scenario::from_toml_str`]).
    pub fn file(&self) -> &Path {
        &self.file
    }

    /// The dotted path of the offending field, if the error is about one.
    pub fn field(&self) -> Option<&str> {
        match &self.kind {
            ScenarioErrorKind::Read(_) | ScenarioErrorKind::TooLarge { .. } => None,
            ScenarioErrorKind::Parse { field, .. } | ScenarioErrorKind::Invalid { field, .. } => {
                (!field.is_empty()).then_some(field.as_str())
            }
        }
    }

    /// What went wrong.
    pub fn kind(&self) -> &ScenarioErrorKind {
        &self.kind
    }

    /// An invalid value of `field` in the scenario named `file`.
    pub(crate) fn invalid(
        file: impl Into<PathBuf>,
        field: &str,
        message: impl Into<String>,
    ) -> Self {
        ScenarioError {
            file: file.into(),
            kind: ScenarioErrorKind::Invalid {
                field: field.to_owned(),
                message: message.into(),
            },
        }
    }
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let file = self.file.display();
        match &self.kind {
            ScenarioErrorKind::Read(e) => write!(f, "{file}: cannot read the scenario: {e}"),
            ScenarioErrorKind::TooLarge { limit } => write!(
                f,
                "{file}: is not a scenario: longer than the {limit} bytes a scenario file may have"
            ),
            ScenarioErrorKind::Parse { field, error } if field.is_empty() => {
                write!(f, "{file}: {error}")
            }
            ScenarioErrorKind::Parse { field, error } => write!(f, "{file}: `{field}`: {error}"),
            ScenarioErrorKind::Invalid { field, message } => {
                write!(f, "{file}: `{field}` {message}")
            }
        }
    }
}

impl std::error::Error for ScenarioError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match &self.kind {
            ScenarioErrorKind::Read(e) => Some(e),
            ScenarioErrorKind::Parse { error, .. } => Some(error.as_ref()),
            ScenarioErrorKind::Invalid { .. } | ScenarioErrorKind::TooLarge { .. } => None,
        }
    }
}

impl Scenario {
    /// Reads and checks a scenario file.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self, ScenarioError> {
        let path = path.as_ref();
        Self::from_toml_str(&Self::read_file(path)?, path)
    }

    /// A scenario file's text: at most [`MAX_SCENARIO_BYTES`], UTF-8.
    pub fn read_file(path: impl AsRef<Path>) -> Result<String, ScenarioError> {
        use std::io::Read;
        let path = path.as_ref();
        let error = |kind| ScenarioError {
            file: path.to_path_buf(),
            kind,
        };
        let mut bytes = Vec::new();
        std::fs::File::open(path)
            .and_then(|f| f.take(MAX_SCENARIO_BYTES + 1).read_to_end(&mut bytes))
            .map_err(|e| error(ScenarioErrorKind::Read(e)))?;
        if bytes.len() as u64 > MAX_SCENARIO_BYTES {
            return Err(error(ScenarioErrorKind::TooLarge {
                limit: MAX_SCENARIO_BYTES,
            }));
        }
        String::from_utf8(bytes).map_err(|e| {
            error(ScenarioErrorKind::Read(std::io::Error::new(
                std::io::ErrorKind::InvalidData,
                format!("not UTF-8 text ({e})"),
            )))
        })
    }

    /// Parses and checks a scenario from TOML text; `file` names it in errors.
    pub fn from_toml_str(source: &str, file: impl Into<PathBuf>) -> Result<Self, ScenarioError> {
        let file = file.into();
        let raw = parse(source).map_err(|kind| ScenarioError {
            file: file.clone(),
            kind,
        })?;
        raw.check().map_err(|(field, message)| ScenarioError {
            file,
            kind: ScenarioErrorKind::Invalid { field, message },
        })
    }
}
