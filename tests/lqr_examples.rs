//! The figures of the LQR examples, computed by the examples' own code
//! (`lagrangian_jobs::lqr_cart_pole`, `lagrangian_jobs::lqr_brick_rod`): the cart-pole balanced upright from a 0.3 rad tilt,
//! and the brick-rod's residual swing damped by LQR feedback on the
//! bang-coast-bang feed-forward.

mod support;

use lagrangian_jobs::lqr_brick_rod as brick_rod_example;
use lagrangian_jobs::lqr_cart_pole as cart_pole_example;

use lagrangian::nalgebra::{Complex, DMatrix};
use lagrangian::runtime::lqr::{Care, LqrError, RESIDUAL_TOLERANCE};
use lagrangian_models::brick_rod::BrickRodParams;
use lagrangian_models::cart_pole::CartPole;

/// Every closed-loop eigenvalue has Re λ at most this (1/s): the slowest
/// decays at least as e^(−t/5 s).
const DECAY_RATE: f64 = 0.2;

/// Checks a design from its X alone, not from what `solve_care` reports
/// (it refuses a residual above [`RESIDUAL_TOLERANCE`] itself, so checking
/// its own figure against that tolerance cannot fail): X is symmetric, the
/// Riccati residual recomputed here is at rounding level, K = R⁻¹ Bᵀ X, and
/// each reported eigenvalue of A − B K is one, found without an eigensolver
/// (the smallest singular value of A − B K − λ I), their sum the trace and
/// their product the determinant (by LU).
fn check_design(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    care: &Care,
) {
    let x = &care.x;
    let n = a.nrows();
    let asym = (x - x.transpose()).norm() / x.norm();
    let r_inv = r.clone().try_inverse().expect("R invertible");
    let xb = x * b;
    let xgx = &xb * &r_inv * xb.transpose();
    let atx = a.transpose() * x;
    let xa = x * a;
    let scale = atx.norm() + xa.norm() + xgx.norm() + q.norm();
    let residual = (&atx + &xa - &xgx + q).norm() / scale;
    let gain = &r_inv * b.transpose() * x;
    let gain_error = (&gain - &care.gain).norm() / gain.norm();
    let closed = a - b * &gain;
    let cl: DMatrix<Complex<f64>> = closed.map(|v| Complex::new(v, 0.0));
    let worst_singular = care
        .closed_loop_eigenvalues
        .iter()
        .map(|&l| {
            let shifted = &cl - DMatrix::from_diagonal_element(n, n, l);
            shifted.singular_values().min() / closed.norm()
        })
        .fold(0.0, f64::max);
    let sum: Complex<f64> = care.closed_loop_eigenvalues.iter().sum();
    let product: Complex<f64> = care.closed_loop_eigenvalues.iter().product();
    let det = closed.clone().lu().determinant();
    println!(
        "asymmetry {asym:e}, residual {residual:e}, gain {gain_error:e}, \
         smallest singular value {worst_singular:e}, trace {:e}, determinant {:e}",
        (sum - closed.trace()).norm() / closed.norm(),
        (product - det).norm() / det.abs()
    );
    assert_eq!(care.closed_loop_eigenvalues.len(), n);
    // Measured on both designs: X symmetric and K = R⁻¹ Bᵀ X to the bit,
    // the residual 1.7e-15 and 1.6e-15 (bounded at 1e-13, about 60×), the
    // singular values 0, the trace to 2.2e-16 and the determinant to 1.5e-14
    // and 3.4e-15 (bounded at 1e-12, about 70×).
    assert!(asym < 1e-13, "X asymmetric by {asym:e}");
    assert!(residual < 1e-13, "recomputed residual {residual:e}");
    assert!(
        gain_error < 1e-13,
        "K differs from R⁻¹ Bᵀ X by {gain_error:e}"
    );
    assert!(
        worst_singular < 1e-12,
        "not an eigenvalue: {worst_singular:e}"
    );
    assert!(
        (sum - closed.trace()).norm() < 1e-13 * closed.norm(),
        "{sum}"
    );
    assert!(
        (product - det).norm() < 1e-12 * det.abs(),
        "{product} against {det}"
    );
}

