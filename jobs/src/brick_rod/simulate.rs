//! The three models integrated the same way, compared sample by sample as
//! the runs stream past.

use std::fmt;
use std::path::Path;

use lagrangian::nalgebra::Vector3;
use lagrangian::runtime::integrate::{RunError, SinkError};
use lagrangian::runtime::trajectory::Trajectory;
use lagrangian::runtime::{
    Sample, csv::CsvWriter, csv::OutputColumns, input::BangCoastBang, integrate::SimError,
    integrate::Stats, trajectory::Row, trajectory::RowBuilder,
};
use lagrangian_models::brick_rod::{BrickRods, HandWritten, NewtonEuler};

use super::AppError;
use super::scenario::Scenario;
use super::summary::RowStats;

/// The most rows kept per run for the plots. A run with more output samples
/// keeps every k-th one (and the last), k = ⌈samples / MAX_PLOT_ROWS⌉, and its
/// model-error curves keep the largest difference of each k samples, so that
/// memory does not grow with the run: the CSV still has every row and the
/// summary is computed from every row as they stream past.
pub const MAX_PLOT_ROWS: u64 = 20_000;

/// The generated model's outputs written after the other CSV columns, and
/// plotted: the rods' free ends (`tip1`, `tip2` of the declaration, each
/// (x, y, z) with y up and z across the brick).
pub const TIP_OUTPUTS: [&str; 2] = ["tip1", "tip2"];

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
    pub(super) row_stats: RowStats,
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
        stats: Some(e.stats),
    };
    let simulation = &scenario.simulation;
    let solver = simulation.solver().map_err(|source| AppError::Simulation {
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
    let tips = OutputColumns::new::<BrickRods, 3>(&TIP_OUTPUTS)?;
    let mut tip_values = Vec::with_capacity(tips.labels().len());
    let mut writer = match csv {
        Some(path) => Some(CsvWriter::<3, 2>::with_columns(
            path,
            BrickRods::COORDINATES,
            BrickRods::INPUTS,
            &["x"],
            tips.labels(),
        )?),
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
                    solver.solve(&HandWritten(p), input, q0, v0, send)
                } else {
                    solver.solve(&NewtonEuler(p), input, q0, v0, send)
                }
            });
            (rx, handle)
        };
        let (hw_rx, hw_handle) = reference("hand-written");
        let (ne_rx, ne_handle) = reference("Newton-Euler");
        let gen_result = solver.solve(&generated, input, q0, v0, |s: &Sample<3>| {
            let (Ok(hw), Ok(ne)) = (hw_rx.recv(), ne_rx.recv()) else {
                return Err(SinkError::from(ReferenceStopped));
            };
            debug_assert!(hw.t == s.t && ne.t == s.t, "same solver, same output times");
            window[0] = window[0].max(ModelError::between(s, &hw));
            window[1] = window[1].max(ModelError::between(s, &ne));
            let row = rows.row(s);
            row_stats.push(&row);
            if let Some(w) = writer.as_mut() {
                tips.values_into(&generated, s.t, &s.q, &s.v, &mut tip_values)?;
                w.write_row_with(&row, &tip_values)?;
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
