//! The brick-rod job: simulate thrust profiles, check the generated model
//! against two independent ones, write CSV and plots, and summarize.
//!
//! [`run`] is the whole job; `main.rs` only parses the command line and prints.
//! Tests include this file with `#[path = "../examples/brick_rod/app.rs"]`.
//!
//! # What one run does, per profile
//!
//! 1. Builds the thrust profile (for swing-free, from the modal analysis of
//!    the generated model at rest) before any file is created, so a bad
//!    scenario or an infeasible profile leaves nothing behind.
//! 2. Integrates the `#[lagrangian]`-generated [`BrickRods`], streaming rows to
//!    `{name}.csv` through the runtime's [`CsvWriter`], and accumulating the
//!    summary's figures row by row.
//! 3. Integrates the [`HandWritten`] and [`NewtonEuler`] models alongside, on
//!    their own threads with the same solver (same method, tolerances and
//!    output times), and takes the largest differences to the generated model
//!    at each output time as the samples arrive.
//!
//! Memory does not grow with the length of the run: no step keeps every
//! sample. The plots keep at most [`MAX_PLOT_ROWS`] rows (every k-th sample of
//! a longer run, the model-error curves the largest difference of each k),
//! the CSV has every row.
//! 4. Draws `{name}-states`, `{name}-model-error` and `{name}-energy` (PNG and
//!    SVG), and with both default profiles a `comparison` figure.
//!
//! Every file is first written into a staging directory inside the output
//! directory and moved into place only once all profiles have succeeded; on
//! any error the staging directory is removed (and so is the output directory
//! when this run created it), so no half-written or partial set of files is
//! left.
//!
//! # Definitions used in the summary
//!
//! - *maneuver end*: the end of the second burn, `start + 2 burn + coast`.
//! - *residual swing*: max over the output samples with t ≥ maneuver end of
//!   max(|θ1|, |θ2|), in rad. Sampled every `output_dt`, so it may miss the true
//!   peak by a factor cos(ω·output_dt/2) (≥ 0.9998 at 0.01 s).
//! - *swing energy*: the energy left in the swing at t_end,
//!   E − V(rest) − p_x² / (2 (mb + 2 mr)): the total energy less the kinetic
//!   energy of the centre-of-mass motion (König). It is a constant of the
//!   motion once the thrusters are off, and does not depend on sampling.
//! - *drift velocity*: the time average of ẋ over t ≥ maneuver end (trapezoid
//!   rule over the samples); beside it, the centre-of-mass velocity
//!   p_x / (mb + 2 mr), which is exactly constant after the maneuver.
//! - *momentum drift*: the largest change of p_x = ∂L/∂ẋ within a phase without
//!   thrust (the coast, and after the maneuver), relative to max |p_x| over the
//!   run.
//! - *model error*: max over the output samples of |Δθ| = max(|Δθ1|, |Δθ2|) and
//!   |Δx| between the generated model and each reference model.

#[path = "scenario.rs"]
pub mod scenario;

use std::fmt;
use std::path::{Path, PathBuf};

use lagrangian::models::brick_rod::{BrickRodParams, BrickRods, HandWritten, NewtonEuler};
use lagrangian::nalgebra::{Vector2, Vector3};
use lagrangian::runtime::error::{RunError, SinkError};
use lagrangian::runtime::modal::{self, ModeKind};
use lagrangian::runtime::plot::{Figure, Panel, PlotError, Series};
use lagrangian::runtime::trajectory::Trajectory;
use lagrangian::runtime::{
    BangCoastBang, CsvError, CsvWriter, ProfileError, Row, RowBuilder, Sample, SimError, Solver,
    Stats, SwingFree,
};
use scenario::{Initial, Integrator, Profile, Scenario, ScenarioError, Simulation, SwingFreeCoast};

