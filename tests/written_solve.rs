//! The generated `accelerations`, whose solve of M q̈ = f is written out for
//! each system (`lagrangian_engine::solve`), against the runtime's
//! `solve_spd` of the same M and f: the same solutions to rounding, and the
//! same error for a singular, indefinite or non-finite M or f. Also that
//! `mass_matrix` and `forcing` give the bits of `mass_matrix_and_forcing`,
//! and `accelerations_and_forces` those of `accelerations` and
//! `generalized_forces` (and their errors).

mod support;

use lagrangian::lagrangian;
use lagrangian::nalgebra::{SMatrix, SVector};
use lagrangian::runtime::{MassMatrixError, System, solve_spd};
use lagrangian_models::brick_rod::BrickRods;
use lagrangian_models::n_pendulum::{Pendulum3, Pendulum20};
use support::SplitMix64;

/// A point in the plane in polar coordinates, with a radial thrust: M =
/// diag(m, m r²) is singular at r = 0, and a NaN or infinite m or thrust makes
/// M or f non-finite.
#[lagrangian(
    coordinates(r, phi),
    inputs(push),
    kinetic = 0.5 * m * (dt(r).powi(2) + r.powi(2) * dt(phi).powi(2)),
    potential = 0.5 * k * r.powi(2),
    forces = [push, 0.0],
)]
struct Polar {
    m: f64,
    k: f64,
}

/// Twelve forced oscillators: M = diag(m) is laid out sparse (only its
/// diagonal is written, `expand/mass.rs`), so the merged program of
/// `accelerations_and_forces` holds M's 12 entries, then f, then Q.
#[lagrangian(
    const N = 12,
    coordinates(th[N]),
    inputs(push[N]),
    kinetic = sum(0..N, |i| 0.5 * m[i] * dt(th[i]).powi(2)),
    potential = sum(0..N, |i| 0.5 * k[i] * th[i].powi(2)),
    forces = push,
)]
struct Forced {
    m: [f64; 12],
    k: [f64; 12],
}

/// The residual of a backward-stable solve: |M a − f| within 1e-13 of
/// |M| |a| + |f| per row (a few n·u, u = 1.1e-16, for n ≤ 20).
fn assert_solves<const N: usize>(m: &SMatrix<f64, N, N>, f: &SVector<f64, N>, a: &SVector<f64, N>) {
    for i in 0..N {
        let r: f64 = (0..N).map(|j| m[(i, j)] * a[j]).sum::<f64>() - f[i];
        let scale: f64 = (0..N).map(|j| (m[(i, j)] * a[j]).abs()).sum::<f64>() + f[i].abs();
        assert!(
            r.abs() <= 1e-13 * scale,
            "row {i}: residual {r:e}, scale {scale:e}"
        );
    }
}

/// At random states: the written-out solve and `solve_spd` both solve
/// M q̈ = f to the residual bound above; and `mass_matrix` and `forcing` give
/// the bits of `mass_matrix_and_forcing`, since they (and the M and f that
/// `accelerations` solves) are cut from its one program (`Program::restrict`;
/// a lone `sin` or `cos` stands where that program calls `sin_cos`, and glibc
/// computes both the same way).
fn check<const N: usize, const K: usize, S: System<N, K>>(
    s: &S,
    rng: &mut SplitMix64,
    states: usize,
) {
    let bits = |x: &[f64]| x.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    for _ in 0..states {
        let q = rng.vector::<N>(-3.0, 3.0);
        let v = rng.vector::<N>(-2.0, 2.0);
        let u = rng.vector::<K>(-5.0, 5.0);
        let t = rng.uniform(0.0, 10.0);
        let (m, f) = s.mass_matrix_and_forcing(t, &q, &v, &u);
        let a = s.accelerations(t, &q, &v, &u).expect("positive definite");
        let b = solve_spd(m, f).expect("positive definite");
        assert_solves(&m, &f, &a);
        assert_solves(&m, &f, &b);
        assert_eq!(
            bits(s.mass_matrix(t, &q).as_slice()),
            bits(m.as_slice()),
            "M at q = {q:?}"
        );
        assert_eq!(
            bits(s.forcing(t, &q, &v, &u).as_slice()),
            bits(f.as_slice()),
            "f at q = {q:?}"
        );
        // q̈ and Q from the one merged program: the bits of the two calls.
        let (a2, forces) = s
            .accelerations_and_forces(t, &q, &v, &u)
            .expect("positive definite");
        assert_eq!(bits(a2.as_slice()), bits(a.as_slice()), "q̈ at q = {q:?}");
        assert_eq!(
            bits(forces.as_slice()),
            bits(s.generalized_forces(t, &q, &v, &u).as_slice()),
            "Q at q = {q:?}"
        );
    }
}

