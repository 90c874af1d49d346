//! Linearization and modal analysis against the brick-rod closed forms
//! (shared/brick-rod.md).
//!
//! Tolerance: the Jacobians are central differences with step h ≈ 6e-6. The
//! forcing is a sum of sines of order one, so the truncation error h²/6 ≈ 6e-12
//! and the rounding error ε/h ≈ 4e-11 give K, B to about 1e-10 relative;
//! the 3×3 symmetric eigen-solve adds only a few ε. ω² then carries ~1e-10
//! relative error and ω half that. We test frequencies to 1e-9 relative, ten
//! times the worst-case estimate (measured: below 1e-11).

mod io_support;

use lagrangian_runtime::test_systems::HarmonicOscillator;

use io_support::BrickRod;
use lagrangian_runtime::System;
use lagrangian_runtime::linearize::Linearization;
use lagrangian_runtime::modal::ModeKind;
use nalgebra::{SMatrix, SVector};

/// The linearization at rest (q̇ = 0).
fn linearize<S: System<N, M>, const N: usize, const M: usize>(
    s: &S,
    t: f64,
    q0: &SVector<f64, N>,
    u0: &SVector<f64, M>,
) -> Linearization<N, M> {
    lagrangian_runtime::linearize::linearize(s, t, q0, &SVector::zeros(), u0).unwrap()
}
use std::f64::consts::{PI, TAU};

/// Relative tolerance on frequencies, justified in the module docs.
const FREQUENCY_TOL: f64 = 1e-9;

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn brick_rod_jacobians_match_the_hand_linearization() {
    let s = BrickRod::default();
    let lin = linearize(&s, 0.0, &SVector::zeros(), &SVector::zeros());
    let k = s.mr * s.g * s.l / 2.0;
    let expected_k = SMatrix::<f64, 3, 3>::from_diagonal(&SVector::from([0.0, k, k]));
    let expected_b = SMatrix::<f64, 3, 2>::new(1.0, 1.0, s.l / 2.0, 0.0, 0.0, s.l / 2.0);
    let dk = (lin.stiffness - expected_k).abs().max();
    let db = (lin.input - expected_b).abs().max();
    let dc = lin.damping.abs().max();
    println!("|K - K_exact| = {dk:e}, |B - B_exact| = {db:e}, |C| = {dc:e}");
    assert!(dk < 1e-9 * k, "stiffness {}", lin.stiffness);
    assert!(db < 1e-9, "input {}", lin.input);
    // f is quadratic in q̇, so ∂f/∂q̇ vanishes at rest; the central difference is exact up to rounding.
    assert!(dc < 1e-9, "damping {}", lin.damping);
    assert_eq!(lin.residual, SVector::<f64, 3>::zeros());
    assert_eq!(lin.mass, System::mass_matrix(&s, 0.0, &SVector::zeros()));
}

#[test]
fn brick_rod_modes_match_the_closed_forms() {
    let s = BrickRod::default();
    let lin = linearize(&s, 0.0, &SVector::zeros(), &SVector::zeros());
    let modes = lin.modes().unwrap();
    let kinds: Vec<_> = modes.modes.iter().map(|m| m.kind).collect();
    assert_eq!(
        kinds,
        [
            ModeKind::Rigid,
            ModeKind::Oscillatory,
            ModeKind::Oscillatory
        ]
    );

    let (rigid, anti, sym) = (&modes.modes[0], &modes.modes[1], &modes.modes[2]);
    let (ea, es) = (
        rel(anti.omega, s.omega_antisymmetric()),
        rel(sym.omega, s.omega_symmetric()),
    );
    println!(
        "ω_a = {} (closed form {}, rel err {ea:e}); ω_s = {} (closed form {}, rel err {es:e}); rigid ω² = {:e}",
        anti.omega,
        s.omega_antisymmetric(),
        sym.omega,
        s.omega_symmetric(),
        rigid.omega_squared
    );
    assert!(ea < FREQUENCY_TOL);
    assert!(es < FREQUENCY_TOL);
    assert_eq!(rigid.omega, 0.0);
    assert_eq!(rigid.period(), None);

    // The periods quoted in brick-rod.md, to their four significant figures.
    let (ta, ts) = (anti.period().unwrap(), sym.period().unwrap());
    println!("T_s = {ts} s, T_a = {ta} s");
    assert!((ts - 1.419).abs() < 5e-4, "symmetric period {ts}");
    assert!((ta - 1.638).abs() < 5e-4, "antisymmetric period {ta}");

    // Shapes: rigid = brick translation, antisymmetric θ1 = −θ2 with the brick
    // still, symmetric θ1 = θ2 with the brick moving against the rods.
    let unit = |v: &SVector<f64, 3>| v / v.norm();
    assert!((unit(&rigid.shape) - SVector::from([1.0, 0.0, 0.0])).norm() < 1e-9);
    let a = unit(&anti.shape);
    assert!(
        a[0].abs() < 1e-9 && (a[1] + a[2]).abs() < 1e-9,
        "antisymmetric {a}"
    );
    let y = unit(&sym.shape);
    assert!(
        (y[1] - y[2]).abs() < 1e-9 && y[0] * y[1] < 0.0,
        "symmetric {y}"
    );

    // Mass normalization and M0-orthogonality: Φᵀ M0 Φ = I.
    let phi = SMatrix::<f64, 3, 3>::from_columns(&[rigid.shape, anti.shape, sym.shape]);
    let gram = phi.transpose() * lin.mass * phi;
    assert!(
        (gram - SMatrix::<f64, 3, 3>::identity()).abs().max() < 1e-12,
        "{gram}"
    );
    assert!(modes.stiffness_asymmetry < 1e-12);
}

