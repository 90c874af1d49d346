//! The systems of the "More examples": double pendulum, cart-pole and
//! elastic pendulum, against analytic results (their equations of motion are
//! checked against hand derivations in tests/textbook_*.rs).

use lagrangian_models::double_pendulum;

use lagrangian_models::cart_pole;

use lagrangian_models::elastic_pendulum;

use lagrangian::nalgebra::{SVector, Vector2};
use lagrangian::runtime::{integrate::Solver, linearize};

/// DOPRI5 at rtol 1e-10 over 100 s of chaotic motion: the local errors are
/// not symplectic, so the energy error accumulates, but stays far below the
/// bound (measured 2.0e-7 J of E0 = 16.02 J, 1.3e-8 relative).
const DOPRI5_ENERGY_BOUND: f64 = 1e-6;
/// Gauss–Legendre at dt = 5e-3: symplectic, so the energy error oscillates
/// without drift at O(dt⁴); bounded over the whole run by this, and no larger
/// in the second half than in the first (no drift); measured 1.7e-5 J.
const GAUSS_ENERGY_BOUND: f64 = 1e-4;

#[test]
fn double_pendulum_keeps_its_energy_for_100_s() {
    let dopri =
        double_pendulum::energy_kept(Solver::builder().dopri5(1e-10, 1e-12), 100.0).unwrap();
    println!(
        "DOPRI5 rtol 1e-10: max|E − E0| = {:.3e} J of |E0| = {:.3} J, {} steps",
        dopri.max_error, dopri.e0, dopri.stats.steps
    );
    assert!(
        dopri.max_error < DOPRI5_ENERGY_BOUND,
        "{:e}",
        dopri.max_error
    );

    let gl = double_pendulum::energy_kept(Solver::builder().gauss_legendre(5e-3), 100.0).unwrap();
    let gl_half =
        double_pendulum::energy_kept(Solver::builder().gauss_legendre(5e-3), 50.0).unwrap();
    println!(
        "Gauss–Legendre dt 5e-3: max|E − E0| = {:.3e} J over 100 s, {:.3e} J over the first 50 s",
        gl.max_error, gl_half.max_error
    );
    assert!(gl.max_error < GAUSS_ENERGY_BOUND, "{:e}", gl.max_error);
    // Bounded, not drifting: doubling the run at most doubles the worst error
    // seen (a secular drift would grow it steadily).
    assert!(
        gl.max_error < 2.0 * gl_half.max_error,
        "{:e} vs {:e}",
        gl.max_error,
        gl_half.max_error
    );
}

#[test]
fn cart_pole_push_conserves_momentum_and_balances_energy() {
    let s = cart_pole::CartPole::default();
    let r = cart_pole::run(&s).unwrap();
    println!("{r:?}");
    // x is cyclic: p_x = ∫ force dt exactly, once the push ends.
    assert!(r.momentum_error < 1e-9, "{:e}", r.momentum_error);
    assert!(
        r.energy_balance < 1e-8 * r.energy_change,
        "{:e}",
        r.energy_balance
    );
    // The centre of mass moves at impulse / (mc + mp) after the push.
    let v_com = cart_pole::PUSH * cart_pole::PUSH_TIME / (s.mc + s.mp);
    let x_com_end = v_com * (cart_pole::T_END - cart_pole::PUSH_TIME / 2.0);
    // x differs from the centre of mass by mp l sin θ / (mc + mp) ≤ 0.185 m.
    assert!((r.final_x - x_com_end).abs() < s.mp * s.l / (s.mc + s.mp) + 1e-9);
}

#[test]
fn cart_pole_hanging_frequency_matches_closed_form() {
    // Linearized about the hanging pole: ω² = g (mc + mp) / (mc l).
    let s = cart_pole::CartPole::default();
    let lin = linearize::linearize(
        &s,
        0.0,
        &Vector2::zeros(),
        &Vector2::zeros(),
        &SVector::zeros(),
    )
    .unwrap();
    let modes = lin.modes().unwrap();
    let omega = modes.oscillatory().next().unwrap().omega;
    let expected = (s.g * (s.mc + s.mp) / (s.mc * s.l)).sqrt();
    let err = (omega / expected - 1.0).abs();
    println!("cart-pole ω = {omega}, closed form {expected}, rel. err {err:e}");
    assert!(err < 1e-13, "{err:e}");
    assert_eq!(modes.rigid().count(), 1);
}

#[test]
fn elastic_pendulum_frequencies_match_closed_form() {
    // Not at the resonance, so the two frequencies are distinct.
    let s = elastic_pendulum::ElasticPendulum {
        m: 0.7,
        k: 30.0,
        r0: 0.9,
        g: 9.81,
    };
    let r_eq = s.r0 + s.m * s.g / s.k;
    let q_eq = Vector2::new(r_eq, 0.0);
    let ss = linearize::linearize(
        &s,
        0.0,
        &q_eq,
        &Vector2::zeros(),
        &SVector::<f64, 0>::zeros(),
    )
    .unwrap();
    let mut omegas: Vec<f64> =
        ss.a.complex_eigenvalues()
            .iter()
            .filter(|z| z.im > 0.0)
            .map(|z| {
                assert!(z.re.abs() < 1e-12, "undamped: {z}");
                z.im
            })
            .collect();
    omegas.sort_by(f64::total_cmp);
    let pendulum = (s.g / r_eq).sqrt();
    let spring = (s.k / s.m).sqrt();
    let (ep, es) = (
        (omegas[0] / pendulum - 1.0).abs(),
        (omegas[1] / spring - 1.0).abs(),
    );
    println!(
        "elastic pendulum ω = {omegas:?}, closed form pendulum {pendulum}, spring {spring}, \
         rel. err {ep:e}, {es:e}"
    );
    assert_eq!(omegas.len(), 2);
    assert!(ep < 1e-12 && es < 1e-12, "{ep:e} {es:e}");
}

#[test]
fn elastic_pendulum_at_one_to_two_exchanges_energy() {
    let s = elastic_pendulum::ElasticPendulum::resonant();
    let rows = elastic_pendulum::exchange(&s, 0.05, 0.01, 60.0).unwrap();
    let first_swing = rows[0].2 / (rows[0].1 + rows[0].2);
    let max_swing = rows
        .iter()
        .map(|&(_, a, b)| b / (a + b))
        .fold(0.0_f64, f64::max);
    println!("swing fraction {first_swing:.2e} at t = 0, up to {max_swing:.3}");
    assert!(first_swing < 0.01);
    assert!(max_swing > 0.5, "{max_swing}");
}
