//! Thrust limits of the swing-free profile: a sweep over thrust and distance.
//!
//! For each (distance, thrust) the brick-rod ([`BrickRods`], default
//! parameters) flies two profiles from rest:
//!
//! - *swing-free*: each burn one symmetric period from the linearization at
//!   rest ([`SwingFree`]), the coast from the distance;
//! - *bang-coast-bang*: the same thrust and distance with a burn of
//!   [`BANG_BURN`] = 1 s, 0.70 of a symmetric period, so each pulse leaves the
//!   rods swinging (the main job's default bang-coast-bang).
//!
//! The figures are those of the main job ([`crate::brick_rod`]):
//! *residual swing* is the max of max(|θ1|, |θ2|) over the output samples
//! after the maneuver end, and *drift velocity* the trapezoid time average of
//! ẋ over the same window. The observation window is [`OBSERVE`] seconds,
//! longer than both swing periods and their beat's first half.
//!
//! The swing-free profile is swing-free only in the linear limit: the
//! period grows with the amplitude, the burn no longer spans a whole period,
//! and the residual swing grows as thrust³ (the amplitude ∝ thrust times a
//! phase error ∝ amplitude²), while a bang-coast-bang's grows as thrust. The
//! *thrust limit* at a distance is the smallest thrust at which the
//! swing-free residual swing exceeds [`SWING_LIMIT`] = 1e-3 rad, interpolated
//! log-log between grid points. Beside it the sweep prints where swing-free
//! becomes less than [`RATIO_LIMIT`] = 10× better than bang-coast-bang; that
//! second figure is only indicative, because a bang-coast-bang's residual
//! depends on the phase at which its second pulse meets the first one's swing
//! (so on the coast) and nearly vanishes at some thrusts.
//!
//! `examples/thrust_sweep.rs` runs it ([`run`]):
//! `cargo run --release --example thrust_sweep -- --out DIR --points N
//! --min-thrust F --max-thrust F --distances 2,5,10`.
//! It writes `thrust-sweep.csv`, `thrust-sweep.png`/`.svg` and
//! `thrust-sweep-manifest.toml` into DIR (default `out/`), as one set with
//! the promises of the main job's files ([`crate::brick_rod::staging`]).
//! The arguments are checked and the output directory locked before the
//! sweep starts ([`SweepOptions::validate`]): at most [`MAX_POINTS`] thrusts
//! per distance, [`MAX_DISTANCES`] distances and [`MAX_PAIRS`] (distance,
//! thrust) pairs, which bounds the sweep's memory to about 50 MB.

use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

use lagrangian::nalgebra::Vector3;
use lagrangian::runtime::plot::{Figure, Panel, PlotError, Series};
use lagrangian::runtime::{
    Sample, input::BangCoastBang, input::SwingFree, integrate::SimError, integrate::Solver,
};
use lagrangian_models::brick_rod::{BrickRodParams, BrickRods};
use rayon::prelude::*;

use crate::brick_rod::scenario::Num;
use crate::brick_rod::staging::{self, OutputError, Staging};

/// Burn of the bang-coast-bang profile (s): 0.70 symmetric periods.
pub const BANG_BURN: f64 = 1.0;
/// Time at rest before the first burn (s).
pub const START: f64 = 0.5;
/// Observation window after the maneuver end (s): more than three symmetric
/// (1.419 s) and antisymmetric (1.638 s) periods.
pub const OBSERVE: f64 = 5.0;
/// Output sampling interval (s); the sampled maximum is within a factor
/// cos(ω dt / 2) ≥ 0.9998 of the true peak.
pub const OUTPUT_DT: f64 = 0.01;
/// DOPRI5 tolerances: the smallest residual swing of the default sweep is
/// ~1e-7 rad, many orders above the global error at these tolerances.
pub const RTOL: f64 = 1e-10;
/// Absolute DOPRI5 tolerance.
pub const ATOL: f64 = 1e-12;
/// The most thrusts per distance (`--points`).
pub const MAX_POINTS: u64 = 10_000;
/// The most distances (`--distances`).
pub const MAX_DISTANCES: usize = 100;
/// The most (distance, thrust) pairs of one sweep, two runs each: the sweep
/// keeps about 500 bytes per pair (the jobs, both points and their results),
/// so at most about 50 MB, and at ~10 ms a run it takes about half an hour
/// on 2 cores.
pub const MAX_PAIRS: u64 = 100_000;
/// Residual swing above which swing-free is not swing-free (rad).
pub const SWING_LIMIT: f64 = 1e-3;
/// Swing-free must leave at least this many times less swing than
/// bang-coast-bang.
pub const RATIO_LIMIT: f64 = 10.0;