#[test]
fn state_space_has_the_modal_eigenvalues() {
    let s = BrickRod::default();
    let lin = linearize(&s, 0.0, &SVector::zeros(), &SVector::zeros());
    let ss = &lin;
    assert_eq!(ss.a.shape(), (6, 6));
    assert_eq!(ss.b.shape(), (6, 2));
    // A has eigenvalues ±iω: A² restricted to positions is −M0⁻¹K, whose
    // eigenvalues are −ω². Check A² v = −ω² v on the mode shapes.
    let a2 = &ss.a * &ss.a;
    for mode in lin.modes().unwrap().modes {
        let mut x = nalgebra::DVector::zeros(6);
        x.rows_mut(0, 3).copy_from(&mode.shape);
        let r = &a2 * &x + &x * mode.omega_squared;
        assert!(
            r.norm() < 1e-9,
            "mode ω² = {}: residual {}",
            mode.omega_squared,
            r.norm()
        );
    }
    // B: zero for positions, M0⁻¹ B for velocities.
    let expected = lin.mass.cholesky().unwrap().solve(&lin.input);
    for i in 0..3 {
        for j in 0..2 {
            assert_eq!(ss.b[(i, j)], 0.0);
            assert!((ss.b[(3 + i, j)] - expected[(i, j)]).abs() < 1e-15);
        }
    }
}

#[test]
fn inverted_rods_are_unstable() {
    let s = BrickRod::default();
    let lin = linearize(&s, 0.0, &SVector::from([0.0, PI, PI]), &SVector::zeros());
    let modes = lin.modes().unwrap();
    let kinds: Vec<_> = modes.modes.iter().map(|m| m.kind).collect();
    assert_eq!(
        kinds,
        [ModeKind::Unstable, ModeKind::Unstable, ModeKind::Rigid]
    );
    // Upside down, the mass matrix has cos π = −1 in place of 1 and K flips
    // sign; the growth rates equal the hanging frequencies.
    let growth = [modes.modes[0].omega, modes.modes[1].omega];
    assert!(
        rel(growth[0], s.omega_symmetric()) < FREQUENCY_TOL,
        "{growth:?}"
    );
    assert!(
        rel(growth[1], s.omega_antisymmetric()) < FREQUENCY_TOL,
        "{growth:?}"
    );
}

#[test]
fn spring_has_one_oscillatory_mode() {
    let lin = linearize(
        &HarmonicOscillator {
            mass: 1.0,
            stiffness: 4.0,
        },
        0.0,
        &SVector::zeros(),
        &SVector::zeros(),
    );
    let modes = lin.modes().unwrap();
    assert_eq!(modes.modes.len(), 1);
    assert_eq!(modes.modes[0].kind, ModeKind::Oscillatory);
    assert!(rel(modes.modes[0].period().unwrap(), TAU / 2.0) < FREQUENCY_TOL);
    assert_eq!(modes.rigid().count(), 0);
}

#[test]
fn without_gravity_every_mode_is_rigid() {
    let s = BrickRod {
        g: 0.0,
        ..BrickRod::default()
    };
    let modes = linearize(&s, 0.0, &SVector::zeros(), &SVector::zeros())
        .modes()
        .unwrap();
    assert_eq!(modes.rigid().count(), 3);
    assert_eq!(modes.oscillatory().count(), 0);
}
