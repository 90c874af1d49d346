//! The flexible brick-rod's 20 s run against the number of assumed modes:
//! steps, rejected steps, right-hand-side evaluations (and Radau5's
//! Jacobians and LU decompositions) and the median wall time of several runs,
//! for DOPRI5 and Radau IIA 5 (which uses the declaration's symbolic
//! Jacobians).
//!
//! The run: aluminium rods of the default geometry (`brick-rod.md`: l = 1 m,
//! r = 0.025 m, brick 2 kg; rod mass ρπr²l = 5.30 kg), at rest, the
//! swing-free profile of 5 N per thruster and 2 m planned on the rigid model
//! with the same rod mass (as `examples/scenarios/flexible-aluminium.toml`),
//! sampled every 0.01 s into a sink that keeps nothing.
//!
//! Each row also gives ω_max, the fastest mode of the linearization at rest
//! (the runtime's modal analysis of the whole model, brick and rod angles
//! free): an explicit method's step is bounded by about 3.3/ω_max.
//!
//! `cargo run --release -p lagrangian-bench --bin flexible -- [RUNS] [RTOL] [N_MAX] [METHODS]`
//! (default 3 runs, rtol 1e-8, atol rtol/100, N = 1 … 6, `dopri5,radau5`).
//! A run that exhausts the step budget of [`MAX_STEPS`] steps is reported
//! with the time it reached instead of a wall time (no extrapolation).

use std::hint::black_box;
use std::time::Instant;

use lagrangian::nalgebra::SVector;
use lagrangian::runtime::input::{BangCoastBang, SwingFree};
use lagrangian::runtime::integrate::{Method, Solver, Stats};
use lagrangian::runtime::linearize::linearize;
use lagrangian::runtime::{Sample, System};
use lagrangian_models::brick_rod::{BrickRodParams, BrickRods};
use lagrangian_models::flexible::{
    FlexibleBrickRods1, FlexibleBrickRods2, FlexibleBrickRods3, FlexibleBrickRods4,
    FlexibleBrickRods5, FlexibleBrickRods6, FlexibleParams, Material,
};

/// The step budget of one run (accepted plus rejected steps).
const MAX_STEPS: u64 = 5_000_000;

/// Statistics, median wall time (s) and the time reached when the budget ran
/// out.
type Outcome = (Stats, f64, Option<f64>);

fn run<S, const D: usize>(
    p: FlexibleParams,
    input: &BangCoastBang<2>,
    method: Method,
    runs: usize,
) -> (Outcome, f64)
where
    S: System<D, 2> + From<FlexibleParams>,
{
    let solver = Solver::builder()
        .method(method)
        .t_span(0.0, 20.0)
        .output_dt(0.01)
        .max_steps(MAX_STEPS)
        .build()
        .expect("valid settings");
    let system = S::from(p);
    let zero = SVector::<f64, D>::zeros();
    let omega_max = linearize(&system, 0.0, &zero, &zero, &Default::default())
        .and_then(|l| l.modes())
        .map_or(f64::NAN, |m| {
            m.modes.iter().map(|m| m.omega).fold(0.0, f64::max)
        });
    let mut stats = Stats::default();
    let mut reached = None;
    let mut times = Vec::new();
    for _ in 0..runs {
        let start = Instant::now();
        let result = solver.solve(&system, input, zero, zero, |s: &Sample<D>| {
            black_box(s);
            Ok::<(), std::convert::Infallible>(())
        });
        times.push(start.elapsed().as_secs_f64());
        match result {
            Ok(s) => stats = s,
            Err(e) => {
                // Out of steps: one run says how far it got.
                stats = *e.stats;
                reached = Some(e.error.time().unwrap_or(f64::NAN));
                break;
            }
        }
    }
    times.sort_by(f64::total_cmp);
    ((stats, times[times.len() / 2], reached), omega_max)
}

fn main() {
    let mut args = std::env::args().skip(1);
    let runs: usize = args.next().map_or(3, |a| a.parse().expect("RUNS"));
    let rtol: f64 = args.next().map_or(1e-8, |a| a.parse().expect("RTOL"));
    let n_max: usize = args.next().map_or(6, |a| a.parse().expect("N_MAX"));
    let methods = args.next().unwrap_or_else(|| "dopri5,radau5".into());
    let atol = rtol * 1e-2;
    let p = FlexibleParams::from_rigid(&BrickRodParams::default(), Material::Aluminium);
    let profile = SwingFree::builder::<3>(5.0)
        .distance(2.0)
        .build(&BrickRods::from(p.rigid(0.3)))
        .expect("a feasible profile");
    let input = *profile.profile();
    println!(
        "flexible brick-rod, aluminium, swing-free 5 N / 2 m, 20 s, rtol {rtol:e} atol {atol:e}, \
         median of {runs} runs"
    );
    println!(
        "| N | coordinates | ω_max [rad/s] | method | steps | rejected | evaluations | Jacobians | LUs | wall time |"
    );
    println!("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |");
    for n in 1..=n_max {
        for (name, method) in [
            ("DOPRI5", Method::dopri5(rtol, atol)),
            ("Radau5", Method::radau5(rtol, atol)),
        ] {
            if !methods.contains(&name.to_lowercase()) {
                continue;
            }
            let ((stats, time, reached), omega_max) = match n {
                1 => run::<FlexibleBrickRods1, 5>(p, &input, method, runs),
                2 => run::<FlexibleBrickRods2, 7>(p, &input, method, runs),
                3 => run::<FlexibleBrickRods3, 9>(p, &input, method, runs),
                4 => run::<FlexibleBrickRods4, 11>(p, &input, method, runs),
                5 => run::<FlexibleBrickRods5, 13>(p, &input, method, runs),
                _ => run::<FlexibleBrickRods6, 15>(p, &input, method, runs),
            };
            let time = match reached {
                None => format!("{time:.3} s"),
                Some(t) => format!("budget of {MAX_STEPS} steps out at t = {t:.3} s ({time:.1} s)"),
            };
            println!(
                "| {n} | {} | {omega_max:.4e} | {name} | {} | {} | {} | {} | {} | {time} |",
                3 + 2 * n,
                stats.steps,
                stats.rejected_steps,
                stats.rhs_evaluations,
                stats.jacobians,
                stats.lu_decompositions,
            );
        }
    }
}
