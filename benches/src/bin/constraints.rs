//! The constraint benchmarks (BENCHMARKS.md, "Constraints"), one binary
//! printing medians so the ratios come from one run:
//!
//! ```sh
//! cargo run --release -p lagrangian-bench --bin constraints -- eval
//! cargo run --release -p lagrangian-bench --bin constraints -- runs
//! ```
//!
//! - `eval`: per evaluation, the four-bar's constrained q̈ and λ from the
//!   generated code (`FourBar::constrained_motion`: generated M, f, J, γ and
//!   the runtime's Schur complement) against the closed form written out by
//!   hand (`four_bar_closed`, the same solve) and against the Newton–Euler
//!   solve with pin forces (an 11 × 11 LU), over 64 assembled states;
//!   medians of 31 batches of 20,000 evaluations. All three are checked to
//!   agree before timing.
//! - `runs`: 10 s of the motor-driven four-bar, constraints with projection
//!   (DOPRI5 at several tolerances) against the penalty spring closing the
//!   loop (`FourBarPenalty`, several stiffnesses and tolerances): the error
//!   of the crank angle against a reference run (projected, rtol 1e-13)
//!   over the 200 samples, and the right-hand-side evaluations.
//! - `point`: q̈ and λ at the check state of `benches/constraints_sympy.py`.
//! - `generated N`, `closed N`, `newton-euler N`: N evaluations of one, for
//!   `valgrind --tool=callgrind` (instruction counts, repeatable under load).

use std::hint::black_box;
use std::time::Instant;

use lagrangian::nalgebra::{Vector1, Vector3};
use lagrangian::runtime::constraint::{
    Constrained, Projection, RunSettings, assemble, solve_projected,
};
use lagrangian::runtime::integrate::{Method, Solver};
use lagrangian_bench::four_bar_closed::FourBarClosed;
use lagrangian_models::linkages::{
    FourBar, FourBarPenalty, four_bar_motor, four_bar_newton_euler, four_bar_start,
};

type States = Vec<(Vector3<f64>, Vector3<f64>, f64)>;

fn states(p: &FourBar) -> States {
    (0..64)
        .map(|i| {
            let s = i as f64 / 64.0;
            let th1 = std::f64::consts::TAU * s - std::f64::consts::PI;
            let (q, v) = assemble(
                p,
                0.0,
                &Vector3::new(th1, 0.5, -1.8),
                &Vector3::new(3.0 * (1.0 - 2.0 * s), 0.0, 0.0),
                &[0],
                1e-13,
            )
            .expect("the crank-rocker assembles at every crank angle");
            (q, v, 4.0 * s - 2.0)
        })
        .collect()
}

fn run(which: &str, p: &FourBar, states: &States, n: usize) -> f64 {
    let closed = FourBarClosed(*p);
    let mut acc = 0.0;
    for i in 0..n {
        let (q, v, u) = &states[i % states.len()];
        let (q, v, u) = (black_box(q), black_box(v), black_box(*u));
        let (a, l) = match which {
            "generated" => {
                let m = p.constrained_motion(0.0, q, v, &Vector1::new(u)).unwrap();
                (m.accelerations, m.multipliers)
            }
            "closed" => {
                let m = closed.motion(q, v, u).unwrap();
                (m.accelerations, m.multipliers)
            }
            "newton-euler" => {
                let (a, fd) = four_bar_newton_euler(p, q, v, u).unwrap();
                (a, lagrangian::nalgebra::Vector2::new(-fd[0], -fd[1]))
            }
            other => panic!("unknown evaluator {other}"),
        };
        black_box((&a, &l));
        acc += a[0];
    }
    acc
}

fn check(p: &FourBar, states: &States) {
    let closed = FourBarClosed(*p);
    for (q, v, u) in states {
        let g = p.constrained_motion(0.0, q, v, &Vector1::new(*u)).unwrap();
        let c = closed.motion(q, v, *u).unwrap();
        let (a, fd) = four_bar_newton_euler(p, q, v, *u).unwrap();
        let scale = 1.0 + a.amax() + fd[0].abs() + fd[1].abs();
        assert!((g.accelerations - c.accelerations).amax() < 1e-11 * scale);
        assert!((g.multipliers - c.multipliers).amax() < 1e-11 * scale);
        assert!((g.accelerations - a).amax() < 1e-10 * scale);
    }
}

fn median(mut xs: Vec<f64>) -> f64 {
    xs.sort_by(f64::total_cmp);
    xs[xs.len() / 2]
}

