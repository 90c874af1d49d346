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
//! With a `[flexible]` table in the scenario, the flexible rods
//! ([`flexible`]) also run, under two profiles, beside the rigid model with
//! the same rod mass: `{stem}-flexible-bang-coast-bang.csv`,
//! `{stem}-flexible-swing-free.csv` and `{stem}-flexible-tip-deflection`
//! (PNG and SVG), and a part of the summary.
//!
//! 5. Writes the summary table (`summary.txt`, or `{stem}-summary.txt` for a
//!    scenario file) and a manifest (`manifest.toml` or `{stem}-manifest.toml`:
//!    the scenario, its hash, the time, the files).
//!
//! Every file is first written into a staging directory inside the output
//! directory and moved into place only once all profiles have succeeded, as
//! one set: [`staging`] states what a run promises about its files.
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
pub mod flexible;
mod options;
mod profile;
pub mod scenario;
mod simulate;
pub mod staging;
mod summary;

use scenario::Scenario;
use staging::Staging;

pub use error::AppError;
pub use options::{Job, Options, coast_for_distance, default_jobs, jobs_with};
pub use profile::{BuiltProfile, build_profile};
pub use simulate::{Differences, MAX_PLOT_ROWS, ModelError, Runs, TIP_OUTPUTS, simulate};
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
/// Names of the CSV columns, in order: the state, inputs, energies and
/// momentum, then the rods' free ends ([`TIP_OUTPUTS`], labelled
/// by [`Shape::labels`](lagrangian::runtime::kinematics::Shape::labels)).
pub const CSV_COLUMNS: [&str; 21] = [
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
    "tip1[0]",
    "tip1[1]",
    "tip1[2]",
    "tip2[0]",
    "tip2[1]",
    "tip2[2]",
];

/// Upper bound of the CSV's bytes per row, for the output-size estimate:
/// 21 columns of shortest-round-trip `f64`s (measured: 334 bytes per row on
/// the default swing-free run, 323 on the bang-coast-bang, with the six
/// columns of the rod tips).
pub const CSV_BYTES_PER_ROW: u64 = 350;

/// The output files of `jobs`, in the order written: per job its CSV and
/// figures, the comparison with both default profiles, then the summary
/// table and the manifest (`prefix` empty for the default run, `{stem}-` for
/// a scenario file).
fn output_names(jobs: &[Job], defaults: bool, prefix: &str) -> Vec<String> {
    let mut names = Vec::new();
    for job in jobs {
        names.push(format!("{}.csv", job.name));
        for figure in figures::FIGURES {
            for ext in ["png", "svg"] {
                names.push(format!("{}-{figure}.{ext}", job.name));
            }
        }
    }
    if defaults && jobs.len() == 2 {
        names.extend(["comparison.png".into(), "comparison.svg".into()]);
    }
    for job in jobs.iter().filter(|j| j.scenario.flexible.is_some()) {
        names.extend(flexible::output_names(job));
    }
    names.push(format!("{prefix}summary.txt"));
    names.push(format!("{prefix}manifest.toml"));
    names
}

/// Refuses a run whose CSV would have more rows than the scenario's
/// `simulation.max_output_rows` allows, with the estimated size.
fn check_output_size(job: &Job) -> Result<(), AppError> {
    let s = &job.scenario.simulation;
    let rows = s.output_rows();
    if rows > s.max_output_rows {
        return Err(AppError::Scenario(scenario::ScenarioError::invalid(
            job.label.clone(),
            "simulation.output_dt",
            format!(
                "= {} s over t_end = {} s gives {rows} output rows, about {} of CSV; the \
                 limit is simulation.max_output_rows = {}: increase output_dt, or raise \
                 max_output_rows if the disk has room",
                scenario::Num(s.output_dt),
                scenario::Num(s.t_end),
                bytes(rows.saturating_mul(CSV_BYTES_PER_ROW)),
                s.max_output_rows,
            ),
        )));
    }
    Ok(())
}

/// A byte count in the largest unit that keeps it at least 1.
fn bytes(n: u64) -> String {
    let units = ["bytes", "kB", "MB", "GB", "TB", "PB", "EB"];
    let mut value = n as f64;
    let mut unit = 0;
    while value >= 1000.0 && unit + 1 < units.len() {
        value /= 1000.0;
        unit += 1;
    }
    if unit == 0 {
        format!("{n} bytes")
    } else {
        format!("{value:.1} {}", units[unit])
    }
}