/// The two thrust profiles.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// Burn one symmetric period.
    SwingFree,
    /// Burn [`BANG_BURN`].
    BangCoastBang,
}

impl Kind {
    /// The name used in the CSV and the plot.
    pub fn name(self) -> &'static str {
        match self {
            Kind::SwingFree => "swing-free",
            Kind::BangCoastBang => "bang-coast-bang",
        }
    }
}

/// One run of the sweep.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Point {
    /// Target distance (m).
    pub distance: f64,
    /// Thrust of each thruster (N).
    pub thrust: f64,
    /// Which profile.
    pub kind: Kind,
    /// Burn (s).
    pub burn: f64,
    /// Coast (s).
    pub coast: f64,
    /// End of the second burn (s).
    pub maneuver_end: f64,
    /// Largest max(|θ1|, |θ2|) over the whole run (rad).
    pub peak_angle: f64,
    /// Largest max(|θ1|, |θ2|) after the maneuver end (rad).
    pub residual_swing: f64,
    /// Mean ẋ after the maneuver end (m/s).
    pub drift_velocity: f64,
    /// Brick position at the maneuver end (m).
    pub final_x: f64,
}

/// Why one point failed.
#[derive(Debug)]
pub enum PointError {
    /// The distance is too short for this thrust (coast would be negative).
    Infeasible(String),
    /// The integration failed.
    Simulation(SimError),
}

impl std::error::Error for PointError {}

impl std::fmt::Display for PointError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PointError::Infeasible(why) => write!(f, "infeasible: {why}"),
            PointError::Simulation(e) => write!(f, "simulation failed: {e}"),
        }
    }
}

/// The profile of `kind` for (thrust, distance).
pub fn profile(
    p: &BrickRodParams,
    kind: Kind,
    thrust: f64,
    distance: f64,
) -> Result<BangCoastBang<2>, PointError> {
    let infeasible = |e: &dyn std::fmt::Display| PointError::Infeasible(e.to_string());
    match kind {
        Kind::SwingFree => SwingFree::builder(thrust)
            .distance(distance)
            .start(START)
            .build(&BrickRods::from(*p))
            .map(|s| *s.profile())
            .map_err(|e| infeasible(&e)),
        Kind::BangCoastBang => {
            let coast = distance * (p.mb + 2.0 * p.mr) / (2.0 * thrust * BANG_BURN) - BANG_BURN;
            BangCoastBang::new(thrust, BANG_BURN, coast)
                .and_then(|b| b.starting_at(START))
                .map_err(|e| infeasible(&e))
        }
    }
}

/// What to sweep and where to write: the example's command line.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepOptions {
    /// Output directory, created if missing.
    pub out: PathBuf,
    /// Thrusts per distance, log-spaced, 1 to [`MAX_POINTS`].
    pub points: u64,
    /// Smallest thrust (N), finite and positive.
    pub min_thrust: f64,
    /// Largest thrust (N), finite and at least `min_thrust`.
    pub max_thrust: f64,
    /// Target distances (m), each finite and positive, 1 to [`MAX_DISTANCES`].
    pub distances: Vec<f64>,
}