fn eval() {
    let p = FourBar::default();
    let states = states(&p);
    check(&p, &states);
    let batch = 20_000;
    let names = ["generated", "closed", "newton-euler"];
    let mut times: Vec<Vec<f64>> = vec![Vec::new(); names.len()];
    // Interleaved batches, so load changes hit all three alike.
    for _ in 0..31 {
        for (k, name) in names.iter().enumerate() {
            let t = Instant::now();
            black_box(run(name, &p, &states, batch));
            times[k].push(t.elapsed().as_secs_f64() / batch as f64 * 1e9);
        }
    }
    let med: Vec<f64> = times.into_iter().map(median).collect();
    for (name, m) in names.iter().zip(&med) {
        println!(
            "{name:<14} {m:8.1} ns per q̈ and λ ({:.2}× generated)",
            m / med[0]
        );
    }
}

/// max |θ₁ − θ₁,ref| over the samples.
fn error(samples: &[f64], reference: &[f64]) -> f64 {
    samples
        .iter()
        .zip(reference)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max)
}

fn runs() {
    let p = FourBar::default();
    let (q0, v0) = four_bar_start(&p).unwrap();
    let (t_end, segment) = (10.0, 0.05);
    let projected = |rtol: f64| {
        let settings = RunSettings {
            method: Method::dopri5(rtol, rtol * 1e-2),
            t0: 0.0,
            t_end,
            segment,
            projection: Projection::default(),
        };
        let t = Instant::now();
        let run = solve_projected(&p, &four_bar_motor, q0, v0, &settings).unwrap();
        let th: Vec<f64> = run.rows.iter().map(|r| r.q[0]).collect();
        (th, run.stats.rhs_evaluations, t.elapsed().as_secs_f64())
    };
    let (reference, _, _) = projected(1e-13);
    println!("| model | tolerance | max error of θ₁ (rad) | right-hand sides |");
    println!("| --- | --- | --- | --- |");
    for rtol in [1e-5, 1e-6, 1e-7, 1e-8, 1e-9] {
        let (th, evals, secs) = projected(rtol);
        println!(
            "| constraints + projection | rtol {rtol:.0e} | {:.1e} | {evals} ({:.1} ms) |",
            error(&th, &reference),
            secs * 1e3
        );
    }
    for k in [1e5, 1e6, 1e7, 1e8] {
        for rtol in [1e-6, 1e-8] {
            let penalty = FourBarPenalty::new(&p, k);
            let solver = Solver::builder()
                .method(Method::dopri5(rtol, rtol * 1e-2))
                .t_span(0.0, t_end)
                .output_dt(segment)
                .max_steps(100_000_000)
                .build()
                .unwrap();
            let t = Instant::now();
            match solver.solve_collect(&penalty, &four_bar_motor, q0, v0) {
                Ok((samples, stats)) => {
                    let th: Vec<f64> = samples.iter().map(|s| s.q[0]).collect();
                    println!(
                        "| penalty k = {k:.0e} N/m | rtol {rtol:.0e} | {:.1e} | {} ({:.1} ms) |",
                        error(&th, &reference),
                        stats.rhs_evaluations,
                        t.elapsed().as_secs_f64() * 1e3
                    );
                }
                Err(e) => println!("| penalty k = {k:.0e} N/m | rtol {rtol:.0e} | failed: {e} | |"),
            }
        }
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    match args.get(1).map(String::as_str) {
        Some("eval") => eval(),
        Some("runs") => runs(),
        Some("point") => {
            // The check state of benches/constraints_sympy.py (not assembled:
            // q̈ and λ are defined at any state where J has full rank).
            let p = FourBar::default();
            let m = p
                .constrained_motion(
                    0.0,
                    &Vector3::new(0.3, 0.5, -1.8),
                    &Vector3::new(1.0, -0.5, 0.2),
                    &Vector1::new(1.5),
                )
                .unwrap();
            let (a, l) = (m.accelerations, m.multipliers);
            println!(
                "check q''= {:.15e} {:.15e} {:.15e} lam= {:.15e} {:.15e}",
                a[0], a[1], a[2], l[0], l[1]
            );
        }
        Some(which @ ("generated" | "closed" | "newton-euler")) => {
            let n: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(100_000);
            let p = FourBar::default();
            let states = states(&p);
            black_box(run(which, &p, &states, n));
        }
        _ => eprintln!(
            "usage: constraints eval | runs | point | generated N | closed N | newton-euler N"
        ),
    }
}