/// Thrust of each thruster in both default profiles (N).
///
/// Small enough that the rods stay near the linear regime (peak ≈ 0.07 rad):
/// the swing a swing-free pulse leaves comes from the amplitude dependence of
/// the period and grows as thrust³ (≈ 2.6e-4 rad per pulse at 0.25 N,
/// 2.1e-3 at 0.5 N, 1.7e-2 at 1 N), while a bang-coast-bang's grows as the
/// thrust, so at 0.25 N swing-free is better by more than 100× whatever the
/// coast, and at 1 N only by 10× to 60× depending on it.
pub const DEFAULT_THRUST: f64 = 0.25;
/// Rigid-body brick displacement both default profiles aim at (m).
pub const DEFAULT_DISTANCE: f64 = 2.0;
/// Burn of the default bang-coast-bang (s): 0.70 symmetric periods, so each
/// pulse leaves the rods swinging.
pub const DEFAULT_BANG_BURN: f64 = 1.0;
/// Time at rest before the first burn in both default profiles (s).
pub const DEFAULT_START: f64 = 0.5;
/// End time of the default runs (s).
pub const DEFAULT_T_END: f64 = 20.0;
/// Relative tolerance of DOPRI5 in the default runs: its global error over
/// 20 s is then of order 1e-12, far below the 1e-10 the model comparison
/// must resolve.
pub const DEFAULT_RTOL: f64 = 1e-12;
/// Absolute tolerance of DOPRI5 in the default runs.
pub const DEFAULT_ATOL: f64 = 1e-14;
/// Sampling interval of the default runs' output (s).
pub const DEFAULT_OUTPUT_DT: f64 = 0.01;
/// Names of the CSV columns, in order.
pub const CSV_COLUMNS: [&str; 15] = [
    "t",
    "x",
    "theta1",
    "theta2",
    "x_dot",
    "theta1_dot",
    "theta2_dot",
    "f1",
    "f2",
    "kinetic",
    "potential",
    "energy",
    "input_power",
    "energy_balance",
    "momentum_x",
];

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
    let simulation = Simulation {
        t_end: DEFAULT_T_END,
        integrator: Integrator::Dopri5 {
            rtol: DEFAULT_RTOL,
            atol: DEFAULT_ATOL,
        },
        output_dt: DEFAULT_OUTPUT_DT,
        max_steps: scenario::DEFAULT_MAX_STEPS,
    };
    let scenario = |profile| Scenario {
        parameters,
        initial: Initial::default(),
        profile,
        simulation,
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

/// The solver a scenario asks for, from t = 0 to `t_end`.
pub fn solver(simulation: &Simulation) -> Result<Solver, SimError> {
    let builder = Solver::builder();
    let builder = match simulation.integrator {
        Integrator::Dopri5 { rtol, atol } => builder.dopri5(rtol, atol),
        Integrator::Rk4 { dt } => builder.rk4(dt),
        Integrator::GaussLegendre { dt } => builder.gauss_legendre(dt),
    };
    builder
        .t_span(0.0, simulation.t_end)
        .output_dt(simulation.output_dt)
        .max_steps(simulation.max_steps)
        .build()
}

/// The most rows kept per run for the plots. A run with more output samples
/// keeps every k-th one (and the last), k = ⌈samples / MAX_PLOT_ROWS⌉, and its
/// model-error curves keep the largest difference of each k samples, so that
/// memory does not grow with the run: the CSV still has every row and the
/// summary is computed from every row as they stream past.
pub const MAX_PLOT_ROWS: u64 = 20_000;

/// Capacity of the channels that carry the reference models' samples to the
/// generated model's run (samples buffered ahead at most).
const REFERENCE_BUFFER: usize = 1024;

/// The largest differences between two models' runs.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ModelError {
    /// max |Δθ1|, |Δθ2| over the output samples (rad).
    pub theta: f64,
    /// max |Δx| over the output samples (m).
    pub x: f64,
}

impl ModelError {
    /// The differences of one sample of `reference` to one of `generated`.
    pub fn between(generated: &Sample<3>, reference: &Sample<3>) -> Self {
        let (g, r) = (&generated.q, &reference.q);
        ModelError {
            theta: (g[1] - r[1]).abs().max((g[2] - r[2]).abs()),
            x: (g[0] - r[0]).abs(),
        }
    }

    /// The larger of both, component by component.
    pub fn max(self, other: Self) -> Self {
        ModelError {
            theta: self.theta.max(other.theta),
            x: self.x.max(other.x),
        }
    }
}

/// The differences of a reference model to the generated one at the kept
/// rows of [`Runs::generated`]: at each, the largest since the previous kept
/// row (every sample, unless the run has more than [`MAX_PLOT_ROWS`]).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Differences {
    /// max(|Δθ1|, |Δθ2|) at each kept row (rad).
    pub theta: Vec<f64>,
    /// |Δx| at each kept row (m).
    pub x: Vec<f64>,
    /// The largest over every sample of the run.
    pub max: ModelError,
}

impl Differences {
    /// The largest differences over the whole run.
    pub fn max(&self) -> ModelError {
        self.max
    }

    fn push(&mut self, e: ModelError) {
        self.theta.push(e.theta);
        self.x.push(e.x);
    }
}

/// The summary's figures of the generated model's run, accumulated row by row
/// (see the module documentation for their definitions).
#[derive(Debug, Clone, Copy, PartialEq)]
struct RowStats {
    maneuver_end: f64,
    /// (coast begin, brake) and (end, ∞): the phases without thrust.
    quiet: [(f64, f64); 2],
    first: Option<Row<3, 2>>,
    last: Option<Row<3, 2>>,
    /// Samples at t ≥ maneuver end, their largest angle, the trapezoid
    /// integral of ẋ over them, and the first one's time.
    after: u64,
    after_swing: f64,
    after_x_dot_integral: f64,
    after_t0: f64,
    peak_angle: (f64, f64),
    max_energy_change: f64,
    max_energy_balance: f64,
    momentum_scale: f64,
    /// Per quiet phase: samples, the first p_x, the largest change from it.
    quiet_momentum: [(u64, f64, f64); 2],
}

impl RowStats {
    fn new(input: &BangCoastBang<2>) -> Self {
        let [_, coast_begin, brake, end] = input.phase_times();
        RowStats {
            maneuver_end: input.end(),
            quiet: [(coast_begin, brake), (end, f64::INFINITY)],
            first: None,
            last: None,
            after: 0,
            after_swing: 0.0,
            after_x_dot_integral: 0.0,
            after_t0: 0.0,
            peak_angle: (0.0, 0.0),
            max_energy_change: 0.0,
            max_energy_balance: 0.0,
            momentum_scale: 0.0,
            quiet_momentum: [(0, 0.0, 0.0); 2],
        }
    }

    fn angle(r: &Row<3, 2>) -> f64 {
        r.q[1].abs().max(r.q[2].abs())
    }

