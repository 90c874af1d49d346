//! Runs one evaluator a given number of times over fixed benchmark states,
//! for instruction counting under `valgrind --tool=callgrind` (counts are
//! repeatable on a noisy machine, unlike times):
//!
//! ```sh
//! cargo build --release -p lagrangian-bench --bin instructions
//! valgrind --tool=callgrind --callgrind-out-file=/dev/null \
//!     target/release/instructions generated 100000
//! ```
//!
//! Evaluators: the brick-rod ones (`generated`, `hand`, `generated-combined`,
//! `hand-combined`, `generated-accelerations`, `hand-accelerations`, over the
//! 64 states of `brick_rod_states`; `generated-call`, `hand-call`,
//! `generated-combined-call` and `hand-combined-call` are the M + f ones
//! behind a call that is never inlined) and, for the N-link pendulum at N = 10
//! and 20 (`npendulum10-…`, `npendulum20-…`, over the 8 states of
//! `npendulum_systems::setup`, as `benches/npendulum.rs`):
//! `-generated-combined` (`mass_matrix_and_forcing`), `-generated-separate`
//! (`mass_matrix` then `forcing`), `-generated-accelerations`, `-closed` (the
//! closed-form M + f) and `-closed-accelerations` (closed-form q̈ by
//! Cholesky).
//!
//! `integrator-dopri5-20s` runs the whole 20 s DOPRI5 brick-rod simulation of
//! `benches/integrator.rs` by the runtime's `Solver` (a count per run).
//!
//! Every output (whole M, f and q̈) goes through `black_box`, so the optimizer
//! cannot drop the entries nobody reads once an evaluator is inlined.
//! `benches/instructions.sh` subtracts a zero-iteration run.

use std::hint::black_box;

use lagrangian::nalgebra::{SMatrix, SVector};
use lagrangian::runtime::System;
use lagrangian_models::brick_rod::{BrickRodParams, BrickRods, HandWritten, hand_written};

type V3 = SVector<f64, 3>;
type V2 = SVector<f64, 2>;
use lagrangian_bench::brick_rod_states;
use lagrangian_bench::npendulum_closed::ClosedPendulum;
use lagrangian_bench::npendulum_systems::{Pendulum10, Pendulum20, setup};

/// States of the N-link pendulum cycled through, as in `benches/npendulum.rs`.
const PENDULUM_STATES: usize = 8;

fn brick_rod(which: &str, iterations: usize) {
    let p = BrickRodParams::default();
    let generated = BrickRods::from(p);
    let hand = HandWritten(p);
    let states = brick_rod_states(64);
    for i in 0..iterations {
        let (q, v, u) = &states[i % states.len()];
        let (q, v, u) = (black_box(q), black_box(v), black_box(u));
        match which {
            "generated" => {
                let m = black_box(&generated).mass_matrix(0.0, q);
                let f = black_box(&generated).forcing(0.0, q, v, u);
                black_box((m, f));
            }
            "hand" => {
                let m = hand_written::mass_matrix(black_box(&p), q);
                let f = hand_written::forcing(black_box(&p), q, v, u);
                black_box((m, f));
            }
            "generated-combined" => {
                black_box(black_box(&generated).mass_matrix_and_forcing(0.0, q, v, u));
            }
            "hand-combined" => {
                black_box(hand_written::mass_matrix_and_forcing(
                    black_box(&p),
                    q,
                    v,
                    u,
                ));
            }
            "generated-accelerations" => {
                black_box(black_box(&generated).accelerations(0.0, q, v, u).ok());
            }
            "hand-accelerations" => {
                black_box(black_box(&hand).accelerations(0.0, q, v, u).ok());
            }
            // The same evaluators behind a call the optimizer cannot inline,
            // so both sides get the same calling code around them.
            "generated-call" => {
                black_box(separate_generated(&generated, q, v, u));
            }
            "hand-call" => {
                black_box(separate_hand(&p, q, v, u));
            }
            "generated-combined-call" => {
                black_box(combined_generated(&generated, q, v, u));
            }
            "hand-combined-call" => {
                black_box(combined_hand(&p, q, v, u));
            }
            other => unknown(other),
        }
    }
}

