//! The 3D examples against analytic results: the heavy top (steady
//! precession at the closed-form rates, the small-nutation period,
//! conserved p_ψ, p_φ, E), the free body's intermediate-axis flip (period
//! against 4 K(k) / λ, growth against the linearized rate, L in space axes
//! and E conserved), the quadrotor with a tethered load (hover, momentum
//! against impulse, energy against work, the plot), and the 3D double
//! pendulum (energy, the planar double pendulum's frequencies).

use lagrangian::nalgebra::{SVector, Vector4};
use lagrangian_jobs::quadrotor;
use lagrangian_models::double_pendulum_3d::{self, DoublePendulum3d};
use lagrangian_models::free_body::{self, FreeBody};
use lagrangian_models::quadrotor::Quadrotor;
use lagrangian_models::top::{self, Top};

mod support;

/// DOPRI5 tolerance of the conservation runs: the drifts of conserved
/// quantities are the integrator's, so they are held to a few times it.
const RTOL: f64 = 1e-11;

#[test]
fn top_steady_precession_at_both_closed_form_rates() {
    let t = Top::default();
    let rates = t.precession_rates(top::THETA0, top::SPIN).unwrap();
    // Each root satisfies the quadratic (to its round-off).
    for omega in rates {
        let residual =
            t.i1 * top::THETA0.cos() * omega * omega - t.i3 * top::SPIN * omega + t.m * t.g * t.l;
        assert!(residual.abs() < 1e-14 * t.i3 * top::SPIN * omega.abs());
    }
    assert!(rates[0] > 0.0 && rates[1] > 10.0 * rates[0]);
    // The generated equations agree: at either steady state q̈ = 0, to the
    // round-off of the terms that cancel in f_θ (i3 ω3 Ω ≈ 3 N m at the fast
    // rate) over i1 = 1.2e-3 kg m², a few 1e-16 · 3 / 1.2e-3 ≈ 1e-12 rad/s².
    for omega in rates {
        let (q0, v0) = top::steady_precession(top::THETA0, top::SPIN, omega);
        let a = t.accelerations(0.0, &q0, &v0).unwrap();
        let scale = t.i3 * top::SPIN * omega.abs() / t.i1;
        assert!(
            a.amax() < 1e-14 * scale,
            "q_ddot {a:?} at steady precession {omega}"
        );
    }
    for omega in rates {
        let (q0, v0) = top::steady_precession(top::THETA0, top::SPIN, omega);
        let r = top::run(&t, q0, v0, top::T_END, RTOL, 0.01).unwrap();
        eprintln!(
            "steady precession {omega:.6} rad/s: theta excursion {:.1e}, psi_dot excursion {:.1e}, drifts {:?}",
            r.theta_excursion, r.precession_excursion, r.drift
        );
        // Started exactly on the equilibrium of the θ equation, θ and ψ̇
        // only move by the integrator's error, amplified by the neutral
        // nutation it excites. Measured (2026-12-25): θ by 0 at the slow
        // rate and 2.6e-12 rad at the fast one, ψ̇ by 0 and 2.4e-10 rad/s
        // (4.5e-12 of the rate); bounded at 1e-10 rad and 1e-10 of the rate,
        // about 40× and 20× the fast rate's figures.
        assert!(
            r.theta_excursion < 1e-10,
            "theta moved {}",
            r.theta_excursion
        );
        assert!(
            r.precession_excursion < 1e-10 * omega.abs().max(1.0),
            "psi_dot moved {}",
            r.precession_excursion
        );
        for d in r.drift {
            assert!(d < 10.0 * RTOL, "a conserved quantity drifted by {d:e}");
        }
    }
}

#[test]
fn top_nutation_period_is_the_small_nutation_formula() {
    let t = Top::default();
    let omega = t.precession_rates(top::THETA0, top::SPIN).unwrap()[0];
    let wn = t.nutation_frequency(top::THETA0, top::SPIN, omega);
    let (q0, mut v0) = top::steady_precession(top::THETA0, top::SPIN, omega);
    v0[1] = top::NUTATION_AMPLITUDE * wn;
    // 20 s are about 150 nutation periods.
    let r = top::run(&t, q0, v0, 20.0, RTOL, 1e-4).unwrap();
    let (period, crossings) = r.nutation_period.unwrap();
    let want = std::f64::consts::TAU / wn;
    let rel = (period - want).abs() / want;
    eprintln!("nutation period {period} s against {want} s ({rel:.1e}), {crossings} crossings");
    assert!(crossings > 200);
    // The amplitude is 1e-4 rad: θ̇ kept p_ψ and p_φ, so the oscillation is
    // about the same θ0, and the nonlinear frequency shift is of the order
    // of the amplitude squared, 1e-8. Crossing times by linear
    // interpolation at a zero of a sinusoid are third order in the sample
    // step (ω_n dt = 5e-3: 1e-7 of a period each, averaged over the run).
    assert!(rel < 1e-6, "nutation period off by {rel:e}");
    assert!((r.theta_excursion - top::NUTATION_AMPLITUDE).abs() < 1e-2 * top::NUTATION_AMPLITUDE);
    for d in r.drift {
        assert!(d < 10.0 * RTOL, "a conserved quantity drifted by {d:e}");
    }
}