    fn push(&mut self, r: &Row<3, 2>) {
        let e0 = self.first.get_or_insert(*r).energy;
        if r.t >= self.maneuver_end {
            match (self.after, &self.last) {
                (0, _) => self.after_t0 = r.t,
                (_, Some(prev)) => {
                    self.after_x_dot_integral += 0.5 * (prev.v[0] + r.v[0]) * (r.t - prev.t);
                }
                (_, None) => {}
            }
            self.after += 1;
            self.after_swing = self.after_swing.max(Self::angle(r));
        }
        let angle = Self::angle(r);
        if angle > self.peak_angle.0 {
            self.peak_angle = (angle, r.t);
        }
        self.max_energy_change = self.max_energy_change.max((r.energy - e0).abs());
        self.max_energy_balance = self.max_energy_balance.max(r.energy_balance.abs());
        self.momentum_scale = self.momentum_scale.max(r.momenta[0].abs());
        for (&(from, to), (n, p0, change)) in self.quiet.iter().zip(&mut self.quiet_momentum) {
            if r.t >= from && r.t <= to {
                if *n == 0 {
                    *p0 = r.momenta[0];
                }
                *n += 1;
                *change = change.max((r.momenta[0] - *p0).abs());
            }
        }
        self.last = Some(*r);
    }
}

/// The three models integrated the same way.
#[derive(Debug, Clone)]
pub struct Runs {
    /// The generated model's trajectory at the kept rows (every output sample
    /// unless the run has more than [`MAX_PLOT_ROWS`]), for the plots.
    pub generated: Trajectory<3, 2>,
    /// The generated model against the hand-written one.
    pub hand_written: Differences,
    /// The generated model against the Newton–Euler one.
    pub newton_euler: Differences,
    /// Output samples of the run (the CSV's rows).
    pub samples: u64,
    /// Solver statistics: generated, hand-written, Newton–Euler.
    pub stats: [Stats; 3],
    row_stats: RowStats,
}

/// What the generated model's sink reports when a reference model's run
/// stopped early: that run's own error is then the one to report.
#[derive(Debug)]
struct ReferenceStopped;

impl fmt::Display for ReferenceStopped {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a reference model's run stopped early")
    }
}

impl std::error::Error for ReferenceStopped {}

/// Integrates the generated, hand-written and Newton–Euler models with the
/// same solver and input, the references on their own threads, each sample
/// handed over a bounded channel and compared as it arrives: memory does not
/// grow with the length of the run. When `csv` is given, the generated
/// model's rows are streamed to it (the file is renamed into place on
/// success). `name` (the job's label) only names it in errors.
pub fn simulate(
    name: &str,
    scenario: &Scenario,
    input: &BangCoastBang<2>,
    csv: Option<&Path>,
) -> Result<Runs, AppError> {
    let sim_error = |model: &'static str, e: RunError| AppError::Simulation {
        scenario: name.to_owned(),
        model,
        source: e.error,
        stats: Some(Box::new(e.stats)),
    };
    let simulation = &scenario.simulation;
    let solver = solver(simulation).map_err(|source| AppError::Simulation {
        scenario: name.to_owned(),
        model: "generated",
        source,
        stats: None,
    })?;
    let p = scenario.parameters;
    let q0 = Vector3::from(scenario.initial.q());
    let v0 = Vector3::from(scenario.initial.v());
    let expected_samples = (simulation.t_end / simulation.output_dt).ceil() as u64 + 1;
    let stride = expected_samples.div_ceil(MAX_PLOT_ROWS).max(1);

    let generated = BrickRods::from(p);
    let mut rows = RowBuilder::new(&generated, input);
    let mut writer = match csv {
        Some(path) => Some(CsvWriter::<3, 2>::for_system::<BrickRods>(path, &["x"])?),
        None => None,
    };
    let mut trajectory = Trajectory::new();
    let mut row_stats = RowStats::new(input);
    let mut hand_written = Differences::default();
    let mut newton_euler = Differences::default();
    let mut window = [ModelError::default(); 2];
    let mut pending: Option<Row<3, 2>> = None;
    let mut samples = 0u64;

    let (gen_result, hw_result, ne_result) = std::thread::scope(|scope| {
        let reference = |system: &'static str| {
            let (tx, rx) = std::sync::mpsc::sync_channel::<Sample<3>>(REFERENCE_BUFFER);
            let solver = &solver;
            let handle = scope.spawn(move || {
                let send =
                    |s: &Sample<3>| tx.send(*s).map_err(|_| "the generated model's run ended");
                if system == "hand-written" {
                    solver.solve_with_stats(&HandWritten(p), input, q0, v0, send)
                } else {
                    solver.solve_with_stats(&NewtonEuler(p), input, q0, v0, send)
                }
            });
            (rx, handle)
        };
        let (hw_rx, hw_handle) = reference("hand-written");
        let (ne_rx, ne_handle) = reference("Newton-Euler");
        let gen_result = solver.solve_with_stats(&generated, input, q0, v0, |s: &Sample<3>| {
            let (Ok(hw), Ok(ne)) = (hw_rx.recv(), ne_rx.recv()) else {
                return Err(SinkError::from(ReferenceStopped));
            };
            debug_assert!(hw.t == s.t && ne.t == s.t, "same solver, same output times");
            window[0] = window[0].max(ModelError::between(s, &hw));
            window[1] = window[1].max(ModelError::between(s, &ne));
            let row = rows.row(s);
            row_stats.push(&row);
            if let Some(w) = writer.as_mut() {
                w.write_row(&row)?;
            }
            if samples.is_multiple_of(stride) {
                trajectory.push(row);
                hand_written.push(window[0]);
                newton_euler.push(window[1]);
                window = [ModelError::default(); 2];
                pending = None;
            } else {
                pending = Some(row);
            }
            samples += 1;
            Ok(())
        });
        // Unblocks a reference still sending when the generated run failed.
        drop((hw_rx, ne_rx));
        let join = |h: std::thread::ScopedJoinHandle<'_, Result<Stats, RunError>>| {
            h.join().expect("a reference model's run does not panic")
        };
        (gen_result, join(hw_handle), join(ne_handle))
    });
    let stopped_by_reference = |e: &RunError| match &e.error {
        SimError::Sink { source, .. } => source.is::<ReferenceStopped>(),
        _ => false,
    };
    let own_failure = |e: &RunError| !matches!(e.error, SimError::Sink { .. });
    let gen_stats = match gen_result {
        Err(e) if stopped_by_reference(&e) => {
            return Err(match (hw_result, ne_result) {
                (Err(hw), _) if own_failure(&hw) => sim_error("hand-written", hw),
                (_, Err(ne)) if own_failure(&ne) => sim_error("Newton-Euler", ne),
                _ => sim_error("generated", e),
            });
        }
        Err(e) => return Err(sim_error("generated", e)),
        Ok(stats) => stats,
    };
    let hw_stats = hw_result.map_err(|e| sim_error("hand-written", e))?;
    let ne_stats = ne_result.map_err(|e| sim_error("Newton-Euler", e))?;
    if let Some(row) = pending {
        trajectory.push(row);
        hand_written.push(window[0]);
        newton_euler.push(window[1]);
    }
    if let Some(w) = writer {
        w.finish()?;
    }
    let max = |v: &[f64]| v.iter().fold(0.0_f64, |m, &x| m.max(x));
    for d in [&mut hand_written, &mut newton_euler] {
        d.max = ModelError {
            theta: max(&d.theta),
            x: max(&d.x),
        };
    }
    Ok(Runs {
        generated: trajectory,
        hand_written,
        newton_euler,
        samples,
        stats: [gen_stats, hw_stats, ne_stats],
        row_stats,
    })
}

