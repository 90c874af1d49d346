//! The 3D rigid bodies' generated `mass_matrix_and_forcing` (and
//! `accelerations`) at the fixed test states of the SymPy anchors
//! (`benches/anchors_3d.sh` times SymPy-Kane's C at the same states), and the
//! heavy top's against its closed form written by hand
//! (`lagrangian_bench::three_d::top_closed_form`), in the same run. One call
//! per iteration; every input and output goes through `black_box`.
//!
//! `cargo bench -p lagrangian-bench --bench three_d -- --warm-up-time 1 --measurement-time 4`

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use lagrangian::nalgebra::SVector;
use lagrangian::runtime::System;
use lagrangian_bench::three_d::*;

fn bench(c: &mut Criterion) {
    let (top, ts) = top_state();
    // The two must agree before either is timed: the closed form is the
    // textbook one, so this also checks the generated code (1e-12 of the
    // largest entry, round-off of a dozen operations on numbers of that size).
    let (mg, fg) = top.mass_matrix_and_forcing(0.0, &ts.q, &ts.v);
    let (mc, fc) = top_closed_form(&top, &ts.q, &ts.v);
    assert!((mg - mc).amax() <= 1e-12 * mc.amax() && (fg - fc).amax() <= 1e-12 * fc.amax());
    let mut group = c.benchmark_group("three_d_top_m_plus_f");
    group.bench_function("generated_combined", |b| {
        b.iter(|| {
            black_box(black_box(&top).mass_matrix_and_forcing(
                0.0,
                black_box(&ts.q),
                black_box(&ts.v),
            ))
        })
    });
    group.bench_function("closed_form", |b| {
        b.iter(|| {
            black_box(top_closed_form(
                black_box(&top),
                black_box(&ts.q),
                black_box(&ts.v),
            ))
        })
    });
    group.bench_function("generated_accelerations", |b| {
        b.iter(|| black_box(black_box(&top).accelerations(0.0, black_box(&ts.q), black_box(&ts.v))))
    });
    group.finish();

    let (quad, qs) = quadrotor_state();
    let u = quadrotor_input();
    let mut group = c.benchmark_group("three_d_quadrotor_m_plus_f");
    group.bench_function("generated_combined", |b| {
        b.iter(|| {
            black_box(black_box(&quad).mass_matrix_and_forcing(
                0.0,
                black_box(&qs.q),
                black_box(&qs.v),
                black_box(&u),
            ))
        })
    });
    group.bench_function("generated_accelerations", |b| {
        b.iter(|| {
            black_box(black_box(&quad).accelerations(
                0.0,
                black_box(&qs.q),
                black_box(&qs.v),
                black_box(&u),
            ))
        })
    });
    group.finish();

    let (dp, ds) = double_pendulum_3d_state();
    let none = SVector::<f64, 0>::zeros();
    let mut group = c.benchmark_group("three_d_double_pendulum_3d_m_plus_f");
    group.bench_function("generated_combined", |b| {
        b.iter(|| {
            black_box(System::mass_matrix_and_forcing(
                black_box(&dp),
                0.0,
                black_box(&ds.q),
                black_box(&ds.v),
                &none,
            ))
        })
    });
    group.bench_function("generated_accelerations", |b| {
        b.iter(|| {
            black_box(System::accelerations(
                black_box(&dp),
                0.0,
                black_box(&ds.q),
                black_box(&ds.v),
                &none,
            ))
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