#[test]
fn free_body_flips_at_the_elliptic_period_and_keeps_l_and_e() {
    // K at k² = 1/2 is Γ(1/4)² / (4 √π); near k = 1, ln(4 / k') + O(k'²).
    let k = free_body::complete_elliptic_k(std::f64::consts::FRAC_1_SQRT_2);
    assert!((k - 1.854_074_677_301_371_9).abs() < 1e-15, "K = {k}");
    let k = free_body::complete_elliptic_k(1e-6);
    assert!((k - (4.0e6_f64).ln()).abs() < 1e-11, "K = {k}");
    let body = FreeBody::default();
    let i = [body.i1, body.i2, body.i3];
    let (q0, v0) = body.initial(free_body::SPIN, free_body::PERTURBATION);
    let want = free_body::flip_period(i, free_body::body_omega(&q0, &v0)).unwrap();
    let r = free_body::run(&body, q0, v0, free_body::T_END, RTOL, 1e-3).unwrap();
    let got = r.period().unwrap();
    let rel = (got - want).abs() / want;
    let sigma = free_body::growth_rate(i, free_body::SPIN);
    let growth = r.measured_growth.unwrap();
    eprintln!(
        "free body: {} flips, period {got} s against {want} s ({rel:.1e}); growth {growth} against {sigma}; \
         L drift {:.1e}, E drift {:.1e}, theta in {:?}",
        r.flips.len(),
        r.momentum_drift,
        r.energy_drift,
        r.theta_range
    );
    // It does flip, many times.
    assert!(r.flips.len() >= 10, "{} flips", r.flips.len());
    // Near the separatrix the period depends on the state through
    // ln(1/k'), k'² ∝ L² − 2 E I2 ≈ 1e-6 L²: integration errors of 1e-11
    // relative in E and L move k'² by 1e-5 relative and the period by less
    // than that; the flips are sharp (ω2 changes sign in a fraction of a
    // second), linear interpolation at the zero of sn is third order in the
    // 1 ms step. 1e-5 leaves margin above both.
    assert!(rel < 1e-5, "flip period off by {rel:e}");
    // The growth while the perturbation is 10 to 100 times its initial
    // size, against the linearized rate: the decaying mode has died out by
    // then (e^{-2σ t} < 1e-2) and the nonlinear terms are of the order of
    // the perturbation squared, (0.1)² relative at most (seen: 7e-4).
    assert!(
        (growth - sigma).abs() < 5e-3 * sigma,
        "growth {growth} against {sigma}"
    );
    assert!(
        r.momentum_drift < 10.0 * RTOL,
        "L drifted by {:e}",
        r.momentum_drift
    );
    assert!(
        r.energy_drift < 10.0 * RTOL,
        "E drifted by {:e}",
        r.energy_drift
    );
    // The parametrization stays regular: the bound of the module docs,
    // |cos θ| ≤ √(I3 (I2 − I1) / (I2 (I3 − I1))), plus the 1e-3 tilt of L.
    let bound = (body.i3 * (body.i2 - body.i1) / (body.i2 * (body.i3 - body.i1)))
        .sqrt()
        .acos();
    assert!(
        r.theta_range.0 > bound - 1e-2 && r.theta_range.1 < std::f64::consts::PI - bound + 1e-2
    );
}