impl SweepOptions {
    /// Refuses arguments that cannot give a sweep, or one too large, naming
    /// the argument.
    pub fn validate(&self) -> Result<(), SweepError> {
        let bad = |argument, message: String| Err(SweepError::Argument { argument, message });
        if !(1..=MAX_POINTS).contains(&self.points) {
            return bad(
                "--points",
                format!("must be from 1 to {MAX_POINTS}, got {}", self.points),
            );
        }
        for (argument, value) in [
            ("--min-thrust", self.min_thrust),
            ("--max-thrust", self.max_thrust),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return bad(
                    argument,
                    format!("must be positive and finite, got {}", Num(value)),
                );
            }
        }
        if self.max_thrust < self.min_thrust {
            return bad(
                "--max-thrust",
                format!(
                    "= {} must not be below --min-thrust = {}",
                    Num(self.max_thrust),
                    Num(self.min_thrust)
                ),
            );
        }
        if self.distances.is_empty() || self.distances.len() > MAX_DISTANCES {
            return bad(
                "--distances",
                format!(
                    "must list 1 to {MAX_DISTANCES} distances, got {}",
                    self.distances.len()
                ),
            );
        }
        if let Some(&d) = self
            .distances
            .iter()
            .find(|d| !(d.is_finite() && **d > 0.0))
        {
            return bad(
                "--distances",
                format!(
                    "each distance must be positive and finite (m), got {}",
                    Num(d)
                ),
            );
        }
        let pairs = self.points * self.distances.len() as u64;
        if pairs > MAX_PAIRS {
            return bad(
                "--points",
                format!(
                    "{} thrusts × {} distances = {pairs} pairs, more than the {MAX_PAIRS} a \
                     sweep may have",
                    self.points,
                    self.distances.len()
                ),
            );
        }
        Ok(())
    }
}

/// Why the sweep failed.
#[derive(Debug)]
pub enum SweepError {
    /// A command-line argument is out of range.
    Argument {
        /// The argument (`--points`).
        argument: &'static str,
        /// What is wrong with it.
        message: String,
    },
    /// The output files could not be prepared or put in place.
    Output(OutputError),
    /// A point's integration failed.
    Point {
        /// Its distance (m).
        distance: f64,
        /// Its thrust (N).
        thrust: f64,
        /// Its profile.
        kind: Kind,
        /// The solver's error, with the time.
        source: SimError,
    },
    /// The CSV could not be written.
    Csv {
        /// The output file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The figure could not be drawn or written.
    Plot(PlotError),
}

impl fmt::Display for SweepError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SweepError::Argument { argument, message } => write!(f, "`{argument}` {message}"),
            SweepError::Output(e) => write!(f, "output files: {e}"),
            SweepError::Point {
                distance,
                thrust,
                kind,
                source,
            } => write!(
                f,
                "the {} run at distance {} m and thrust {} N failed: {source}",
                kind.name(),
                Num(*distance),
                Num(*thrust)
            ),
            SweepError::Csv { path, source } => {
                write!(f, "cannot write {}: {source}", path.display())
            }
            SweepError::Plot(e) => write!(f, "plot failed: {e}"),
        }
    }
}

impl std::error::Error for SweepError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            SweepError::Argument { .. } => None,
            SweepError::Output(e) => Some(e),
            SweepError::Point { source, .. } => Some(source),
            SweepError::Csv { source, .. } => Some(source),
            SweepError::Plot(e) => Some(e),
        }
    }
}

impl From<OutputError> for SweepError {
    fn from(e: OutputError) -> Self {
        SweepError::Output(e)
    }
}

/// What [`run`] did.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepReport {
    /// The thrusts of the grid.
    pub thrusts: Vec<f64>,
    /// Every (distance, thrust) with its pair, as [`sweep`] returns them.
    pub results: Vec<(f64, f64, Option<Pair>)>,
    /// The files written.
    pub files: Vec<PathBuf>,
}

/// The output file names of a sweep, in the order written.
pub const FILES: [&str; 4] = [
    "thrust-sweep.csv",
    "thrust-sweep.png",
    "thrust-sweep.svg",
    "thrust-sweep-manifest.toml",
];