/// Runs the job: the scenario of `options.scenario`, or both default profiles.
///
/// Everything that can be refused is refused before the simulation: the
/// scenario, the profiles, the solver settings, the output size, the output
/// file names and the output directory (see [`staging`] for what the run
/// promises about its files).
pub fn run(options: &Options) -> Result<Summary, AppError> {
    let (jobs, scenario_text) = match &options.scenario {
        Some(path) => {
            let text = Scenario::read_file(path)?;
            let scenario = Scenario::from_toml_str(&text, path)?;
            let name = path
                .file_stem()
                .map_or("scenario".into(), |s| s.to_string_lossy().into_owned());
            let job = Job {
                name,
                label: path.display().to_string(),
                scenario,
            };
            (vec![job], Some(text))
        }
        None => (default_jobs(), None),
    };
    let profiles = jobs
        .iter()
        .map(|job| build_profile(&job.label, &job.scenario))
        .collect::<Result<Vec<_>, _>>()?;
    let flexible_profiles = match (&jobs[0].scenario.flexible, jobs.len()) {
        (Some(_), 1) => Some(flexible::profiles(&jobs[0], &profiles[0])?),
        _ => None,
    };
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
        check_output_size(job)?;
    }
    let defaults = options.scenario.is_none();
    let prefix = if defaults {
        String::new()
    } else {
        format!("{}-", jobs[0].name)
    };
    let staging = Staging::new(&options.out, output_names(&jobs, defaults, &prefix))?;

    let mut summaries = Vec::new();
    let mut all_runs = Vec::new();
    for (job, profile) in jobs.iter().zip(&profiles) {
        let csv = staging.file(&format!("{}.csv", job.name));
        let runs = simulate(&job.label, &job.scenario, &profile.input, Some(&csv))?;
        for (stem, figure) in figures::profile(job, &runs) {
            let png = staging.file(&format!("{stem}.png"));
            let svg = staging.file(&format!("{stem}.svg"));
            figure.save(png, svg)?;
        }
        summaries.push(ProfileSummary::new(job, profile, &runs));
        all_runs.push(runs);
    }
    if defaults && all_runs.len() == 2 {
        let png = staging.file("comparison.png");
        let svg = staging.file("comparison.svg");
        figures::comparison(&jobs, &all_runs).save(png, svg)?;
    }
    let flexible_summary = match (&jobs[0].scenario.flexible, &flexible_profiles) {
        (Some(table), Some(flexible_profiles)) => {
            let job = &jobs[0];
            let mut runs = Vec::new();
            for profile in flexible_profiles {
                let csv = staging.file(&format!("{}-flexible-{}.csv", job.name, profile.kind));
                runs.push(flexible::run(
                    &job.label,
                    &job.scenario,
                    table,
                    profile,
                    &csv,
                )?);
            }
            let png = staging.file(&format!("{}-{}.png", job.name, flexible::FIGURE));
            let svg = staging.file(&format!("{}-{}.svg", job.name, flexible::FIGURE));
            flexible::figure(job, &runs).save(png, svg)?;
            Some(flexible::FlexibleSummary::new(&job.scenario, table, runs))
        }
        _ => None,
    };
    let summary = Summary {
        periods: periods(&jobs[0].scenario.parameters),
        profiles: summaries,
        flexible: flexible_summary,
        files: staging.targets(),
    };
    let summary_name = format!("{prefix}summary.txt");
    let summary_path = staging.file(&summary_name);
    std::fs::write(&summary_path, summary.to_string()).map_err(|source| AppError::Io {
        action: "write",
        path: options.out.join(&summary_name),
        source,
    })?;
    let mut entries = match (&options.scenario, &scenario_text) {
        (Some(path), Some(text)) => vec![
            ("scenario", path.display().to_string()),
            ("scenario_fnv1a64", staging::fnv1a64(text.as_bytes())),
        ],
        _ => vec![(
            "scenario",
            "the two default profiles (bang-coast-bang and swing-free)".to_owned(),
        )],
    };
    entries.push(("version", env!("CARGO_PKG_VERSION").to_owned()));
    staging.commit(&staging::Manifest {
        name: format!("{prefix}manifest.toml"),
        job: "brick_rod",
        entries,
    })?;
    Ok(summary)
}