#[test]
fn quadrotor_hovers_at_a_quarter_of_the_weight_per_rotor() {
    let s = Quadrotor::default();
    let hover = Vector4::repeat(s.hover_thrust());
    let mut rng = support::SplitMix64(0x9a4d);
    for _ in 0..50 {
        // Anywhere, any yaw, level, at rest, the load hanging straight down.
        let mut q = SVector::<f64, 8>::zeros();
        for k in 0..4 {
            q[k] = rng.uniform(-5.0, 5.0);
        }
        let a = s.accelerations(0.0, &q, &SVector::zeros(), &hover).unwrap();
        // Round-off of terms of the size of the weight, (m + m_load) g ≈ 12 N,
        // over masses of about 1 kg: a few 1e-15 g.
        assert!(a.amax() < 1e-13 * s.g, "accelerations {a:?} at {q:?}");
        // Not trivially zero: 1 % more thrust lifts it.
        let a = s
            .accelerations(0.0, &q, &SVector::zeros(), &(hover * 1.01))
            .unwrap();
        let lift = 0.01 * s.g;
        assert!((a[2] - lift).abs() < 1e-12 * s.g, "lift {}", a[2]);
    }
}

#[test]
fn quadrotor_move_balances_momentum_and_energy_and_plots() {
    let s = Quadrotor::default();
    let m = quadrotor::run(&s).unwrap();
    eprintln!(
        "quadrotor: momentum error {:.1e} of {:.3}, energy balance {:.1e} of {:.3}, miss {:.2e}, swing {:.3}, thrusts {:?}",
        m.momentum_error,
        m.momentum_change,
        m.energy_balance,
        m.energy_change,
        m.final_miss,
        m.max_swing,
        m.thrust_range
    );
    // It moves: the momentum and the energy change by amounts of order 1.
    assert!(m.momentum_change > 0.1 && m.energy_change > 1.0);
    // Simpson's rule over 1 ms steps of a force that is smooth (C² at the
    // ends of the smooth step): its error is about h⁴ f'''' T / 180, below
    // 1e-9 N s here; the state is accurate to about RTOL = 1e-10.
    assert!(
        m.momentum_error < 1e-7 * m.momentum_change,
        "momentum error {:e}",
        m.momentum_error
    );
    // The work is integrated with the state at the same tolerance.
    assert!(
        m.energy_balance < 1e-7 * m.energy_change,
        "energy balance {:e}",
        m.energy_balance
    );
    // The feedback gets there (a property of the controller, loosely).
    assert!(m.final_miss < 1e-2, "missed by {} m", m.final_miss);
    assert!(m.thrust_range.0 > 0.0, "a rotor would have to pull");
    let png = support::temp_path("quadrotor", "png");
    let svg = support::temp_path("quadrotor", "svg");
    let _cleanup = support::Cleanup(vec![png.clone(), svg.clone()]);
    quadrotor::plot(&m, &png, &svg).unwrap();
    assert!(std::fs::metadata(&png).unwrap().len() > 1000);
    assert!(std::fs::read_to_string(&svg).unwrap().contains("<svg"));
}

#[test]
fn double_pendulum_3d_keeps_its_energy() {
    let s = DoublePendulum3d::default();
    let r = double_pendulum_3d::energy_run(
        &s,
        SVector::from(double_pendulum_3d::INITIAL),
        double_pendulum_3d::T_END,
        RTOL,
    )
    .unwrap();
    eprintln!(
        "3D double pendulum: max |E - E0| {:.1e} of {:.3} J, max |b| {:?}",
        r.max_error, r.scale, r.max_b
    );
    // The motion is 3D and large.
    assert!(r.max_b[0] > 0.3 && r.max_b[1] > 0.3);
    // A chaotic run of 100 s: the error per step is held at RTOL, and the
    // accumulated energy error stays within a few hundred RTOL of the scale.
    assert!(
        r.max_error < 1e-8 * r.scale,
        "energy error {:e}",
        r.max_error
    );
}

#[test]
fn double_pendulum_3d_small_oscillations_are_the_planar_frequencies_twice() {
    let s = DoublePendulum3d::default();
    let planar = s.planar_frequencies();
    let modal = s.modal_frequencies().unwrap();
    eprintln!("modal {modal:?}, planar {planar:?}");
    // Sorted ascending: each planar frequency twice (x–z and y–z planes).
    // The linearization takes central differences of the generated f, with
    // a relative error of about 1e-10 in the stiffness (the runtime's
    // DEFAULT_RELATIVE_STEP), half of that in ω.
    let want = [planar[0], planar[0], planar[1], planar[1]];
    // Four modes (two angles per link), not fewer checked by `zip`.
    assert_eq!(modal.len(), want.len(), "{modal:?}");
    for (got, want) in modal.iter().zip(want) {
        assert!((got - want).abs() < 1e-8 * want, "{got} against {want}");
    }
}