#[test]
fn the_written_out_solve_and_the_m_f_functions_agree_at_random_states() {
    let mut rng = SplitMix64(20261213);
    check(&BrickRods::default(), &mut rng, 200);
    check(&Polar { m: 2.0, k: 3.0 }, &mut rng, 200);
    let mut p3 = Pendulum3 {
        m: [1.0, 0.5, 2.0],
        l: [1.0, 0.7, 0.4],
        g: 9.81,
    };
    check(&p3, &mut rng, 200);
    p3.m = [1e-3, 1e3, 1.0];
    check(&p3, &mut rng, 200);
    let p20 = Pendulum20 {
        m: std::array::from_fn(|i| 0.5 + 0.1 * i as f64),
        l: std::array::from_fn(|i| 1.0 - 0.02 * i as f64),
        g: 9.81,
    };
    check(&p20, &mut rng, 50);
    let forced = Forced {
        m: std::array::from_fn(|i| 0.5 + 0.25 * i as f64),
        k: std::array::from_fn(|i| 2.0 + i as f64),
    };
    check(&forced, &mut rng, 100);
}

/// The error of the generated `accelerations` is the one `solve_spd` gives
/// for the same M and f.
fn same_error(s: &Polar, q: [f64; 2], v: [f64; 2], push: f64) -> MassMatrixError {
    let (q, v, u) = (SVector::from(q), SVector::from(v), SVector::from([push]));
    let (m, f) = s.mass_matrix_and_forcing(0.0, &q, &v, &u);
    let expected = solve_spd(m, f).expect_err("the case is meant to fail");
    let got = s
        .accelerations(0.0, &q, &v, &u)
        .expect_err("solve_spd failed");
    assert_eq!(got, expected, "q = {q:?}, push = {push}, m = {}", s.m);
    assert_eq!(
        s.accelerations_and_forces(0.0, &q, &v, &u),
        Err(expected),
        "accelerations_and_forces at q = {q:?}"
    );
    got
}

#[test]
fn failures_are_the_errors_solve_spd_gives() {
    let s = Polar { m: 2.0, k: 3.0 };
    // Singular at the origin, and indefinite for a negative mass.
    assert_eq!(
        same_error(&s, [0.0, 1.0], [1.0, 1.0], 0.0),
        MassMatrixError::NotPositiveDefinite
    );
    assert_eq!(
        same_error(&Polar { m: -1.0, k: 3.0 }, [1.0, 1.0], [1.0, 1.0], 0.0),
        MassMatrixError::NotPositiveDefinite
    );
    // A non-finite mass: on the diagonal as NaN, +inf and -inf.
    for m in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        assert_eq!(
            same_error(&Polar { m, k: 3.0 }, [1.0, 1.0], [1.0, 1.0], 0.0),
            MassMatrixError::NonFinite
        );
    }
    // A non-finite thrust: M is fine, f is not.
    for push in [f64::NAN, f64::INFINITY] {
        assert_eq!(
            same_error(&s, [1.0, 1.0], [1.0, 1.0], push),
            MassMatrixError::NonFinite
        );
    }
    // A non-finite state.
    assert_eq!(
        same_error(&s, [f64::NAN, 1.0], [1.0, 1.0], 0.0),
        MassMatrixError::NonFinite
    );
    // Finite M and f whose solution overflows: at r = 1e-160, M_φφ = m r² is
    // subnormal (positive, so the pivot passes) and f_φ = −2 m r ṙ φ̇ = −4e-10,
    // so q̈_φ = −2e310 is infinite.
    assert_eq!(
        same_error(&s, [1e-160, 1.0], [1e150, 1.0], 0.0),
        MassMatrixError::NotPositiveDefinite
    );
}
