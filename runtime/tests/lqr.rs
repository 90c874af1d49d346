//! The Riccati solver and the LQR controller (`lagrangian_runtime::lqr`):
//! closed forms, residuals, closed-loop eigenvalues, every error, and an
//! inverted pendulum balanced by the controller as an `Input`.

use lagrangian_runtime::integrate::Solver;
use lagrangian_runtime::lqr::{Lqr, LqrError, RESIDUAL_TOLERANCE, solve_care};
use lagrangian_runtime::test_systems::Pendulum;
use nalgebra::{DMatrix, SVector};

fn m(rows: usize, cols: usize, entries: &[f64]) -> DMatrix<f64> {
    DMatrix::from_row_slice(rows, cols, entries)
}

fn double_integrator() -> (DMatrix<f64>, DMatrix<f64>) {
    (m(2, 2, &[0.0, 1.0, 0.0, 0.0]), m(2, 1, &[0.0, 1.0]))
}

// Q = I, R = 1: X = [√3, 1; 1, √3], K = [1, √3], closed-loop poles
// (−√3 ± i)/2.
#[test]
fn double_integrator_gain_matches_its_closed_form() {
    let (a, b) = double_integrator();
    let care = solve_care(&a, &b, &DMatrix::identity(2, 2), &DMatrix::identity(1, 1)).unwrap();
    let s3 = 3f64.sqrt();
    println!(
        "K = {}, residual {:e}, {} iterations",
        care.gain, care.residual, care.iterations
    );
    assert!((&care.gain - m(1, 2, &[1.0, s3])).amax() < 1e-13);
    assert!((&care.x - m(2, 2, &[s3, 1.0, 1.0, s3])).amax() < 1e-13);
    assert!(care.residual < 1e-15);
    for l in &care.closed_loop_eigenvalues {
        assert!(
            (l.re + s3 / 2.0).abs() < 1e-12 && (l.im.abs() - 0.5).abs() < 1e-12,
            "{l}"
        );
    }
}

// The scalar equation 2 a x − x² b²/r + q = 0 has the stabilizing root
// x = r (a + √(a² + b² q / r)) / b², for stable and unstable a alike.
#[test]
fn scalar_riccati_matches_its_root() {
    for (a, b, q, r) in [
        (1.0, 1.0, 1.0, 1.0),
        (-2.0, 0.5, 3.0, 0.1),
        (5.0, 2.0, 0.0, 4.0),
    ] {
        let care = solve_care(
            &m(1, 1, &[a]),
            &m(1, 1, &[b]),
            &m(1, 1, &[q]),
            &m(1, 1, &[r]),
        )
        .unwrap();
        let x: f64 = r * (a + (a * a + b * b * q / r).sqrt()) / (b * b);
        assert!(
            (care.x[(0, 0)] - x).abs() < 1e-12 * x.abs().max(1.0),
            "{a} {b} {q} {r}"
        );
    }
}