/// The figures of one profile, in the order they are summarized.
#[derive(Debug, Clone, PartialEq)]
pub struct ProfileSummary {
    /// The job's name.
    pub name: String,
    /// `bang-coast-bang` or `swing-free`.
    pub kind: &'static str,
    /// Thrust of each thruster (N).
    pub thrust: f64,
    /// Duration of each burn (s).
    pub burn: f64,
    /// Coast between the burns (s).
    pub coast: f64,
    /// Start of the first burn (s).
    pub start: f64,
    /// End of the second burn (s).
    pub maneuver_end: f64,
    /// For swing-free, the period the burn is built on (s).
    pub period: Option<f64>,
    /// The integrator, as text.
    pub integrator: String,
    /// End time (s).
    pub t_end: f64,
    /// Brick position at t_end (m).
    pub final_x: f64,
    /// Residual swing: max |θ1|, |θ2| over the samples after the maneuver (rad);
    /// `None` when the maneuver ends at or after t_end.
    pub residual_swing: Option<f64>,
    /// Energy left in the swing at t_end, E − V(rest) − p_x²/(2 m_total) (J),
    /// when the maneuver has ended.
    pub swing_energy: Option<f64>,
    /// Mean ẋ over the time after the maneuver (m/s).
    pub drift_velocity: Option<f64>,
    /// Centre-of-mass velocity p_x / (mb + 2 mr) at t_end (m/s).
    pub com_velocity: f64,
    /// Largest |θ1|, |θ2| over the run (rad).
    pub peak_angle: f64,
    /// Time of the peak angle (s).
    pub peak_angle_t: f64,
    /// Largest |E(t) − E(0) − W(t)| over the samples (J).
    pub max_energy_balance: f64,
    /// Largest |E(t) − E(0)| over the samples (J): the scale of the balance.
    pub max_energy_change: f64,
    /// Largest change of p_x within a phase without thrust, relative to
    /// max |p_x|; `None` when there is no such phase or p_x stays 0.
    pub momentum_drift: Option<f64>,
    /// Generated against hand-written.
    pub hand_written: ModelError,
    /// Generated against Newton–Euler.
    pub newton_euler: ModelError,
    /// Solver statistics: generated, hand-written, Newton–Euler.
    pub stats: [Stats; 3],
}

