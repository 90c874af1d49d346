//! Generated brick-rod `mass_matrix` + `forcing` against the hand-written
//! functions of `brick-rod.md`, measured in the same run.
//!
//! Each iteration evaluates the 64 states of `brick_rod_states`; divide the
//! times by 64 for one call. Every output (all of M, f and q̈) goes through
//! `black_box`, so the optimizer cannot drop the entries nobody reads once an
//! evaluator is inlined.
//!
//! `cargo bench -p lagrangian-bench --bench brick_rod -- --warm-up-time 1 --measurement-time 3`

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use lagrangian::runtime::System;
use lagrangian_bench::brick_rod_states;
use lagrangian_models::brick_rod::{BrickRodParams, BrickRods, HandWritten, hand_written};

const STATES: usize = 64;

fn bench(c: &mut Criterion) {
    let p = BrickRodParams::default();
    let generated = BrickRods::from(p);
    let hand = HandWritten(p);
    let states = brick_rod_states(STATES);
    let mut group = c.benchmark_group("brick_rod_m_plus_f_x64");
    group.bench_function("generated", |b| {
        b.iter(|| {
            for (q, v, u) in &states {
                let g = black_box(&generated);
                let m = g.mass_matrix(0.0, black_box(q));
                let f = g.forcing(0.0, black_box(q), black_box(v), black_box(u));
                black_box((m, f));
            }
        })
    });
    group.bench_function("hand_written", |b| {
        b.iter(|| {
            for (q, v, u) in &states {
                let p = black_box(&p);
                let m = hand_written::mass_matrix(p, black_box(q));
                let f = hand_written::forcing(p, black_box(q), black_box(v), black_box(u));
                black_box((m, f));
            }
        })
    });
    group.bench_function("generated_combined", |b| {
        b.iter(|| {
            for (q, v, u) in &states {
                let (m, f) = black_box(&generated).mass_matrix_and_forcing(
                    0.0,
                    black_box(q),
                    black_box(v),
                    black_box(u),
                );
                black_box((m, f));
            }
        })
    });
    group.bench_function("hand_written_combined", |b| {
        b.iter(|| {
            for (q, v, u) in &states {
                let (m, f) = hand_written::mass_matrix_and_forcing(
                    black_box(&p),
                    black_box(q),
                    black_box(v),
                    black_box(u),
                );
                black_box((m, f));
            }
        })
    });
    group.finish();
    let mut group = c.benchmark_group("brick_rod_accelerations_x64");
    group.bench_function("generated", |b| {
        b.iter(|| {
            for (q, v, u) in &states {
                let a = black_box(&generated)
                    .accelerations(0.0, black_box(q), black_box(v), black_box(u))
                    .expect("positive definite");
                black_box(a);
            }
        })
    });
    group.bench_function("hand_written", |b| {
        b.iter(|| {
            for (q, v, u) in &states {
                let a = black_box(&hand)
                    .accelerations(0.0, black_box(q), black_box(v), black_box(u))
                    .expect("positive definite");
                black_box(a);
            }
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