#[test]
fn cart_pole_settles_upright_with_a_checked_design() {
    use cart_pole_example::*;
    let f = run(&CartPole::default()).unwrap();
    println!("{f:?}");
    assert!(f.residual < RESIDUAL_TOLERANCE, "{:e}", f.residual);
    assert_eq!(f.eigenvalues.len(), 4);
    assert!(
        f.eigenvalues.iter().all(|l| l.re < -DECAY_RATE),
        "{:?}",
        f.eigenvalues
    );
    // The slowest closed-loop pole sets the settling: within 2 % of the tilt
    // and 1 cm of the start well before the end of the run, and at rest there.
    assert!(f.angle_settling < 0.5 * T_END, "{}", f.angle_settling);
    assert!(f.cart_settling < 0.5 * T_END, "{}", f.cart_settling);
    assert!(f.end.iter().all(|x| x.abs() < 1e-3), "{:?}", f.end);
    // The feedback never lets the pole lean further than it started.
    assert!(f.max_lean <= TILT + 1e-12, "{}", f.max_lean);
    // The design: the gain is the Riccati solution's, and the closed loop of
    // the linearization has exactly the eigenvalues reported.
    let lqr = design(&CartPole::default()).unwrap();
    let lin = lagrangian::runtime::linearize::linearize(
        &CartPole::default(),
        0.0,
        &upright(),
        &Default::default(),
        &Default::default(),
    )
    .unwrap();
    let q = DMatrix::from_diagonal(&lagrangian::nalgebra::DVector::from_vec(vec![
        1.0, 10.0, 1.0, 1.0,
    ]));
    check_design(&lin.a, &lin.b, &q, &DMatrix::identity(1, 1), lqr.care());
    let closed = &lin.a - &lin.b * lqr.gain();
    let mut mine: Vec<_> = closed.complex_eigenvalues().iter().copied().collect();
    let mut theirs = f.eigenvalues.clone();
    for v in [&mut mine, &mut theirs] {
        v.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
    }
    for (a, b) in mine.iter().zip(&theirs) {
        assert!((a - b).norm() < 1e-9, "{a} against {b}");
    }
}

/// The closed loop's residual swing (from `SETTLE` after the profile ends)
/// must be below the open loop's by this factor; measured 186× (1.08e-1 rad
/// against 5.8e-4 rad), so the bound holds with almost a factor 2 to spare.
const SWING_REDUCTION: f64 = 100.0;