/// The whole sweep: checks the options, locks and prepares the output
/// directory, sweeps (calling `tick` after each run), and puts the CSV, the
/// figure and the manifest in place as one set.
pub fn run(options: &SweepOptions, tick: impl Fn() + Sync) -> Result<SweepReport, SweepError> {
    options.validate()?;
    let staging = Staging::new(&options.out, FILES.map(String::from).to_vec())?;
    let p = BrickRodParams::default();
    let thrusts = log_space(
        options.min_thrust,
        options.max_thrust,
        options.points as usize,
    );
    let results = sweep(&p, &options.distances, &thrusts, tick)?;
    let [csv, png, svg, manifest] = FILES;
    write_csv(&staging.file(csv), &results).map_err(|source| SweepError::Csv {
        path: options.out.join(csv),
        source,
    })?;
    figure(&results, &options.distances)
        .save(staging.file(png), staging.file(svg))
        .map_err(SweepError::Plot)?;
    let list = |v: &[f64]| {
        v.iter()
            .map(|x| Num(*x).to_string())
            .collect::<Vec<_>>()
            .join(",")
    };
    let files = staging.commit(&staging::Manifest {
        name: manifest.to_owned(),
        job: "thrust_sweep",
        entries: vec![
            ("points", options.points.to_string()),
            ("min_thrust", Num(options.min_thrust).to_string()),
            ("max_thrust", Num(options.max_thrust).to_string()),
            ("distances", list(&options.distances)),
            ("version", env!("CARGO_PKG_VERSION").to_owned()),
        ],
    })?;
    Ok(SweepReport {
        thrusts,
        results,
        files,
    })
}

/// Flies one profile from rest and measures it.
pub fn run_point(
    p: &BrickRodParams,
    kind: Kind,
    thrust: f64,
    distance: f64,
) -> Result<Point, PointError> {
    let input = profile(p, kind, thrust, distance)?;
    fly(p, kind, thrust, distance, &input)
}

/// Flies the profile `input` (of `kind`, for thrust and distance) from rest
/// and measures it: [`run_point`] once the profile is made.
pub fn fly(
    p: &BrickRodParams,
    kind: Kind,
    thrust: f64,
    distance: f64,
    input: &BangCoastBang<2>,
) -> Result<Point, PointError> {
    let end = input.end();
    let solver = Solver::builder()
        .dopri5(RTOL, ATOL)
        .t_span(0.0, end + OBSERVE)
        .output_dt(OUTPUT_DT)
        .max_steps(50_000_000)
        .build()
        .map_err(PointError::Simulation)?;
    let system = BrickRods::from(*p);
    let angle = |s: &Sample<3>| s.q[1].abs().max(s.q[2].abs());
    let (mut peak, mut residual, mut integral) = (0.0_f64, 0.0_f64, 0.0);
    let mut previous: Option<(f64, f64)> = None;
    let mut final_x = f64::NAN;
    solver
        .solve(
            &system,
            input,
            Vector3::zeros(),
            Vector3::zeros(),
            |s: &Sample<3>| {
                peak = peak.max(angle(s));
                if s.t >= end {
                    if previous.is_none() {
                        final_x = s.q[0];
                    }
                    residual = residual.max(angle(s));
                    if let Some((t0, v0)) = previous {
                        integral += 0.5 * (v0 + s.v[0]) * (s.t - t0);
                    }
                    previous = Some((s.t, s.v[0]));
                }
                Ok::<(), std::convert::Infallible>(())
            },
        )
        .map_err(|e| PointError::Simulation(e.error))?;
    Ok(Point {
        distance,
        thrust,
        kind,
        burn: input.burn(),
        coast: input.coast(),
        maneuver_end: end,
        peak_angle: peak,
        residual_swing: residual,
        drift_velocity: integral / OBSERVE,
        final_x,
    })
}

/// Both profiles at one (distance, thrust); `None` where either is infeasible.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pair {
    /// Swing-free run.
    pub swing_free: Point,
    /// Bang-coast-bang run.
    pub bang: Point,
}

