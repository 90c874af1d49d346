//! Runs one brick-rod evaluator a given number of times over the benchmark
//! states, for instruction counting under `valgrind --tool=callgrind`
//! (counts are repeatable on a noisy machine, unlike times):
//!
//! ```sh
//! cargo build --release -p lagrangian-bench --bin instructions
//! valgrind --tool=callgrind --callgrind-out-file=/dev/null \
//!     target/release/instructions generated 100000
//! ```
//!
//! `BENCHMARKS.md` gives the script that subtracts a zero-iteration run.

use std::hint::black_box;

use lagrangian::System;
use lagrangian::models::brick_rod::{BrickRodParams, BrickRods, HandWritten, hand_written};
use lagrangian_bench::brick_rod_states;

fn main() {
    let mut args = std::env::args().skip(1);
    let which = args.next().unwrap_or_else(|| "generated".into());
    let iterations: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(1000);
    let p = BrickRodParams::default();
    let generated = BrickRods::from(p);
    let hand = HandWritten(p);
    let states = brick_rod_states(64);
    let mut acc = 0.0;
    for i in 0..iterations {
        let (q, v, u) = &states[i % states.len()];
        let (q, v, u) = (black_box(q), black_box(v), black_box(u));
        acc += match which.as_str() {
            "generated" => {
                let m = black_box(&generated).mass_matrix(0.0, q);
                let f = black_box(&generated).forcing(0.0, q, v, u);
                m[(0, 1)] + f[0]
            }
            "hand" => {
                let m = hand_written::mass_matrix(black_box(&p), q);
                let f = hand_written::forcing(black_box(&p), q, v, u);
                m[(0, 1)] + f[0]
            }
            "generated-combined" => {
                let (m, f) = black_box(&generated).mass_matrix_and_forcing(0.0, q, v, u);
                m[(0, 1)] + f[0]
            }
            "hand-combined" => {
                let (m, f) = hand_written::mass_matrix_and_forcing(black_box(&p), q, v, u);
                m[(0, 1)] + f[0]
            }
            "generated-accelerations" => black_box(&generated)
                .accelerations(0.0, q, v, u)
                .map_or(0.0, |a| a[0]),
            "hand-accelerations" => black_box(&hand)
                .accelerations(0.0, q, v, u)
                .map_or(0.0, |a| a[0]),
            other => {
                eprintln!("unknown evaluator `{other}`");
                std::process::exit(2);
            }
        };
    }
    println!("{acc}");
}
