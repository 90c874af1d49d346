//! The brick-rod job: simulate thrust profiles, check the generated model
//! against two independent ones, write CSV and plots, and summarize.
//!
//! [`run`] is the whole job; `examples/brick_rod.rs` only parses the command
//! line and prints. Its parts, one file each: `options.rs` (what to run),
//! [`scenario`] (the TOML files), `profile.rs` (the thrust profiles),
//! `simulate.rs` (the three models, integrated together), `summary.rs`,
//! `figures.rs`, `staging.rs` (the output files, moved into place all at
//! once) and `error.rs`.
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
//!
//! [`BrickRods`]: lagrangian_models::brick_rod::BrickRods
//! [`HandWritten`]: lagrangian_models::brick_rod::HandWritten
//! [`NewtonEuler`]: lagrangian_models::brick_rod::NewtonEuler
//! [`CsvWriter`]: lagrangian::runtime::csv::CsvWriter

mod error;
mod figures;
mod options;
mod profile;
pub mod scenario;
mod simulate;
mod staging;
mod summary;

use scenario::Scenario;
use staging::Staging;

pub use error::AppError;
pub use options::{Job, Options, coast_for_distance, default_jobs, jobs_with};
pub use profile::{BuiltProfile, build_profile};
pub use simulate::{Differences, MAX_PLOT_ROWS, ModelError, Runs, simulate};
pub use summary::{Periods, ProfileSummary, Summary, periods};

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
        job.scenario
            .simulation
            .solver()
            .map_err(|source| AppError::Simulation {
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
        for (stem, figure) in figures::profile(job, &runs) {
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
        figures::comparison(&jobs, &all_runs).save(png, svg)?;
    }
    let files = staging.commit()?;
    Ok(Summary {
        periods: periods(&jobs[0].scenario.parameters),
        profiles: summaries,
        files,
    })
}