#[test]
fn lqr_feedback_damps_the_brick_rods_residual_swing() {
    use brick_rod_example::*;
    let p = BrickRodParams::default();
    let f = run(&p).unwrap();
    println!(
        "open loop {:e} rad, with LQR {:e} rad ({}×), residual {:e}, peak feedback {} N, \
         final x {:?}, eigenvalues {:?}",
        f.open_loop_swing,
        f.closed_loop_swing,
        f.open_loop_swing / f.closed_loop_swing,
        f.residual,
        f.peak_feedback,
        f.final_x,
        f.eigenvalues
    );
    assert!(f.residual < RESIDUAL_TOLERANCE, "{:e}", f.residual);
    assert_eq!(f.eigenvalues.len(), 6);
    // The design, checked from its X (Q and R are the job's).
    let system = lagrangian_models::brick_rod::BrickRods::from(p);
    let tracking = brick_rod_example::tracking(&system, feed_forward(&p).unwrap()).unwrap();
    let z = Default::default();
    let lin = lagrangian::runtime::linearize::linearize(&system, 0.0, &z, &z, &Default::default())
        .unwrap();
    let q = DMatrix::from_diagonal(&lagrangian::nalgebra::DVector::from_vec(vec![
        10.0, 10.0, 10.0, 1.0, 1.0, 1.0,
    ]));
    check_design(
        &lin.a,
        &lin.b,
        &q,
        &DMatrix::identity(2, 2),
        tracking.lqr().care(),
    );
    assert_eq!(tracking.lqr().care().closed_loop_eigenvalues, f.eigenvalues);
    assert!(
        f.eigenvalues.iter().all(|l| l.re < 0.0),
        "{:?}",
        f.eigenvalues
    );
    // The default profile's burn is not a whole number of periods: the rods
    // keep swinging open loop.
    assert!(f.open_loop_swing > 1e-3, "{:e}", f.open_loop_swing);
    assert!(
        f.closed_loop_swing * SWING_REDUCTION < f.open_loop_swing,
        "{:e} against {:e}",
        f.closed_loop_swing,
        f.open_loop_swing
    );
    // The feedback corrects; it does not take over: below the feed-forward.
    assert!(f.peak_feedback < lagrangian_jobs::brick_rod::DEFAULT_THRUST);
    // Both runs move the brick the profile's distance; with the feedback it
    // ends there (to the decay of the slowest pole over the remaining time).
    let distance = lagrangian_jobs::brick_rod::DEFAULT_DISTANCE;
    assert!((f.final_x.1 - distance).abs() < 1e-2, "{:?}", f.final_x);

    let png = support::temp_path("lqr-brick-rod", "png");
    let svg = support::temp_path("lqr-brick-rod", "svg");
    let _cleanup = support::Cleanup(vec![png.clone(), svg.clone()]);
    plot(&f, &png, &svg).unwrap();
    let bytes = std::fs::read(&png).unwrap();
    assert!(bytes.starts_with(b"\x89PNG"), "not a PNG");
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.contains("with LQR") && text.contains("open loop"));
}

// Bad input on a real system: weights that leave the undamped swing unseen,
// a pair with the thrusters cut off, non-finite settings.
#[test]
fn bad_brick_rod_designs_are_errors_that_say_which() {
    use lagrangian::runtime::lqr::{Lqr, solve_care};
    let system = lagrangian_models::brick_rod::BrickRods::from(BrickRodParams::default());
    let z = Default::default();
    let r = DMatrix::identity(2, 2);
    // Q weighs the brick only: the rods' undamped swing (eigenvalues ±iω of
    // A) is invisible to the cost, so the Hamiltonian has eigenvalues on the
    // imaginary axis and no stabilizing solution exists.
    let mut q_brick = DMatrix::zeros(6, 6);
    q_brick[(0, 0)] = 1.0;
    q_brick[(3, 3)] = 1.0;
    let e = Lqr::design(&system, 0.0, z, z, Default::default(), &q_brick, &r).unwrap_err();
    assert!(matches!(e, LqrError::NoStabilizingSolution { .. }), "{e}");
    // Without thrust the rigid mode (λ = 0) and the swing (λ = ±iω) cannot
    // be controlled: the error names the mode.
    let lin = lagrangian::runtime::linearize::linearize(&system, 0.0, &z, &z, &Default::default())
        .unwrap();
    let q = DMatrix::identity(6, 6);
    let e = solve_care(&lin.a, &(&lin.b * 0.0), &q, &r).unwrap_err();
    let LqrError::Unstabilizable { re, .. } = e else {
        panic!("{e}")
    };
    assert!(re.abs() < 1e-9, "{e}");
    // Non-finite settings.
    let e = Lqr::design(&system, f64::NAN, z, z, Default::default(), &q, &r).unwrap_err();
    assert_eq!(e, LqrError::NonFinite { what: "t" });
    let e = Lqr::design(
        &system,
        0.0,
        z,
        z,
        Default::default(),
        &q,
        &(&r * f64::INFINITY),
    )
    .unwrap_err();
    assert_eq!(e, LqrError::NonFinite { what: "R" });
}
