//! Thrust limits of the swing-free profile: a sweep over thrust and distance
//! (see `lagrangian_jobs::thrust_sweep` for what is computed).
//!
//! ```text
//! cargo run --release --example thrust_sweep -- --out DIR --points N \
//!     --min-thrust F --max-thrust F --distances 2,5,10
//! ```

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Parser;
use indicatif::{ProgressBar, ProgressStyle};
use lagrangian_jobs::thrust_sweep::*;

/// Command line.
#[derive(Debug, Parser)]
#[command(about = "Sweep the brick-rod's thrust and distance for both profiles")]
struct Args {
    /// Output directory, created if missing.
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// Thrusts per distance, log-spaced (1 to 10000).
    #[arg(long, default_value_t = 40)]
    points: u64,
    /// Smallest thrust (N).
    #[arg(long, default_value_t = 0.05)]
    min_thrust: f64,
    /// Largest thrust (N).
    #[arg(long, default_value_t = 5.0)]
    max_thrust: f64,
    /// Target distances (m), comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "2,5,10")]
    distances: Vec<f64>,
}

fn main() -> ExitCode {
    let args = Args::parse();
    let options = SweepOptions {
        out: args.out,
        points: args.points,
        min_thrust: args.min_thrust,
        max_thrust: args.max_thrust,
        distances: args.distances,
    };
    if let Err(e) = options.validate() {
        eprintln!("error: {e}");
        return ExitCode::FAILURE;
    }
    let total = 2 * options.points * options.distances.len() as u64;
    let bar = ProgressBar::new(total).with_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} runs, {elapsed} (eta {eta})")
            .expect("a valid template"),
    );
    let started = std::time::Instant::now();
    let report = match run(&options, || bar.inc(1)) {
        Ok(report) => report,
        Err(e) => {
            bar.finish_and_clear();
            eprintln!("error: {e}");
            return ExitCode::FAILURE;
        }
    };
    bar.finish_and_clear();
    let results = &report.results;
    let skipped = results.iter().filter(|r| r.2.is_none()).count();
    println!(
        "{total} runs on {} threads in {:.1} s ({skipped} (distance, thrust) pairs infeasible: \
         distance shorter than the two burns)",
        rayon::current_num_threads(),
        started.elapsed().as_secs_f64()
    );
    let files: Vec<String> = report
        .files
        .iter()
        .map(|f| f.display().to_string())
        .collect();
    println!("wrote {}", files.join(", "));

    println!(
        "\nthrust limit: swing-free residual swing > {SWING_LIMIT:e} rad (and, indicative, \
         where swing-free is less than {RATIO_LIMIT}x better than bang-coast-bang, burn {BANG_BURN} s)"
    );
    let show = |x: Option<f64>| x.map_or("not reached".to_owned(), |t| format!("{t:.3} N"));
    for limit in limits(results, &options.distances) {
        println!(
            "  distance {:>5} m: {} (ratio < {RATIO_LIMIT}: {})",
            limit.distance,
            show(limit.thrust()),
            show(limit.by_ratio)
        );
    }
    for &d in &options.distances {
        let small: Vec<(f64, f64)> = results
            .iter()
            .filter(|r| r.0 == d)
            .filter_map(|r| r.2.map(|p| (r.1, p.swing_free.residual_swing)))
            .filter(|&(t, _)| t <= 0.5)
            .collect();
        if small.len() >= 2 {
            let (t, s): (Vec<f64>, Vec<f64>) = small.into_iter().unzip();
            println!(
                "  distance {d:>5} m: fitted swing-free residual ∝ thrust^{:.2} for thrust ≤ 0.5 N \
                 (the coast phase bends it; at a fixed coast it is 3.0)",
                log_log_slope(&t, &s)
            );
        }
    }
    ExitCode::SUCCESS
}
