//! Thrust limits of the swing-free profile: a sweep over thrust and distance
//! (see `lagrangian_jobs::thrust_sweep` for what is computed).
//!
//! ```text
//! cargo run --release --example thrust_sweep -- --out DIR --points N \
//!     --min-thrust F --max-thrust F --distances 2,5,10
//! ```

use std::path::PathBuf;

use clap::Parser;
use indicatif::{ProgressBar, ProgressStyle};
use lagrangian_jobs::thrust_sweep::*;
use lagrangian_models::brick_rod::BrickRodParams;

/// Command line.
#[derive(Debug, Parser)]
#[command(about = "Sweep the brick-rod's thrust and distance for both profiles")]
struct Args {
    /// Output directory, created if missing.
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// Thrusts per distance, log-spaced.
    #[arg(long, default_value_t = 40)]
    points: usize,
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

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args = Args::parse();
    if args.points == 0 || !(args.min_thrust > 0.0 && args.max_thrust >= args.min_thrust) {
        return Err("need --points ≥ 1 and 0 < --min-thrust ≤ --max-thrust".into());
    }
    let p = BrickRodParams::default();
    let thrusts = log_space(args.min_thrust, args.max_thrust, args.points);
    let total = 2 * thrusts.len() * args.distances.len();
    let bar = ProgressBar::new(total as u64).with_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} runs, {elapsed} (eta {eta})")
            .expect("a valid template"),
    );
    let started = std::time::Instant::now();
    let results = sweep(&p, &args.distances, &thrusts, || bar.inc(1))?;
    bar.finish_and_clear();
    let skipped = results.iter().filter(|r| r.2.is_none()).count();
    println!(
        "{total} runs on {} threads in {:.1} s ({skipped} (distance, thrust) pairs infeasible: \
         distance shorter than the two burns)",
        rayon::current_num_threads(),
        started.elapsed().as_secs_f64()
    );

    std::fs::create_dir_all(&args.out)?;
    let csv = args.out.join("thrust-sweep.csv");
    write_csv(&csv, &results)?;
    let (png, svg) = (
        args.out.join("thrust-sweep.png"),
        args.out.join("thrust-sweep.svg"),
    );
    figure(&results, &args.distances).save(&png, &svg)?;
    println!(
        "wrote {}, {}, {}",
        csv.display(),
        png.display(),
        svg.display()
    );

    println!(
        "\nthrust limit: swing-free residual swing > {SWING_LIMIT:e} rad (and, indicative, \
         where swing-free is less than {RATIO_LIMIT}x better than bang-coast-bang, burn {BANG_BURN} s)"
    );
    let show = |x: Option<f64>| x.map_or("not reached".to_owned(), |t| format!("{t:.3} N"));
    for limit in limits(&results, &args.distances) {
        println!(
            "  distance {:>5} m: {} (ratio < {RATIO_LIMIT}: {})",
            limit.distance,
            show(limit.thrust()),
            show(limit.by_ratio)
        );
    }
    for &d in &args.distances {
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
    Ok(())
}