impl ProfileSummary {
    /// The summary of one profile's runs, from the figures accumulated over
    /// every output sample.
    pub fn new(job: &Job, profile: &BuiltProfile, runs: &Runs) -> Self {
        let p = job.scenario.parameters;
        let input = &profile.input;
        let s = &runs.row_stats;
        let t_end = job.scenario.simulation.t_end;
        let maneuver_end = input.end();
        let total_mass = p.mb + 2.0 * p.mr;
        let last = s
            .last
            .expect("a run has at least its first and last sample");

        let ended = maneuver_end < t_end && s.after >= 2;
        let residual_swing = ended.then_some(s.after_swing);
        let v_rest = BrickRods::from(p).potential_energy(0.0, &Vector3::zeros());
        let swing_energy =
            ended.then(|| last.energy - v_rest - last.momenta[0].powi(2) / (2.0 * total_mass));
        let drift_velocity = ended.then(|| s.after_x_dot_integral / (last.t - s.after_t0));
        let mut drift: Option<f64> = None;
        for (&(from, to), &(n, _, change)) in s.quiet.iter().zip(&s.quiet_momentum) {
            if to > from && n >= 2 && s.momentum_scale > 0.0 {
                drift = Some(drift.unwrap_or(0.0).max(change / s.momentum_scale));
            }
        }

        ProfileSummary {
            name: job.name.clone(),
            kind: profile.kind,
            thrust: input.thrust(),
            burn: input.burn(),
            coast: input.coast(),
            start: input.start(),
            maneuver_end,
            period: profile.period,
            integrator: describe_integrator(&job.scenario.simulation),
            t_end,
            final_x: last.q[0],
            residual_swing,
            swing_energy,
            drift_velocity,
            com_velocity: last.momenta[0] / total_mass,
            peak_angle: s.peak_angle.0,
            peak_angle_t: s.peak_angle.1,
            max_energy_balance: s.max_energy_balance,
            max_energy_change: s.max_energy_change,
            momentum_drift: drift,
            hand_written: runs.hand_written.max(),
            newton_euler: runs.newton_euler.max(),
            stats: runs.stats,
        }
    }
}

fn describe_integrator(s: &Simulation) -> String {
    match s.integrator {
        Integrator::Dopri5 { rtol, atol } => format!("DOPRI5 {rtol:e}/{atol:e}"),
        Integrator::Rk4 { dt } => format!("RK4 dt {dt} s"),
        Integrator::GaussLegendre { dt } => format!("Gauss-Legendre dt {dt} s"),
    }
}

/// The swinging modes of the generated model at rest.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Periods {
    /// Period of the symmetric mode θ1 = θ2, coupled to the brick (s).
    pub symmetric: f64,
    /// Period of the antisymmetric mode θ1 = −θ2, brick still (s).
    pub antisymmetric: f64,
}

/// The periods of the two swinging modes from the runtime's modal analysis of
/// the generated model linearized at rest; `None` if the analysis does not
/// find two oscillatory modes (for instance with g = 0).
pub fn periods(p: &BrickRodParams) -> Option<Periods> {
    let lin = modal::linearize(
        &BrickRods::from(*p),
        0.0,
        &Vector3::zeros(),
        &Vector2::zeros(),
    );
    let modes = lin.modes().ok()?;
    let mut symmetric = None;
    let mut antisymmetric = None;
    for m in modes
        .modes
        .iter()
        .filter(|m| m.kind == ModeKind::Oscillatory)
    {
        // Shape (x, θ1, θ2): symmetric has θ1 = θ2, antisymmetric θ1 = −θ2.
        let (a, b) = (m.shape[1], m.shape[2]);
        if (a - b).abs() < 1e-6 * (a.abs() + b.abs()) {
            symmetric = m.period();
        } else if (a + b).abs() < 1e-6 * (a.abs() + b.abs()) {
            antisymmetric = m.period();
        }
    }
    Some(Periods {
        symmetric: symmetric?,
        antisymmetric: antisymmetric?,
    })
}

/// What a run did.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    /// One per profile, in the order run.
    pub profiles: Vec<ProfileSummary>,
    /// Periods of the default parameters' modes, when they exist.
    pub periods: Option<Periods>,
    /// The files written, in the output directory.
    pub files: Vec<PathBuf>,
}

impl Summary {
    /// Residual swing of the first profile divided by that of the second (the
    /// default run: bang-coast-bang over swing-free).
    pub fn swing_ratio(&self) -> Option<f64> {
        match self.profiles.as_slice() {
            [a, b] => Some(a.residual_swing? / b.residual_swing?),
            _ => None,
        }
    }
}

