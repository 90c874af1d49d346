//! The N-link pendulum (indexed syntax, the declaration of
//! `tests/n_pendulum.rs`, declared in `lagrangian_bench::npendulum_systems`)
//! for N = 2, 3, 5, 10, 20: generated
//! `mass_matrix_and_forcing`, `mass_matrix` + `forcing` and `accelerations`
//! against the hand-written closed form of `lagrangian_bench::npendulum_closed`
//! (M + f, and q̈ by nalgebra's Cholesky), measured in the same run.
//!
//! `generated_combined_call` and `generated_call` run the same evaluators
//! behind a call that is never inlined, writing through a reference, as the
//! anchors' C harness calls its evaluator.
//!
//! Each iteration evaluates `STATES` fixed states; divide the times by
//! `STATES` for one call. Every output (all of M, f and q̈) goes through
//! `black_box`, so the optimizer cannot drop the entries nobody reads once a
//! generated function is inlined. Before timing, the setup asserts that generated and
//! closed form agree to `TOL` (relative to the largest entry) at every
//! benched state, so the bench never times wrong code.
//!
//! `cargo bench -p lagrangian-bench --bench npendulum -- --warm-up-time 1 --measurement-time 3`

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use lagrangian::nalgebra::{SMatrix, SVector};
use lagrangian::runtime::System;
use lagrangian_bench::npendulum_closed::ClosedPendulum;
use lagrangian_bench::npendulum_systems::{
    Pendulum2, Pendulum3, Pendulum5, Pendulum10, Pendulum20, State, setup,
};

/// States evaluated per iteration.
const STATES: usize = 8;
/// Agreement required of generated and closed form, relative to the largest
/// entry of each of M, f and q̈.
const TOL: f64 = 1e-9;

/// max |a − b| / max |b| over the entries.
fn rel<const R: usize, const C: usize>(a: &SMatrix<f64, R, C>, b: &SMatrix<f64, R, C>) -> f64 {
    (a - b).amax() / b.amax()
}

/// Asserts generated and closed form agree at every state.
fn check<const N: usize, S: System<N, 0>>(
    name: &str,
    sys: &S,
    closed: &ClosedPendulum<N>,
    states: &[State<N>],
) {
    let u = SVector::<f64, 0>::zeros();
    let mut worst: f64 = 0.0;
    for (k, (q, v)) in states.iter().enumerate() {
        let (mc, fc) = closed.mass_matrix_and_forcing(q, v);
        let ac = closed
            .accelerations(q, v)
            .expect("closed-form M positive definite");
        let (mg, fg) = sys.mass_matrix_and_forcing(0.0, q, v, &u);
        let (ms, fs) = (sys.mass_matrix(0.0, q), sys.forcing(0.0, q, v, &u));
        let ag = sys
            .accelerations(0.0, q, v, &u)
            .expect("generated M positive definite");
        for (what, e) in [
            ("mass_matrix_and_forcing M", rel(&mg, &mc)),
            ("mass_matrix_and_forcing f", rel(&fg, &fc)),
            ("mass_matrix", rel(&ms, &mc)),
            ("forcing", rel(&fs, &fc)),
            ("accelerations", rel(&ag, &ac)),
        ] {
            assert!(
                e <= TOL,
                "{name}, state {k}: {what} differs from the closed form by {e:e} (relative)"
            );
            worst = worst.max(e);
        }
    }
    eprintln!(
        "{name}: generated agrees with the closed form to {worst:.1e} at the {} benched states",
        states.len()
    );
}

fn bench_n<const N: usize, S: System<N, 0> + From<ClosedPendulum<N>>>(
    c: &mut Criterion,
    name: &str,
) {
    let (closed, states) = setup::<N>(STATES);
    let generated = S::from(closed);
    check(name, &generated, &closed, &states);
    let u = SVector::<f64, 0>::zeros();

    let mut group = c.benchmark_group(format!("{name}_m_plus_f_x{STATES}"));
    group.bench_function("generated_combined", |b| {
        b.iter(|| {
            for (q, v) in &states {
                let (m, f) = black_box(&generated).mass_matrix_and_forcing(
                    0.0,
                    black_box(q),
                    black_box(v),
                    black_box(&u),
                );
                black_box((m, f));
            }
        })
    });
    group.bench_function("generated_separate", |b| {
        b.iter(|| {
            for (q, v) in &states {
                let g = black_box(&generated);
                let m = g.mass_matrix(0.0, black_box(q));
                let f = g.forcing(0.0, black_box(q), black_box(v), black_box(&u));
                black_box((m, f));
            }
        })
    });
    group.bench_function("closed_form", |b| {
        b.iter(|| {
            for (q, v) in &states {
                let (m, f) = black_box(&closed).mass_matrix_and_forcing(black_box(q), black_box(v));
                black_box((m, f));
            }
        })
    });
    // As the anchors' C harness runs its evaluator: a call that is never
    // inlined, writing M and f through a reference.
    let mut out = (SMatrix::<f64, N, N>::zeros(), SVector::<f64, N>::zeros());
    group.bench_function("generated_combined_call", |b| {
        b.iter(|| {
            for (q, v) in &states {
                combined_call(black_box(&generated), q, v, &u, &mut out);
                black_box(&out);
            }
        })
    });
    group.finish();

    let mut group = c.benchmark_group(format!("{name}_accelerations_x{STATES}"));
    group.bench_function("generated", |b| {
        b.iter(|| {
            for (q, v) in &states {
                let a = black_box(&generated)
                    .accelerations(0.0, black_box(q), black_box(v), black_box(&u))
                    .expect("positive definite");
                black_box(a);
            }
        })
    });
    group.bench_function("closed_form", |b| {
        b.iter(|| {
            for (q, v) in &states {
                let a = black_box(&closed)
                    .accelerations(black_box(q), black_box(v))
                    .expect("positive definite");
                black_box(a);
            }
        })
    });
    let mut out = SVector::<f64, N>::zeros();
    group.bench_function("generated_call", |b| {
        b.iter(|| {
            for (q, v) in &states {
                accelerations_call(black_box(&generated), q, v, &u, &mut out);
                black_box(&out);
            }
        })
    });
    group.finish();
}

/// `mass_matrix_and_forcing` behind a call the optimizer cannot inline.
#[inline(never)]
fn combined_call<const N: usize, S: System<N, 0>>(
    s: &S,
    q: &SVector<f64, N>,
    v: &SVector<f64, N>,
    u: &SVector<f64, 0>,
    out: &mut (SMatrix<f64, N, N>, SVector<f64, N>),
) {
    *out = s.mass_matrix_and_forcing(0.0, q, v, u);
}

/// `accelerations` behind a call the optimizer cannot inline.
#[inline(never)]
fn accelerations_call<const N: usize, S: System<N, 0>>(
    s: &S,
    q: &SVector<f64, N>,
    v: &SVector<f64, N>,
    u: &SVector<f64, 0>,
    out: &mut SVector<f64, N>,
) {
    *out = s.accelerations(0.0, q, v, u).expect("positive definite");
}

fn bench(c: &mut Criterion) {
    bench_n::<2, Pendulum2>(c, "npendulum_N2");
    bench_n::<3, Pendulum3>(c, "npendulum_N3");
    bench_n::<5, Pendulum5>(c, "npendulum_N5");
    bench_n::<10, Pendulum10>(c, "npendulum_N10");
    bench_n::<20, Pendulum20>(c, "npendulum_N20");
}

criterion_group!(benches, bench);
criterion_main!(benches);
