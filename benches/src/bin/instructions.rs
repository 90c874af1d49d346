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
//! `hand-combined`, `generated-accelerations`, `hand-accelerations`,
//! `generated-accelerations-and-forces`, over the 64 states of
//! `brick_rod_states`; `hand-closed-rhs`, the closed-form right-hand side of
//! the hand-written loop, and `generated-accelerations-equal`, the generated
//! `accelerations` on the same states with both thrusts the first one, as
//! that closed form assumes; `generated-accelerations-and-forces-prepared`
//! and `generated-prepared-equal`, what the integrators call, reading the
//! values `prepared_values` computed once, on the states of the one and the
//! other; `generated-deferred-equal`, the prepared call without its test
//! (`accelerations_and_forces_deferred`, what DOPRI5's stages call), on the
//! equal-thrust states; `closed-form-rod-accelerations-and-forces`, the hand-written
//! closed form with two thrusts and Q and no checks (`ClosedFormRod`), on
//! the equal-thrust states; `generated-call`, `hand-call`,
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
//! `benches/integrator.rs` by the runtime's `Solver` (a count per run),
//! `hand-loop-dopri5-20s` the same simulation by the hand-written loop of
//! `lagrangian_bench::hand_dopri5`, and `runtime-closed-rhs-dopri5-20s` the
//! runtime's `Solver` on that hand-written closed form (`ClosedFormRod`),
//! which splits the gap between the other two into the runtime's part and
//! the generated right-hand side's.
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
    let rod = lagrangian_bench::hand_dopri5::Rod::new(&p);
    let closed_form = lagrangian_bench::hand_dopri5::ClosedFormRod::new(&p);
    let states: Vec<_> = brick_rod_states(64)
        .into_iter()
        .map(|(q, v, u)| {
            // Equal thrusts where the hand-written closed form is compared,
            // which assumes them.
            let u = if which == "hand-closed-rhs"
                || which == "generated-deferred-equal"
                || which == "closed-form-rod-accelerations-and-forces"
                || which == "generated-accelerations-equal"
                || which == "generated-prepared-equal"
            {
                V2::new(u[0], u[0])
            } else {
                u
            };
            (q, v, u)
        })
        .collect();
    // Once, as the integrators do per run.
    let prepared = generated.prepared_values();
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
            "generated-accelerations" | "generated-accelerations-equal" => {
                black_box(black_box(&generated).accelerations(0.0, q, v, u).ok());
            }
            "hand-accelerations" => {
                black_box(black_box(&hand).accelerations(0.0, q, v, u).ok());
            }
            "generated-accelerations-and-forces" => {
                black_box(
                    black_box(&generated)
                        .accelerations_and_forces(0.0, q, v, u)
                        .ok(),
                );
            }
            // What the integrators call: q̈ and Q reading the prepared
            // values (with equal thrusts, beside `hand-closed-rhs`).
            "generated-accelerations-and-forces-prepared" | "generated-prepared-equal" => {
                black_box(
                    black_box(&generated)
                        .accelerations_and_forces_prepared(black_box(&prepared), 0.0, q, v, u)
                        .ok(),
                );
            }
            // The closed-form right-hand side of the hand-written loop
            // (`hand_dopri5::Rod::rhs`, both thrusts the state's first input,
            // as in `benches/integrator.rs`): q̇ and q̈.
            "hand-closed-rhs" => {
                let y = [q[0], q[1], q[2], v[0], v[1], v[2]];
                black_box(black_box(&rod).rhs(u[0], black_box(&y)));
            }
            // The generated prepared call without its one test (of the
            // pivot and q̈), as DOPRI5 calls it: what the test costs.
            "generated-deferred-equal" => {
                black_box(black_box(&generated).accelerations_and_forces_deferred(
                    black_box(&prepared),
                    0.0,
                    q,
                    v,
                    u,
                ));
            }
            // The same closed form with two thrusts and Q, as the
            // integrators' `System` (`ClosedFormRod`), without checks: the
            // generated prepared call less its tests and its shape.
            "closed-form-rod-accelerations-and-forces" => {
                black_box(
                    black_box(&closed_form)
                        .accelerations_and_forces(0.0, q, v, u)
                        .ok(),
                );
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
/// runtime's `Solver` on `system` (the generated `BrickRods`, or the
/// hand-written closed form `ClosedFormRod`).
fn integrator_runs<S: System<3, 2>>(system: S, runs: usize) {
    use lagrangian::runtime::input::BangCoastBang;
    use lagrangian::runtime::integrate::{Output, Solver};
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

/// `runs` runs of the same simulation by the hand-written DOPRI5 loop with
/// the hand-written closed-form right-hand side (`lagrangian_bench::hand_dopri5`).
fn hand_loop_runs(runs: usize) {
    use lagrangian::runtime::input::BangCoastBang;
    use lagrangian_bench::hand_dopri5::{Rod, hand_loop, phases};
    let profile = BangCoastBang::<2>::new(1.0, 1.0, 3.0)
        .and_then(|p| p.starting_at(0.5))
        .expect("valid profile");
    let phases = phases(&profile, 20.0);
    let rod = Rod::new(&BrickRodParams::default());
    for _ in 0..runs {
        black_box(hand_loop(black_box(&rod), &phases));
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
        integrator_runs(BrickRods::from(BrickRodParams::default()), iterations);
    } else if which == "runtime-closed-rhs-dopri5-20s" {
        let system = lagrangian_bench::hand_dopri5::ClosedFormRod::new(&BrickRodParams::default());
        integrator_runs(system, iterations);
    } else if which == "hand-loop-dopri5-20s" {
        hand_loop_runs(iterations);
    } else if let Some(rest) = which.strip_prefix("npendulum10-") {
        npendulum::<10, Pendulum10>(rest, iterations);
    } else if let Some(rest) = which.strip_prefix("npendulum20-") {
        npendulum::<20, Pendulum20>(rest, iterations);
    } else {
        brick_rod(&which, iterations);
    }
}
