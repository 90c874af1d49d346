//! The thrust sweep (`lagrangian_jobs::thrust_sweep`) on one core: its
//! points flown by the runtime (`thrust_sweep::fly`, the generated
//! `BrickRods`, DOPRI5 at rtol 1e-10, atol 1e-12, output every 0.01 s)
//! and by the hand-written DOPRI5 loop with the hand-written closed-form
//! right-hand side (`lagrangian_bench::hand_dopri5`, the same samples from
//! its dense output, the same figures), in simulations per second.
//!
//! ```sh
//! cargo run --release -p lagrangian-bench --bin sweep_speed -- time [POINTS] [ROUNDS]
//! valgrind --tool=callgrind --callgrind-out-file=/dev/null \
//!     target/release/sweep_speed runtime [POINTS]    # or `hand`, or `none`
//! ```
//!
//! The points are the example's default sweep (`--min-thrust 0.05
//! --max-thrust 5 --distances 2,5,10`) with POINTS thrusts per distance
//! (default 40, the example's), both profiles each; their inputs are made
//! before any timing. `time` checks first that both give the same figures,
//! then runs the whole set ROUNDS times (default 5) alternately by the
//! runtime and the hand loop, single-threaded, and prints each round and
//! the medians. `runtime`, `hand` and `none` run the set once, for
//! instruction counts (`none` makes the inputs only, to subtract).

use std::hint::black_box;
use std::time::Instant;

use lagrangian::runtime::input::BangCoastBang;
use lagrangian_bench::hand_dopri5::{Rod, hand_loop_sampled, phases};
use lagrangian_jobs::thrust_sweep::{self, Kind, OBSERVE, OUTPUT_DT, Point};
use lagrangian_models::brick_rod::BrickRodParams;

/// One point of the sweep with its profile.
struct Job {
    kind: Kind,
    thrust: f64,
    distance: f64,
    input: BangCoastBang<2>,
}

/// The feasible points of the default sweep with `points` thrusts per distance.
fn jobs(p: &BrickRodParams, points: usize) -> Vec<Job> {
    let thrusts = thrust_sweep::log_space(0.05, 5.0, points);
    let mut jobs = Vec::new();
    for distance in [2.0, 5.0, 10.0] {
        for &thrust in &thrusts {
            for kind in [Kind::SwingFree, Kind::BangCoastBang] {
                if let Ok(input) = thrust_sweep::profile(p, kind, thrust, distance) {
                    jobs.push(Job {
                        kind,
                        thrust,
                        distance,
                        input,
                    });
                }
            }
        }
    }
    jobs
}

/// The figures of [`thrust_sweep::fly`] from the hand-written loop: the
/// same samples (every `OUTPUT_DT` to the maneuver end plus `OBSERVE`), the
/// same accumulation.
fn hand_fly(rod: &Rod, job: &Job) -> Point {
    let end = job.input.end();
    let phases = phases(&job.input, end + OBSERVE);
    let angle = |y: &[f64; 6]| y[1].abs().max(y[2].abs());
    let (mut peak, mut residual, mut integral) = (0.0_f64, 0.0_f64, 0.0);
    let mut previous: Option<(f64, f64)> = None;
    let mut final_x = f64::NAN;
    hand_loop_sampled(rod, &phases, OUTPUT_DT, |t, y| {
        peak = peak.max(angle(y));
        if t >= end {
            if previous.is_none() {
                final_x = y[0];
            }
            residual = residual.max(angle(y));
            if let Some((t0, v0)) = previous {
                integral += 0.5 * (v0 + y[3]) * (t - t0);
            }
            previous = Some((t, y[3]));
        }
    });
    Point {
        distance: job.distance,
        thrust: job.thrust,
        kind: job.kind,
        burn: job.input.burn(),
        coast: job.input.coast(),
        maneuver_end: end,
        peak_angle: peak,
        residual_swing: residual,
        drift_velocity: integral / OBSERVE,
        final_x,
    }
}

fn runtime_fly(p: &BrickRodParams, job: &Job) -> Point {
    thrust_sweep::fly(p, job.kind, job.thrust, job.distance, &job.input).expect("the point flies")
}

fn run_all(which: &str, p: &BrickRodParams, rod: &Rod, jobs: &[Job]) {
    for job in jobs {
        match which {
            "runtime" => {
                black_box(runtime_fly(black_box(p), job));
            }
            "hand" => {
                black_box(hand_fly(black_box(rod), job));
            }
            _ => {}
        }
    }
}

fn median(mut x: Vec<f64>) -> f64 {
    x.sort_by(f64::total_cmp);
    x[x.len() / 2]
}

fn main() {
    let mut args = std::env::args().skip(1);
    let which = args.next().unwrap_or_else(|| "time".into());
    let points: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(40);
    let rounds: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(5);
    let p = BrickRodParams::default();
    let rod = Rod::new(&p);
    let jobs = jobs(&p, points);
    if which != "time" {
        run_all(&which, &p, &rod, &jobs);
        return;
    }
    // The two give the same figures: DOPRI5 at the same tolerances on the
    // same phases, interpolated at the same times, but not the same steps
    // (the runtime's first step of each phase, its W in the error norm), so
    // they differ by the global error, which grows with the swing: each
    // figure is compared relative to the run's peak angle (or, for the
    // drift, its final ẋ scale 1 m/s), within 1e-6.
    let mut worst = [0.0_f64; 3];
    for job in &jobs {
        let (a, b) = (runtime_fly(&p, job), hand_fly(&rod, job));
        let scale = a.peak_angle.max(1e-3);
        for (w, d) in worst.iter_mut().zip([
            (a.residual_swing - b.residual_swing).abs() / scale,
            (a.peak_angle - b.peak_angle).abs() / scale,
            (a.drift_velocity - b.drift_velocity).abs(),
        ]) {
            *w = w.max(d);
        }
    }
    println!(
        "{} simulations; max |Δ| runtime − hand relative to the peak angle: residual swing {:e}, \
         peak angle {:e}; drift velocity {:e} m/s",
        jobs.len(),
        worst[0],
        worst[1],
        worst[2]
    );
    assert!(
        worst.iter().all(|&w| w < 1e-6),
        "the runtime and the hand loop disagree: {worst:?}"
    );
    let (mut rt, mut hand) = (Vec::new(), Vec::new());
    for round in 0..rounds {
        let start = Instant::now();
        run_all("runtime", &p, &rod, &jobs);
        let r = jobs.len() as f64 / start.elapsed().as_secs_f64();
        let start = Instant::now();
        run_all("hand", &p, &rod, &jobs);
        let h = jobs.len() as f64 / start.elapsed().as_secs_f64();
        println!(
            "round {round}: runtime {r:.1} simulations/s, hand loop {h:.1} simulations/s, \
             hand ÷ runtime {:.3}",
            h / r
        );
        rt.push(r);
        hand.push(h);
    }
    let ratios: Vec<f64> = rt.iter().zip(&hand).map(|(r, h)| h / r).collect();
    println!(
        "median: runtime {:.1} simulations/s per core, hand loop {:.1}, hand ÷ runtime {:.3} \
         (median of the rounds' ratios)",
        median(rt),
        median(hand),
        median(ratios)
    );
}
