//! The brick-rod job: simulates the brick-rod system under a bang-coast-bang
//! and a swing-free thrust profile (or one scenario file), checks the
//! `#[lagrangian]`-generated model against the hand-written and Newton–Euler
//! models, and writes CSV files and plots.
//!
//! ```text
//! cargo run --release --example brick_rod                       # both default profiles
//! cargo run --release --example brick_rod -- --scenario examples/scenarios/large-thrust.toml
//! cargo run --release --example brick_rod -- --out results/
//! ```
//!
//! The work is done by `lagrangian_jobs::brick_rod::run`; see its
//! documentation (`jobs/src/brick_rod/`) for what is written and how the
//! summary's figures are defined.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Parser;
use lagrangian_jobs::brick_rod;

/// Simulate the brick-rod system, verify it against two independent models,
/// and write CSV files and plots.
#[derive(Debug, Parser)]
#[command(name = "brick_rod")]
struct Cli {
    /// Run this scenario (TOML) instead of the two default profiles.
    #[arg(long, value_name = "FILE.toml")]
    scenario: Option<PathBuf>,
    /// Directory for the CSV files and plots (created if missing).
    #[arg(long, value_name = "DIR", default_value = "out")]
    out: PathBuf,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let options = brick_rod::Options {
        scenario: cli.scenario,
        out: cli.out,
    };
    match brick_rod::run(&options) {
        Ok(summary) => {
            print!("{summary}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