impl Pair {
    /// Bang-coast-bang residual swing over swing-free's.
    pub fn ratio(&self) -> f64 {
        self.bang.residual_swing / self.swing_free.residual_swing
    }
}

/// `n` thrusts spaced evenly in log between `min` and `max`.
pub fn log_space(min: f64, max: f64, n: usize) -> Vec<f64> {
    if n <= 1 {
        return vec![min];
    }
    (0..n)
        .map(|i| min * (max / min).powf(i as f64 / (n - 1) as f64))
        .collect()
}

/// Runs every (distance, thrust) in parallel, calling `tick` after each run.
/// Pairs come back in input order (distance-major); infeasible ones are `None`.
/// A simulation failure is returned as an error naming the point.
pub fn sweep(
    p: &BrickRodParams,
    distances: &[f64],
    thrusts: &[f64],
    tick: impl Fn() + Sync,
) -> Result<Vec<(f64, f64, Option<Pair>)>, SweepError> {
    let jobs: Vec<(f64, f64, Kind)> = distances
        .iter()
        .flat_map(|&d| {
            thrusts
                .iter()
                .flat_map(move |&t| [(d, t, Kind::SwingFree), (d, t, Kind::BangCoastBang)])
        })
        .collect();
    let failed = AtomicBool::new(false);
    let results: Vec<Result<Option<Point>, SweepError>> = jobs
        .par_iter()
        .map(|&(d, t, kind)| {
            if failed.load(Ordering::Relaxed) {
                return Ok(None);
            }
            let r = match run_point(p, kind, t, d) {
                Ok(point) => Ok(Some(point)),
                Err(PointError::Infeasible(_)) => Ok(None),
                Err(PointError::Simulation(source)) => {
                    failed.store(true, Ordering::Relaxed);
                    Err(SweepError::Point {
                        distance: d,
                        thrust: t,
                        kind,
                        source,
                    })
                }
            };
            tick();
            r
        })
        .collect();
    let points: Vec<Option<Point>> = results.into_iter().collect::<Result<_, _>>()?;
    Ok(jobs
        .chunks(2)
        .zip(points.chunks(2))
        .map(|(job, pts)| {
            let pair = match (pts[0], pts[1]) {
                (Some(swing_free), Some(bang)) => Some(Pair { swing_free, bang }),
                _ => None,
            };
            (job[0].0, job[0].1, pair)
        })
        .collect())
}

/// The least-squares slope of log y against log x.
pub fn log_log_slope(x: &[f64], y: &[f64]) -> f64 {
    let lx: Vec<f64> = x.iter().map(|v| v.ln()).collect();
    let ly: Vec<f64> = y.iter().map(|v| v.ln()).collect();
    let n = lx.len() as f64;
    let (mx, my) = (lx.iter().sum::<f64>() / n, ly.iter().sum::<f64>() / n);
    let sxy: f64 = lx.iter().zip(&ly).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = lx.iter().map(|a| (a - mx).powi(2)).sum();
    sxy / sxx
}

/// The thrust where `g(pair)` first reaches `limit` going up in thrust,
/// interpolated in log-log between the grid points around it; `None` if it
/// never does on the grid. `g` must be positive.
pub fn crossing(pairs: &[(f64, Pair)], limit: f64, g: impl Fn(&Pair) -> f64) -> Option<f64> {
    let mut prev: Option<(f64, f64)> = None;
    for (t, pair) in pairs {
        let value = g(pair);
        if value >= limit {
            return Some(match prev {
                None => *t,
                Some((t0, v0)) => {
                    let s = (limit.ln() - v0.ln()) / (value.ln() - v0.ln());
                    (t0.ln() + s * (t.ln() - t0.ln())).exp()
                }
            });
        }
        prev = Some((*t, value));
    }
    None
}

/// The thrust limit at one distance, by each criterion and by both.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limit {
    /// Target distance (m).
    pub distance: f64,
    /// Thrust where the swing-free residual swing reaches [`SWING_LIMIT`].
    pub by_swing: Option<f64>,
    /// Thrust where bang-coast-bang / swing-free falls to [`RATIO_LIMIT`].
    pub by_ratio: Option<f64>,
}