/// A deterministic stream of numbers in [-1, 1).
fn numbers(seed: u64) -> impl FnMut() -> f64 {
    let mut x = seed;
    move || {
        x = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = x;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

// Random (A, B) with n = 2 … 8 states and 1 … 3 inputs (generically
// controllable), Q = CᵀC + I/10, R = DᵀD + I: the residual is within
// RESIDUAL_TOLERANCE (the solver checks it) and, recomputed here, within
// 1e-10; X is symmetric positive definite; A − BK is stable.
#[test]
fn random_systems_have_small_residuals_and_stable_closed_loops() {
    let mut rnd = numbers(7);
    let mut worst: f64 = 0.0;
    for case in 0..60 {
        let n = 2 + case % 7;
        let k = 1 + case % 3;
        let a = DMatrix::from_fn(n, n, |_, _| 2.0 * rnd());
        let b = DMatrix::from_fn(n, k, |_, _| rnd());
        let c = DMatrix::from_fn(n, n, |_, _| rnd());
        let d = DMatrix::from_fn(k, k, |_, _| rnd());
        let q = c.transpose() * &c + DMatrix::identity(n, n) * 0.1;
        let r = d.transpose() * &d + DMatrix::identity(k, k);
        let care = solve_care(&a, &b, &q, &r).unwrap();
        let g = &b * r.clone().try_inverse().unwrap() * b.transpose();
        let x = &care.x;
        let res = (a.transpose() * x + x * &a - x * &g * x + &q).norm()
            / (a.transpose() * x).norm().max(1.0);
        worst = worst.max(res);
        assert!(care.residual <= RESIDUAL_TOLERANCE);
        assert!(res < 1e-10, "case {case}: residual {res:e}");
        assert!(x.clone().symmetric_eigenvalues().min() > 0.0);
        assert!(care.closed_loop_eigenvalues.iter().all(|l| l.re < 0.0));
        let closed = &a - &b * &care.gain;
        assert!(closed.complex_eigenvalues().iter().all(|l| l.re < 0.0));
    }
    println!("worst recomputed residual {worst:e}");
}

#[test]
fn r_not_positive_definite_is_an_error() {
    let (a, b) = double_integrator();
    for r in [0.0, -1.0] {
        let e = solve_care(&a, &b, &DMatrix::identity(2, 2), &m(1, 1, &[r])).unwrap_err();
        assert!(matches!(e, LqrError::RNotPositiveDefinite { .. }), "{e}");
    }
    let b2 = m(2, 2, &[0.0, 0.0, 1.0, 1.0]);
    let asym = m(2, 2, &[1.0, 0.5, 0.0, 1.0]);
    let e = solve_care(&a, &b2, &DMatrix::identity(2, 2), &asym).unwrap_err();
    println!("{e}");
    assert!(matches!(e, LqrError::RNotPositiveDefinite { .. }));
}

#[test]
fn q_not_positive_semidefinite_is_an_error() {
    let (a, b) = double_integrator();
    let e = solve_care(
        &a,
        &b,
        &m(2, 2, &[1.0, 0.0, 0.0, -1.0]),
        &DMatrix::identity(1, 1),
    )
    .unwrap_err();
    println!("{e}");
    assert!(matches!(e, LqrError::QNotPositiveSemidefinite { .. }));
}

// A = diag(1, −1), B = (0, 1): the unstable mode λ = 1 is not reached by u.
#[test]
fn unstabilizable_pair_is_an_error_naming_the_mode() {
    let a = m(2, 2, &[1.0, 0.0, 0.0, -1.0]);
    let b = m(2, 1, &[0.0, 1.0]);
    let e = solve_care(&a, &b, &DMatrix::identity(2, 2), &DMatrix::identity(1, 1)).unwrap_err();
    println!("{e}");
    match e {
        LqrError::Unstabilizable { re, im, sigma } => {
            assert!((re - 1.0).abs() < 1e-12 && im == 0.0 && sigma < 1e-12);
        }
        other => panic!("unexpected {other}"),
    }
    // A stable uncontrollable mode is fine: A = diag(−1, 1), B = (0, 1).
    let a = m(2, 2, &[-1.0, 0.0, 0.0, 1.0]);
    assert!(solve_care(&a, &b, &DMatrix::identity(2, 2), &DMatrix::identity(1, 1)).is_ok());
}

// The undamped oscillator with Q = 0: stabilizable, but its modes ±i are
// invisible to the cost, so the Hamiltonian has eigenvalues ±i and there is
// no stabilizing solution (X = 0 only keeps the oscillation).
#[test]
fn no_stabilizing_solution_is_an_error() {
    let a = m(2, 2, &[0.0, 1.0, -1.0, 0.0]);
    let b = m(2, 1, &[0.0, 1.0]);
    let e = solve_care(&a, &b, &DMatrix::zeros(2, 2), &DMatrix::identity(1, 1)).unwrap_err();
    println!("{e}");
    assert!(matches!(e, LqrError::NoStabilizingSolution { .. }), "{e}");
}

#[test]
fn non_finite_and_misshapen_inputs_are_errors() {
    let (a, b) = double_integrator();
    let mut bad = a.clone();
    bad[(0, 1)] = f64::NAN;
    let e = solve_care(&bad, &b, &DMatrix::identity(2, 2), &DMatrix::identity(1, 1)).unwrap_err();
    assert_eq!(e, LqrError::NonFinite { what: "A" });
    let e = solve_care(&a, &b, &DMatrix::identity(3, 3), &DMatrix::identity(1, 1)).unwrap_err();
    assert!(matches!(e, LqrError::Shape { what: "Q", .. }), "{e}");
    let p = Pendulum {
        mass: 1.0,
        length: 1.0,
        gravity: 9.81,
    };
    let e = Lqr::design(
        &p,
        0.0,
        SVector::<f64, 1>::new(f64::INFINITY),
        SVector::zeros(),
        SVector::zeros(),
        &DMatrix::identity(2, 2),
        &DMatrix::identity(1, 1),
    )
    .unwrap_err();
    assert_eq!(e, LqrError::NonFinite { what: "q0" });
}

// The pendulum inverted (θ = π) and balanced by LQR through its torque,
// from 0.3 rad off upright: the linearization of any `System` (here by
// finite differences), the controller as the runtime's `Input`, DOPRI5. The
// angle returns to π within 1e-6 rad by t = 10 s and never overshoots past
// the start.
#[test]
fn lqr_balances_an_inverted_pendulum() {
    let p = Pendulum {
        mass: 1.0,
        length: 1.0,
        gravity: 9.81,
    };
    let pi = std::f64::consts::PI;
    let up = SVector::<f64, 1>::new(pi);
    let lqr = Lqr::design(
        &p,
        0.0,
        up,
        SVector::zeros(),
        SVector::zeros(),
        &DMatrix::identity(2, 2),
        &DMatrix::identity(1, 1),
    )
    .unwrap();
    println!("K = {}", lqr.gain());
    // Open loop: A = [0 1; g/l 0], B = [0; 1/(m l²)]; closed form
    // K = [g/l + √((g/l)² + 1), √(2 K₀ + 1)] for Q = I, R = 1, m = l = 1.
    let k0 = 9.81 + (9.81f64 * 9.81 + 1.0).sqrt();
    assert!((lqr.gain()[(0, 0)] - k0).abs() < 1e-6 * k0);
    assert!((lqr.gain()[(0, 1)] - (2.0 * k0 + 1.0).sqrt()).abs() < 1e-6 * k0);
    let (samples, _) = Solver::builder()
        .dopri5(1e-10, 1e-12)
        .t_span(0.0, 10.0)
        .output_dt(0.01)
        .build()
        .unwrap()
        .solve_collect(&p, &lqr, up - SVector::from([0.3]), SVector::zeros())
        .unwrap();
    let end = samples.last().unwrap();
    println!("θ − π at 10 s: {:e}", end.q[0] - pi);
    assert!((end.q[0] - pi).abs() < 1e-6 && end.v[0].abs() < 1e-5);
    assert!(samples.iter().all(|s| (s.q[0] - pi).abs() <= 0.3 + 1e-12));
}