impl fmt::Display for Summary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let width = 46;
        let col = 22;
        let line = |f: &mut fmt::Formatter<'_>, label: &str, cells: Vec<String>| {
            write!(f, "{label:<width$}")?;
            for c in cells {
                write!(f, "{c:>col$}")?;
            }
            writeln!(f)
        };
        let each = |g: &dyn Fn(&ProfileSummary) -> String| -> Vec<String> {
            self.profiles.iter().map(g).collect()
        };
        let opt = |x: Option<f64>, fmt: &dyn Fn(f64) -> String| x.map_or("-".into(), fmt);
        let e = |x: f64| format!("{x:.3e}");
        let d = |x: f64| format!("{x:.6}");

        writeln!(
            f,
            "Brick-rod job: generated model vs hand-written vs Newton-Euler"
        )?;
        if let Some(p) = &self.periods {
            writeln!(
                f,
                "modes at rest (generated model): symmetric period {:.6} s, antisymmetric {:.6} s",
                p.symmetric, p.antisymmetric
            )?;
        }
        writeln!(f)?;
        line(f, "", each(&|s| s.name.clone()))?;
        line(f, "profile", each(&|s| s.kind.to_string()))?;
        line(
            f,
            "  thrust per thruster [N]",
            each(&|s| format!("{}", s.thrust)),
        )?;
        line(f, "  burn [s]", each(&|s| d(s.burn)))?;
        line(
            f,
            "  burn / symmetric period",
            each(&|s| {
                opt(self.periods.map(|p| s.burn / p.symmetric), &|x| {
                    format!("{x:.4}")
                })
            }),
        )?;
        line(f, "  coast [s]", each(&|s| d(s.coast)))?;
        line(f, "  start [s]", each(&|s| d(s.start)))?;
        line(f, "  maneuver end [s]", each(&|s| d(s.maneuver_end)))?;
        line(
            f,
            "  integrator (DOPRI5 rtol/atol)",
            each(&|s| s.integrator.clone()),
        )?;
        line(f, "  t_end [s]", each(&|s| format!("{}", s.t_end)))?;
        line(
            f,
            "final displacement x(t_end) [m]",
            each(&|s| d(s.final_x)),
        )?;
        line(
            f,
            "residual swing max|theta| after end [rad]",
            each(&|s| opt(s.residual_swing, &e)),
        )?;
        line(
            f,
            "residual swing energy at t_end [J]",
            each(&|s| opt(s.swing_energy, &e)),
        )?;
        line(
            f,
            "drift velocity mean x_dot after end [m/s]",
            each(&|s| opt(s.drift_velocity, &e)),
        )?;
        line(
            f,
            "centre-of-mass velocity at t_end [m/s]",
            each(&|s| e(s.com_velocity)),
        )?;
        line(
            f,
            "peak angle max|theta| [rad]",
            each(&|s| format!("{:.5} @ {:.2} s", s.peak_angle, s.peak_angle_t)),
        )?;
        line(
            f,
            "worst |E - E(0) - W| [J]",
            each(&|s| e(s.max_energy_balance)),
        )?;
        line(
            f,
            "  against max |E - E(0)| [J]",
            each(&|s| e(s.max_energy_change)),
        )?;
        line(
            f,
            "momentum_x drift without thrust (relative)",
            each(&|s| opt(s.momentum_drift, &e)),
        )?;
        line(
            f,
            "max |dtheta| generated - hand-written [rad]",
            each(&|s| e(s.hand_written.theta)),
        )?;
        line(
            f,
            "max |dx| generated - hand-written [m]",
            each(&|s| e(s.hand_written.x)),
        )?;
        line(
            f,
            "max |dtheta| generated - Newton-Euler [rad]",
            each(&|s| e(s.newton_euler.theta)),
        )?;
        line(
            f,
            "max |dx| generated - Newton-Euler [m]",
            each(&|s| e(s.newton_euler.x)),
        )?;
        for (i, model) in ["generated", "hand-written", "Newton-Euler"]
            .iter()
            .enumerate()
        {
            line(
                f,
                &format!("steps / rejected / evaluations, {model}"),
                each(&|s| {
                    let st = s.stats[i];
                    format!(
                        "{} / {} / {}",
                        st.steps, st.rejected_steps, st.rhs_evaluations
                    )
                }),
            )?;
        }
        if let Some(ratio) = self.swing_ratio() {
            writeln!(
                f,
                "\nresidual swing {} / {}: {ratio:.1}x",
                self.profiles[0].name, self.profiles[1].name
            )?;
        }
        writeln!(f, "\nfiles:")?;
        for file in &self.files {
            writeln!(f, "  {}", file.display())?;
        }
        Ok(())
    }
}

/// Why the job failed.
#[derive(Debug)]
pub enum AppError {
    /// The scenario file could not be read, parsed or checked.
    Scenario(ScenarioError),
    /// The thrust profile could not be built (for instance a swing-free
    /// distance too short for the thrust).
    Profile {
        /// The job's label (the scenario file).
        scenario: String,
        /// The scenario field at fault (`profile.distance`).
        field: String,
        /// What the profile builder reported.
        source: ProfileError,
    },
    /// A model's integration failed.
    Simulation {
        /// The job's label (the scenario file).
        scenario: String,
        /// Which model.
        model: &'static str,
        /// The solver's error, with the time it happened.
        source: SimError,
        /// How far the run got, when it failed during the run (`None` when
        /// the solver's options were refused); boxed to keep the error small.
        stats: Option<Box<Stats>>,
    },
    /// A CSV file could not be written.
    Csv(CsvError),
    /// A plot could not be drawn or written.
    Plot(PlotError),
    /// A directory operation failed.
    Io {
        /// What was being done.
        action: &'static str,
        /// On which path.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
}

impl AppError {
    /// The dotted scenario field the error is about, if any.
    pub fn field(&self) -> Option<&str> {
        match self {
            AppError::Scenario(e) => e.field(),
            AppError::Profile { field, .. } => Some(field),
            _ => None,
        }
    }

    /// The simulation time the error happened at, if it happened during a run.
    pub fn time(&self) -> Option<f64> {
        match self {
            AppError::Simulation { source, .. } => source.time(),
            _ => None,
        }
    }
}

impl fmt::Display for AppError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            AppError::Scenario(e) => write!(f, "bad scenario: {e}"),
            AppError::Profile {
                scenario,
                field,
                source,
            } => write!(
                f,
                "{scenario}: `{field}`: cannot build the thrust profile: {source}"
            ),
            AppError::Simulation {
                scenario,
                model,
                source,
                stats,
            } => {
                write!(
                    f,
                    "{scenario}: the {model} model's integration failed: {source}"
                )?;
                match stats {
                    Some(s) => write!(
                        f,
                        " after {} steps ({} rejected, {} right-hand-side evaluations)",
                        s.steps, s.rejected_steps, s.rhs_evaluations
                    ),
                    None => Ok(()),
                }
            }
            AppError::Csv(e) => write!(f, "CSV output failed: {e}"),
            AppError::Plot(e) => write!(f, "plot failed: {e}"),
            AppError::Io {
                action,
                path,
                source,
            } => write!(f, "cannot {action} {}: {source}", path.display()),
        }
    }
}