type Mf = (SMatrix<f64, 3, 3>, SVector<f64, 3>);

#[inline(never)]
fn separate_generated(s: &BrickRods, q: &V3, v: &V3, u: &V2) -> Mf {
    (s.mass_matrix(0.0, q), s.forcing(0.0, q, v, u))
}

#[inline(never)]
fn separate_hand(p: &BrickRodParams, q: &V3, v: &V3, u: &V2) -> Mf {
    (
        hand_written::mass_matrix(p, q),
        hand_written::forcing(p, q, v, u),
    )
}

#[inline(never)]
fn combined_generated(s: &BrickRods, q: &V3, v: &V3, u: &V2) -> Mf {
    s.mass_matrix_and_forcing(0.0, q, v, u)
}

#[inline(never)]
fn combined_hand(p: &BrickRodParams, q: &V3, v: &V3, u: &V2) -> Mf {
    hand_written::mass_matrix_and_forcing(p, q, v, u)
}

fn npendulum<const N: usize, S: System<N, 0> + From<ClosedPendulum<N>>>(
    which: &str,
    iterations: usize,
) {
    let (closed, states) = setup::<N>(PENDULUM_STATES);
    let generated = S::from(closed);
    let u = SVector::<f64, 0>::zeros();
    for i in 0..iterations {
        let (q, v) = &states[i % states.len()];
        let (q, v, u) = (black_box(q), black_box(v), black_box(&u));
        match which {
            "generated-combined" => {
                black_box(black_box(&generated).mass_matrix_and_forcing(0.0, q, v, u));
            }
            "generated-separate" => {
                let m = black_box(&generated).mass_matrix(0.0, q);
                let f = black_box(&generated).forcing(0.0, q, v, u);
                black_box((m, f));
            }
            "generated-accelerations" => {
                black_box(black_box(&generated).accelerations(0.0, q, v, u).ok());
            }
            "closed" => {
                black_box(black_box(&closed).mass_matrix_and_forcing(q, v));
            }
            "closed-accelerations" => {
                black_box(black_box(&closed).accelerations(q, v));
            }
            other => unknown(other),
        }
    }
}

/// `runs` runs of the 20 s brick-rod simulation of `benches/integrator.rs`
/// (DOPRI5 at rtol 1e-10, atol 1e-12, bang-coast-bang thrust 1 N from
/// t = 0.5 s, burn 1 s, coast 3 s, from rest, output at `t_end` only), by the
/// runtime's `Solver` on the generated `BrickRods`.
fn integrator_runs(runs: usize) {
    use lagrangian::runtime::input::BangCoastBang;
    use lagrangian::runtime::integrate::{Output, Solver};
    let system = BrickRods::from(BrickRodParams::default());
    let input = BangCoastBang::<2>::new(1.0, 1.0, 3.0)
        .and_then(|p| p.starting_at(0.5))
        .expect("valid profile");
    let solver = Solver::builder()
        .dopri5(1e-10, 1e-12)
        .t_span(0.0, 20.0)
        .output(Output::Times(vec![20.0]))
        .build()
        .expect("valid solver");
    for _ in 0..runs {
        let mut last = V3::zeros();
        solver
            .solve(
                black_box(&system),
                &input,
                V3::zeros(),
                V3::zeros(),
                |s: &lagrangian::runtime::Sample<3>| {
                    last = s.q;
                    Ok::<(), std::convert::Infallible>(())
                },
            )
            .expect("runtime integrates");
        black_box(last);
    }
}

fn unknown(which: &str) -> ! {
    eprintln!("unknown evaluator `{which}`");
    std::process::exit(2);
}

fn main() {
    let mut args = std::env::args().skip(1);
    let which = args.next().unwrap_or_else(|| "generated".into());
    let iterations: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(1000);
    if which == "integrator-dopri5-20s" {
        integrator_runs(iterations);
    } else if let Some(rest) = which.strip_prefix("npendulum10-") {
        npendulum::<10, Pendulum10>(rest, iterations);
    } else if let Some(rest) = which.strip_prefix("npendulum20-") {
        npendulum::<20, Pendulum20>(rest, iterations);
    } else {
        brick_rod(&which, iterations);
    }
}
