//! The N-link pendulum (indexed syntax, the declaration of
//! `tests/n_pendulum.rs`) for N = 2, 3, 5, 10, 20: generated
//! `mass_matrix_and_forcing`, `mass_matrix` + `forcing` and `accelerations`
//! against the hand-written closed form of `lagrangian_bench::npendulum_closed`
//! (M + f, and q̈ by nalgebra's Cholesky), measured in the same run.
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
use lagrangian::System;
use lagrangian::lagrangian;
use lagrangian::nalgebra::{SMatrix, SVector};
use lagrangian_bench::npendulum_closed::ClosedPendulum;

/// States evaluated per iteration.
const STATES: usize = 8;
/// Agreement required of generated and closed form, relative to the largest
/// entry of each of M, f and q̈.
const TOL: f64 = 1e-9;

/// Stamps out one N-link pendulum, the declaration of `tests/n_pendulum.rs`.
#[rustfmt::skip] // rustfmt re-indents an attribute inside a macro on every run.
macro_rules! n_pendulum {
    ($name:ident, $n:literal) => {
        /// An N-link planar pendulum of point masses `m[i]` on massless rods
        /// `l[i]`, angles from the downward vertical.
        #[lagrangian(
            const N = $n,
            coordinates(theta[N]),
            let p = scan(0..N, [0.0, 0.0, 0.0], |prev, i| {
                prev + l[i] * [theta[i].sin(), -theta[i].cos(), 0.0]
            }),
            kinetic = sum(0..N, |i| 0.5 * m[i] * dt(p[i]).norm_squared()),
            potential = sum(0..N, |i| m[i] * g * p[i][1]),
        )]
        pub struct $name {
            pub m: [f64; $n],
            pub l: [f64; $n],
            pub g: f64,
        }

        impl From<ClosedPendulum<$n>> for $name {
            fn from(p: ClosedPendulum<$n>) -> Self {
                $name { m: p.m, l: p.l, g: p.g }
            }
        }
    };
}

n_pendulum!(Pendulum2, 2);
n_pendulum!(Pendulum3, 3);
n_pendulum!(Pendulum5, 5);
n_pendulum!(Pendulum10, 10);
n_pendulum!(Pendulum20, 20);

struct SplitMix64(u64);

impl SplitMix64 {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

type State<const N: usize> = (SVector<f64, N>, SVector<f64, N>);

/// Parameters and states in the ranges of the anchors' `test_state`:
/// m ∈ [0.5, 2], l ∈ [0.5, 1.5], g = 9.81, θ ∈ [−π, π], θ̇ ∈ [−2, 2].
fn setup<const N: usize>() -> (ClosedPendulum<N>, Vec<State<N>>) {
    let mut rng = SplitMix64(0x5EED + N as u64);
    let params = ClosedPendulum {
        m: std::array::from_fn(|_| rng.uniform(0.5, 2.0)),
        l: std::array::from_fn(|_| rng.uniform(0.5, 1.5)),
        g: 9.81,
    };
    let pi = std::f64::consts::PI;
    let states = (0..STATES)
        .map(|_| {
            (
                SVector::from_fn(|_, _| rng.uniform(-pi, pi)),
                SVector::from_fn(|_, _| rng.uniform(-2.0, 2.0)),
            )
        })
        .collect();
    (params, states)
}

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
    let (closed, states) = setup::<N>();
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
    group.finish();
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