impl std::error::Error for AppError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            AppError::Scenario(e) => Some(e),
            AppError::Profile { source, .. } => Some(source),
            AppError::Simulation { source, .. } => Some(source),
            AppError::Csv(e) => Some(e),
            AppError::Plot(e) => Some(e),
            AppError::Io { source, .. } => Some(source),
        }
    }
}

impl From<ScenarioError> for AppError {
    fn from(e: ScenarioError) -> Self {
        AppError::Scenario(e)
    }
}

impl From<CsvError> for AppError {
    fn from(e: CsvError) -> Self {
        AppError::Csv(e)
    }
}

impl From<PlotError> for AppError {
    fn from(e: PlotError) -> Self {
        AppError::Plot(e)
    }
}

/// Files written into a staging directory inside the output directory, moved
/// into place by [`Staging::commit`]; dropped uncommitted, it removes the
/// staging directory (and the output directory if it created it and it is
/// empty).
struct Staging {
    out: PathBuf,
    dir: PathBuf,
    created_out: bool,
    names: Vec<String>,
    committed: bool,
}

impl Staging {
    fn new(out: &Path) -> Result<Self, AppError> {
        let io = |action, path: &Path| {
            let path = path.to_path_buf();
            move |source| AppError::Io {
                action,
                path,
                source,
            }
        };
        let created_out = !out.exists();
        std::fs::create_dir_all(out).map_err(io("create the output directory", out))?;
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.subsec_nanos());
        let dir = out.join(format!(".brick_rod-staging-{}-{nanos}", std::process::id()));
        let staging = Staging {
            out: out.to_path_buf(),
            dir: dir.clone(),
            created_out,
            names: Vec::new(),
            committed: false,
        };
        std::fs::create_dir(&dir).map_err(io("create the staging directory", &dir))?;
        Ok(staging)
    }

    /// The staging path of the output file `name`.
    fn file(&mut self, name: String) -> PathBuf {
        let path = self.dir.join(&name);
        self.names.push(name);
        path
    }

    /// Moves every staged file into the output directory.
    fn commit(mut self) -> Result<Vec<PathBuf>, AppError> {
        let mut files = Vec::new();
        for name in &self.names {
            let (from, to) = (self.dir.join(name), self.out.join(name));
            std::fs::rename(&from, &to).map_err(|source| AppError::Io {
                action: "move into place",
                path: to.clone(),
                source,
            })?;
            files.push(to);
        }
        std::fs::remove_dir(&self.dir).map_err(|source| AppError::Io {
            action: "remove the staging directory",
            path: self.dir.clone(),
            source,
        })?;
        self.committed = true;
        Ok(files)
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.dir);
            if self.created_out {
                // Only succeeds when empty: never removes anything else.
                let _ = std::fs::remove_dir(&self.out);
            }
        }
    }
}

/// Runs the job: the scenario of `options.scenario`, or both default profiles.
pub fn run(options: &Options) -> Result<Summary, AppError> {
    let jobs = match &options.scenario {
        Some(path) => {
            let scenario = Scenario::from_file(path)?;
            let name = path
                .file_stem()
                .map_or("scenario".into(), |s| s.to_string_lossy().into_owned());
            vec![Job {
                name,
                label: path.display().to_string(),
                scenario,
            }]
        }
        None => default_jobs(),
    };
    // Everything that can be refused is refused before any file exists.
    let profiles = jobs
        .iter()
        .map(|job| build_profile(&job.label, &job.scenario))
        .collect::<Result<Vec<_>, _>>()?;
    for job in &jobs {
        solver(&job.scenario.simulation).map_err(|source| AppError::Simulation {
            scenario: job.label.clone(),
            model: "generated",
            source,
            stats: None,
        })?;
    }

    let mut staging = Staging::new(&options.out)?;
    let mut summaries = Vec::new();
    let mut all_runs = Vec::new();
    for (job, profile) in jobs.iter().zip(&profiles) {
        let csv = staging.file(format!("{}.csv", job.name));
        let runs = simulate(&job.label, &job.scenario, &profile.input, Some(&csv))?;
        for (stem, figure) in figures(job, &runs) {
            let png = staging.file(format!("{stem}.png"));
            let svg = staging.file(format!("{stem}.svg"));
            figure.save(png, svg)?;
        }
        summaries.push(ProfileSummary::new(job, profile, &runs));
        all_runs.push(runs);
    }
    if options.scenario.is_none() && all_runs.len() == 2 {
        let png = staging.file("comparison.png".into());
        let svg = staging.file("comparison.svg".into());
        comparison_figure(&jobs, &all_runs).save(png, svg)?;
    }
    let files = staging.commit()?;
    Ok(Summary {
        periods: periods(&jobs[0].scenario.parameters),
        profiles: summaries,
        files,
    })
}

/// `columns` scaled by one power of ten that keeps tick labels short, and
/// the factor to put in the axis label (`"×1e-13 "`, or `""` if unscaled).
fn scaled<const K: usize>(columns: [&[f64]; K]) -> ([Vec<f64>; K], String) {
    let max = columns
        .iter()
        .flat_map(|c| c.iter())
        .filter(|x| x.is_finite())
        .fold(0.0_f64, |m, x| m.max(x.abs()));
    let (scale, unit) = if max == 0.0 || (1e-2..1e4).contains(&max) {
        (1.0, String::new())
    } else {
        let k = max.log10().floor() as i32;
        (10f64.powi(-k), format!("×1e{k} "))
    };
    (columns.map(|c| c.iter().map(|x| x * scale).collect()), unit)
}