impl Limit {
    /// Where swing-free stops being swing-free: the residual-swing criterion.
    pub fn thrust(&self) -> Option<f64> {
        self.by_swing
    }
}

/// The limits at each distance of a sweep.
pub fn limits(results: &[(f64, f64, Option<Pair>)], distances: &[f64]) -> Vec<Limit> {
    distances
        .iter()
        .map(|&d| {
            let pairs: Vec<(f64, Pair)> = results
                .iter()
                .filter(|r| r.0 == d)
                .filter_map(|r| r.2.map(|p| (r.1, p)))
                .collect();
            Limit {
                distance: d,
                by_swing: crossing(&pairs, SWING_LIMIT, |p| p.swing_free.residual_swing),
                by_ratio: crossing(&pairs, 1.0 / RATIO_LIMIT, |p| 1.0 / p.ratio()),
            }
        })
        .collect()
}

/// Writes the sweep as CSV to `path`, through `path.tmp` renamed into place
/// (the CSV lines are accumulated by a buffered writer, never all in memory).
pub fn write_csv(path: &Path, results: &[(f64, f64, Option<Pair>)]) -> std::io::Result<()> {
    use std::io::Write;
    let tmp = path.with_extension("csv.tmp");
    let write = || -> std::io::Result<()> {
        let mut w = std::io::BufWriter::new(std::fs::File::create(&tmp)?);
        writeln!(
            w,
            "distance,thrust,profile,burn,coast,maneuver_end,final_x,peak_angle,\
             residual_swing,drift_velocity,swing_ratio"
        )?;
        for (_, _, pair) in results {
            let Some(pair) = pair else { continue };
            for pt in [pair.swing_free, pair.bang] {
                writeln!(
                    w,
                    "{},{},{},{},{},{},{},{:e},{:e},{:e},{}",
                    pt.distance,
                    pt.thrust,
                    pt.kind.name(),
                    pt.burn,
                    pt.coast,
                    pt.maneuver_end,
                    pt.final_x,
                    pt.peak_angle,
                    pt.residual_swing,
                    pt.drift_velocity,
                    pair.ratio()
                )?;
            }
        }
        w.into_inner().map_err(|e| e.into_error())?.sync_all()
    };
    match write() {
        Ok(()) => std::fs::rename(&tmp, path),
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            Err(e)
        }
    }
}

/// Residual swing and |drift| against thrust, log10 on both axes.
pub fn figure(results: &[(f64, f64, Option<Pair>)], distances: &[f64]) -> Figure {
    let mut swing = Panel::new("Residual swing max |theta| after the maneuver")
        .y_label("log10 residual swing [rad]");
    let mut drift =
        Panel::new("Drift velocity mean x_dot after the maneuver").y_label("log10 |drift| [m/s]");
    for &d in distances {
        let pairs: Vec<(f64, Pair)> = results
            .iter()
            .filter(|r| r.0 == d)
            .filter_map(|r| r.2.map(|p| (r.1, p)))
            .collect();
        let x: Vec<f64> = pairs.iter().map(|(t, _)| t.log10()).collect();
        for kind in [Kind::SwingFree, Kind::BangCoastBang] {
            let pick = |p: &Pair| match kind {
                Kind::SwingFree => p.swing_free,
                Kind::BangCoastBang => p.bang,
            };
            let name = format!("{} {d} m", kind.name());
            let ys = pairs
                .iter()
                .map(|(_, p)| pick(p).residual_swing.log10())
                .collect();
            let yd = pairs
                .iter()
                .map(|(_, p)| pick(p).drift_velocity.abs().log10())
                .collect();
            swing = swing.series(Series::new(name.clone(), x.clone(), ys));
            drift = drift.series(Series::new(name, x.clone(), yd));
        }
    }
    Figure::new("Brick-rod thrust sweep: swing-free against bang-coast-bang")
        .x_label("log10 thrust per thruster [N]")
        .panel(swing)
        .panel(drift)
}
