//! The planar N-link pendulum of point masses declared with the indexed
//! syntax (`coordinates(theta[N])`, `scan`, `sum`), for N = 2, 5, 10 and 20,
//! against the closed form of its equations written out in this test:
//!
//! M_ij = l_i l_j cos(θ_i − θ_j) S_max(i,j),
//! f_i = −Σ_j S_max(i,j) l_i l_j sin(θ_i − θ_j) θ̇_j² − g l_i S_i sin θ_i,
//!
//! with S_k = Σ_{j ≥ k} m_j the mass at and below joint k, θ_i absolute
//! angles from the downward vertical (the textbook result of writing the
//! bob positions p_k = Σ_{j ≤ k} l_j (sin θ_j, −cos θ_j) and collecting
//! T = ½ Σ_k m_k |ṗ_k|² pair by pair).
//!
//! Tolerance: `TOL` = 1e-12 relative to each entry's term scale, the sum of
//! the magnitudes of the terms that form it before they cancel: for M_ij,
//! l_i l_j S_max(i,j) (the engine expands cos(θ_i − θ_j) into
//! cos θ_i cos θ_j + sin θ_i sin θ_j, each bounded by 1); for f_i,
//! Σ_j S_max(i,j) l_i l_j (θ̇_j² + |θ̇_i θ̇_j|) + g l_i S_i, where the
//! |θ̇_i θ̇_j| terms are those of ∂L/∂θ_i and (∂p_i/∂q) q̇ that cancel in
//! Lagrange's form. Each entry is a sum of O(N) terms with a few roundings
//! of 1.1e-16 each, so the expected error is about N · 1e-16 of the scale
//! (2e-15 at N = 20); 1e-12 leaves more than two orders of magnitude of
//! margin, while a wrong term, coefficient or sign is an O(1/N) relative
//! error at least. The largest error seen at each N is printed
//! (`cargo test --test n_pendulum -- --nocapture`).

use lagrangian::nalgebra::{SMatrix, SVector};
use lagrangian_models::n_pendulum::{Pendulum2, Pendulum5, Pendulum10, Pendulum20};

mod support;
use support::SplitMix64;

const TOL: f64 = 1e-12;
const SAMPLES: usize = 200;

/// The closed form: (M, f) with the term scale of every entry.
struct Closed<const N: usize> {
    m: SMatrix<f64, N, N>,
    m_scale: SMatrix<f64, N, N>,
    f: SVector<f64, N>,
    f_scale: SVector<f64, N>,
}

fn closed_form<const N: usize>(
    m: &[f64; N],
    l: &[f64; N],
    g: f64,
    q: &SVector<f64, N>,
    v: &SVector<f64, N>,
) -> Closed<N> {
    // S_k = Σ_{j ≥ k} m_j.
    let s: [f64; N] = std::array::from_fn(|k| m[k..].iter().sum());
    let mm = SMatrix::from_fn(|i, j| l[i] * l[j] * (q[i] - q[j]).cos() * s[i.max(j)]);
    let m_scale = SMatrix::from_fn(|i, j| l[i] * l[j] * s[i.max(j)]);
    let f = SVector::from_fn(|i, _| {
        let coriolis: f64 = (0..N)
            .map(|j| s[i.max(j)] * l[i] * l[j] * (q[i] - q[j]).sin() * v[j] * v[j])
            .sum();
        -coriolis - g * l[i] * s[i] * q[i].sin()
    });
    let f_scale = SVector::from_fn(|i, _| {
        let terms: f64 = (0..N)
            .map(|j| s[i.max(j)] * l[i] * l[j] * (v[j] * v[j] + (v[i] * v[j]).abs()))
            .sum();
        terms + g * l[i] * s[i]
    });
    Closed {
        m: mm,
        m_scale,
        f,
        f_scale,
    }
}

/// Checks `mass_matrix` and `forcing` of an N-link pendulum against the
/// closed form at random states; returns the largest relative error.
fn check<const N: usize>(
    seed: u64,
    make: impl Fn(
        [f64; N],
        [f64; N],
        f64,
    ) -> Box<
        dyn Fn(&SVector<f64, N>, &SVector<f64, N>) -> (SMatrix<f64, N, N>, SVector<f64, N>),
    >,
) -> f64 {
    let mut rng = SplitMix64(seed);
    let mut worst: f64 = 0.0;
    for case in 0..SAMPLES {
        let m: [f64; N] = std::array::from_fn(|_| rng.uniform(0.5, 2.0));
        let l: [f64; N] = std::array::from_fn(|_| rng.uniform(0.5, 1.5));
        let g = rng.uniform(5.0, 15.0);
        let q = SVector::<f64, N>::from_fn(|_, _| {
            rng.uniform(-std::f64::consts::PI, std::f64::consts::PI)
        });
        let v = SVector::<f64, N>::from_fn(|_, _| rng.uniform(-2.0, 2.0));
        let (got_m, got_f) = make(m, l, g)(&q, &v);
        let want = closed_form(&m, &l, g, &q, &v);
        for i in 0..N {
            for j in 0..N {
                let rel = (got_m[(i, j)] - want.m[(i, j)]).abs() / want.m_scale[(i, j)];
                assert!(
                    rel <= TOL,
                    "N = {N}, case {case}: M[{i}][{j}] = {:e} vs closed form {:e} (relative {rel:e})",
                    got_m[(i, j)],
                    want.m[(i, j)]
                );
                worst = worst.max(rel);
            }
            let rel = (got_f[i] - want.f[i]).abs() / want.f_scale[i];
            assert!(
                rel <= TOL,
                "N = {N}, case {case}: f[{i}] = {:e} vs closed form {:e} (relative {rel:e})",
                got_f[i],
                want.f[i]
            );
            worst = worst.max(rel);
        }
    }
    println!("N = {N}: largest relative error {worst:e} over {SAMPLES} states");
    worst
}

macro_rules! case {
    ($test:ident, $name:ident, $n:literal, $seed:literal) => {
        #[test]
        fn $test() {
            assert_eq!($name::COORDINATES.len(), $n);
            assert_eq!($name::COORDINATES[0], "theta[0]");
            check::<$n>($seed, |m, l, g| {
                let sys = $name { m, l, g };
                Box::new(move |q, v| sys.mass_matrix_and_forcing(0.0, q, v))
            });
        }
    };
}

case!(two_links, Pendulum2, 2, 2);
case!(five_links, Pendulum5, 5, 5);
case!(ten_links, Pendulum10, 10, 10);
case!(twenty_links, Pendulum20, 20, 20);

/// The accelerations solve M q̈ = f, and the pendulum hanging straight down
/// at rest stays there.
#[test]
fn hanging_at_rest_stays() {
    let sys = Pendulum5 {
        m: [1.0; 5],
        l: [0.5; 5],
        g: 9.81,
    };
    let z = SVector::<f64, 5>::zeros();
    let a = sys.accelerations(0.0, &z, &z).unwrap();
    assert_eq!(a, z);
    assert_eq!(Pendulum5::COORDINATES[4], "theta[4]");
}