/// Whether two columns are equal to within `tol` everywhere.
fn coincide(a: &[f64], b: &[f64], tol: f64) -> bool {
    a.iter().zip(b).all(|(x, y)| (x - y).abs() <= tol)
}

/// A panel with two curves that are drawn as one when they coincide (the rods
/// of a symmetric maneuver), so that neither hides the other unannounced.
fn pair_panel(panel: Panel, t: &[f64], names: [&str; 2], a: Vec<f64>, b: Vec<f64>) -> Panel {
    if coincide(&a, &b, 1e-9) {
        panel.series(Series::new(
            format!("{} = {}", names[0], names[1]),
            t.to_vec(),
            a,
        ))
    } else {
        panel
            .series(Series::new(names[0], t.to_vec(), a))
            .series(Series::new(names[1], t.to_vec(), b))
    }
}

/// The three figures of one profile: file stem and figure.
fn figures(job: &Job, runs: &Runs) -> Vec<(String, Figure)> {
    let tr = &runs.generated;
    let t = tr.times();
    let col = |f: &dyn Fn(&lagrangian::runtime::Row<3, 2>) -> f64| tr.column(f);
    let series = |name: &str, y: Vec<f64>| Series::new(name, t.clone(), y);
    let name = &job.name;

    let states = Figure::new(format!("Brick-rod, {name}: states (generated model)"))
        .size(1200, 300)
        .panel(
            Panel::new("Brick position")
                .y_label("x [m]")
                .series(series("x", col(&|r| r.q[0]))),
        )
        .panel(pair_panel(
            Panel::new("Rod angles from the downward vertical").y_label("angle [rad]"),
            &t,
            ["theta1", "theta2"],
            col(&|r| r.q[1]),
            col(&|r| r.q[2]),
        ))
        .panel(
            Panel::new("Brick velocity")
                .y_label("x_dot [m/s]")
                .series(series("x_dot", col(&|r| r.v[0]))),
        )
        .panel(pair_panel(
            Panel::new("Rod angular velocities").y_label("angular velocity [rad/s]"),
            &t,
            ["theta1_dot", "theta2_dot"],
            col(&|r| r.v[1]),
            col(&|r| r.v[2]),
        ))
        .panel(
            Panel::new("Thrust of each thruster")
                .y_label("thrust [N]")
                .series(series("f1 = f2", col(&|r| r.u[0]))),
        );

    let ([hw_theta], hw_theta_unit) = scaled([&runs.hand_written.theta]);
    let ([ne_theta], ne_theta_unit) = scaled([&runs.newton_euler.theta]);
    let ([hw_x, ne_x], x_unit) = scaled([&runs.hand_written.x, &runs.newton_euler.x]);
    let errors = Figure::new(format!(
        "Brick-rod, {name}: generated model against the reference models"
    ))
    .panel(
        Panel::new("Angle difference max(|dtheta1|, |dtheta2|), generated - hand-written")
            .y_label(format!("|dtheta| [{hw_theta_unit}rad]"))
            .series(series("vs hand-written", hw_theta)),
    )
    .panel(
        Panel::new("Angle difference max(|dtheta1|, |dtheta2|), generated - Newton-Euler")
            .y_label(format!("|dtheta| [{ne_theta_unit}rad]"))
            .series(series("vs Newton-Euler", ne_theta)),
    )
    .panel(
        Panel::new("Brick position difference |dx|")
            .y_label(format!("|dx| [{x_unit}m]"))
            .series(series("vs hand-written", hw_x))
            .series(series("vs Newton-Euler", ne_x)),
    );

    let e0 = tr.first().map_or(0.0, |r| r.energy);
    let ([balance], balance_unit) = scaled([&col(&|r| r.energy_balance)]);
    let energy = Figure::new(format!(
        "Brick-rod, {name}: energy balance (generated model)"
    ))
    .panel(
        Panel::new("Input power of the thrusters Q . q_dot")
            .y_label("power [W]")
            .series(series("input power", col(&|r| r.input_power))),
    )
    .panel(
        Panel::new("Energy change and work done by the thrusters")
            .y_label("energy [J]")
            .series(series("E - E(0)", col(&|r| r.energy - e0)))
            .series(series(
                "W = integral of Q . q_dot (covers E - E(0))",
                col(&|r| r.work),
            )),
    )
    .panel(
        Panel::new("Energy balance residual E - E(0) - W")
            .y_label(format!("residual [{balance_unit}J]"))
            .series(series("E - E(0) - W", balance)),
    );

    vec![
        (format!("{name}-states"), states),
        (format!("{name}-model-error"), errors),
        (format!("{name}-energy"), energy),
    ]
}

/// The default profiles side by side: brick position and rod angle.
fn comparison_figure(jobs: &[Job], runs: &[Runs]) -> Figure {
    let mut x = Panel::new("Brick position").y_label("x [m]");
    let mut theta = Panel::new("Rod angle theta1 (theta2 is equal)").y_label("theta1 [rad]");
    for (job, r) in jobs.iter().zip(runs) {
        let t = r.generated.times();
        x = x.series(Series::new(
            &job.name,
            t.clone(),
            r.generated.column(|r| r.q[0]),
        ));
        theta = theta.series(Series::new(&job.name, t, r.generated.column(|r| r.q[1])));
    }
    Figure::new("Brick-rod: bang-coast-bang against swing-free, same thrust and distance")
        .panel(x)
        .panel(theta)
}
