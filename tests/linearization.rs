//! Symbolic Jacobians emitted by `#[lagrangian]` and the linearization built
//! from them.
//!
//! - `System::jacobians` of generated systems (symbolic) against central
//!   finite differences at random states. The central difference with step
//!   h = ε^(1/3) max(1, |x|) ≈ 6e-6 (|x| ≤ 3 here, so h ≤ 1.8e-5) has a
//!   truncation error h² |f'''| / 6 ≲ 6e-11 |f'''| and a rounding error
//!   ε |f| / h ≲ 4e-11 |f|; with the third derivatives of these trigonometric
//!   systems of the size of the entries themselves (times |q̇|² ≤ 9), the
//!   error is below 1e-9 of the scale 1 + max |entry| + |f|: `FD_TOL` = 1e-7
//!   leaves two orders of margin.
//! - The state-space A, B at a point away from equilibrium (moving, with
//!   thrust) against finite differences of the first-order right-hand side
//!   (q̇, M⁻¹ f), which checks the Σ_k (∂M/∂q_k) q̈0 e_kᵀ term.
//! - The brick-rod's two swing frequencies from the eigenvalues of A at rest
//!   against the closed forms of `brick-rod.md`.

use lagrangian::nalgebra::{DMatrix, SVector, Vector3};
use lagrangian::runtime::linearize::{finite_difference_jacobians, linearize};
use lagrangian::runtime::modal::DEFAULT_RELATIVE_STEP;
use lagrangian::{lagrangian, runtime::System};
use lagrangian_models::brick_rod::BrickRods;

mod support;
use support::SplitMix64;

const FD_TOL: f64 = 1e-7;

/// A brick-rod with damping and burning rods: every kind of term (velocity-
/// dependent forces, explicit time) in one system.
#[lagrangian(
    coordinates(x, theta1, theta2),
    inputs(f1, f2),
    let mr = mr0 - rate * t,
    let rod1 = [x + l / 2.0 * theta1.sin(), -l / 2.0 * theta1.cos(), w / 2.0],
    let rod2 = [x + l / 2.0 * theta2.sin(), -l / 2.0 * theta2.cos(), -w / 2.0],
    let j = mr * (3.0 * r * r + l * l) / 12.0,
    kinetic = 0.5 * mb * dt(x).powi(2)
        + 0.5 * mr * (dt(rod1).norm_squared() + dt(rod2).norm_squared())
        + 0.5 * j * (dt(theta1).powi(2) + dt(theta2).powi(2)),
    potential = -mr * g * l / 2.0 * (theta1.cos() + theta2.cos()),
    power = f1 * [theta1.cos(), theta1.sin(), 0.0].dot(dt(rod1))
        + f2 * [theta2.cos(), theta2.sin(), 0.0].dot(dt(rod2)),
    dissipation = 0.5 * cx * dt(x).powi(2) + 0.5 * cd * (dt(rod1).norm_squared() + dt(rod2).norm_squared()),
    jacobians,
)]
#[derive(Debug, Clone, Copy)]
struct Everything {
    mb: f64,
    /// Brick width (m); only in the rods' constant z offset, which drops out.
    #[allow(dead_code)]
    w: f64,
    l: f64,
    r: f64,
    mr0: f64,
    rate: f64,
    g: f64,
    cx: f64,
    cd: f64,
}

const EVERYTHING: Everything = Everything {
    mb: 2.0,
    w: 0.3,
    l: 1.0,
    r: 0.025,
    mr0: 0.5,
    rate: 0.02,
    g: 9.81,
    cx: 0.3,
    cd: 0.1,
};

/// Worst |symbolic − FD| / scale over random states.
fn worst_jacobian_error<S: System<3, 2>>(sys: &S, seed: u64) -> f64 {
    let mut rng = SplitMix64(seed);
    let mut worst = 0.0_f64;
    for _ in 0..300 {
        let t = rng.uniform(0.0, 5.0);
        let q = Vector3::from_fn(|_, _| rng.uniform(-3.0, 3.0));
        let v = Vector3::from_fn(|_, _| rng.uniform(-3.0, 3.0));
        let u = SVector::<f64, 2>::from_fn(|_, _| rng.uniform(-3.0, 3.0));
        let s = sys.jacobians(t, &q, &v, &u);
        let fd = finite_difference_jacobians(sys, t, &q, &v, &u, DEFAULT_RELATIVE_STEP);
        let f = sys.forcing(t, &q, &v, &u).amax();
        let mut pairs: Vec<(&[f64], &[f64])> = vec![
            (s.forcing_q.as_slice(), fd.forcing_q.as_slice()),
            (s.forcing_v.as_slice(), fd.forcing_v.as_slice()),
            (s.forcing_u.as_slice(), fd.forcing_u.as_slice()),
        ];
        for k in 0..3 {
            pairs.push((s.mass_q[k].as_slice(), fd.mass_q[k].as_slice()));
        }
        for (a, b) in pairs {
            let scale = 1.0 + f + a.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
            for (x, y) in a.iter().zip(b) {
                worst = worst.max((x - y).abs() / scale);
            }
        }
    }
    worst
}

#[test]
fn symbolic_jacobians_match_finite_differences() {
    // Both systems declare `jacobians`: `jacobians` is the symbolic one, the
    // same as the inherent `forcing_jacobians` that only that option emits.
    let (q, v, u) = (
        Vector3::new(0.1, 0.2, -0.3),
        Vector3::new(0.4, -0.5, 0.6),
        SVector::<f64, 2>::new(1.0, 2.0),
    );
    let (fq, fv, fu) = EVERYTHING.forcing_jacobians(0.7, &q, &v, &u);
    let j = EVERYTHING.jacobians(0.7, &q, &v, &u);
    assert_eq!((j.forcing_q, j.forcing_v, j.forcing_u), (fq, fv, fu));
    let (fq, ..) = BrickRods::default().forcing_jacobians(0.7, &q, &v, &u);
    assert_eq!(
        BrickRods::default().jacobians(0.7, &q, &v, &u).forcing_q,
        fq
    );
    let brick = worst_jacobian_error(&BrickRods::default(), 3);
    let everything = worst_jacobian_error(&EVERYTHING, 5);
    eprintln!("worst relative |symbolic − FD|: brick-rod {brick:e}, damped burning {everything:e}");
    assert!(brick < FD_TOL, "{brick:e}");
    assert!(everything < FD_TOL, "{everything:e}");
}

/// (q̇, q̈) for the stacked state x = (q, q̇).
fn rhs<S: System<3, 2>>(
    sys: &S,
    t: f64,
    x: &SVector<f64, 6>,
    u: &SVector<f64, 2>,
) -> SVector<f64, 6> {
    let q = x.fixed_rows::<3>(0).into_owned();
    let v = x.fixed_rows::<3>(3).into_owned();
    let a = sys.accelerations(t, &q, &v, u).unwrap();
    SVector::<f64, 6>::from_iterator(v.iter().chain(a.iter()).copied())
}

#[test]
fn state_space_away_from_equilibrium_matches_finite_differences() {
    let sys = EVERYTHING;
    let (t, q0, v0) = (
        1.3,
        Vector3::new(0.4, 0.7, -1.1),
        Vector3::new(0.5, -1.2, 2.0),
    );
    let u0 = SVector::<f64, 2>::new(0.8, -0.3);
    let ss = linearize(&sys, t, &q0, &v0, &u0).unwrap();
    let x0 = SVector::<f64, 6>::from_iterator(q0.iter().chain(v0.iter()).copied());
    let mut a_fd = DMatrix::<f64>::zeros(6, 6);
    let mut worst = 0.0_f64;
    for k in 0..6 {
        let h = DEFAULT_RELATIVE_STEP * x0[k].abs().max(1.0);
        let (mut xp, mut xm) = (x0, x0);
        xp[k] += h;
        xm[k] -= h;
        let col = (rhs(&sys, t, &xp, &u0) - rhs(&sys, t, &xm, &u0)) / (xp[k] - xm[k]);
        for i in 0..6 {
            a_fd[(i, k)] = col[i];
        }
    }
    let scale = 1.0 + ss.a.amax();
    worst = worst.max((&ss.a - &a_fd).amax() / scale);
    for k in 0..2 {
        let h = DEFAULT_RELATIVE_STEP * u0[k].abs().max(1.0);
        let (mut up, mut um) = (u0, u0);
        up[k] += h;
        um[k] -= h;
        let col = (rhs(&sys, t, &x0, &up) - rhs(&sys, t, &x0, &um)) / (up[k] - um[k]);
        for i in 0..6 {
            worst = worst.max((ss.b[(i, k)] - col[i]).abs() / scale);
        }
    }
    eprintln!("state space at a moving point: worst relative |A, B − FD| = {worst:e}");
    assert!(worst < FD_TOL, "{worst:e}");
}

#[test]
fn brick_rod_frequencies_from_the_symbolic_linearization() {
    let sys = BrickRods::default();
    let ss = linearize(
        &sys,
        0.0,
        &Vector3::zeros(),
        &Vector3::zeros(),
        &SVector::zeros(),
    )
    .unwrap();
    // The eigenvalues of A are ±iω for each mode and a double 0 for the rail.
    let mut omegas: Vec<f64> =
        ss.a.complex_eigenvalues()
            .iter()
            .map(|z| z.im)
            .filter(|&w| w > 1e-6)
            .collect();
    omegas.sort_by(f64::total_cmp);
    assert_eq!(omegas.len(), 2, "{omegas:?}");
    let (mb, l, r, mr, g) = (sys.mb, sys.l, sys.r, sys.mr, sys.g);
    let j = mr * (4.0 * l * l + 3.0 * r * r) / 12.0;
    let omega_a = (mr * g * l / 2.0 / j).sqrt();
    let omega_s = (mr * g * l / 2.0 / (j - (l * mr).powi(2) / (2.0 * (mb + 2.0 * mr)))).sqrt();
    let err_a = (omegas[0] / omega_a - 1.0).abs();
    let err_s = (omegas[1] / omega_s - 1.0).abs();
    eprintln!(
        "ω_a = {} (closed form {omega_a}, rel. err {err_a:e}), ω_s = {} (closed form {omega_s}, rel. err {err_s:e}); periods {:.4} s, {:.4} s",
        omegas[0],
        omegas[1],
        std::f64::consts::TAU / omegas[1],
        std::f64::consts::TAU / omegas[0]
    );
    // Symbolic A, then a 6 × 6 Schur decomposition: a few ulp of ω.
    assert!(err_a < 1e-12 && err_s < 1e-12);
}

/// A pendulum declared without `jacobians`.
#[lagrangian(
    coordinates(theta),
    inputs(tau),
    kinetic = 0.5 * m * l * l * dt(theta).powi(2),
    potential = -m * g * l * theta.cos(),
    forces = [tau],
)]
struct PlainPendulum {
    m: f64,
    l: f64,
    g: f64,
}

#[test]
fn without_the_option_jacobians_are_finite_differences() {
    let p = PlainPendulum {
        m: 0.8,
        l: 1.3,
        g: 9.81,
    };
    let (t, q, v, u) = (
        0.0,
        SVector::from([0.4]),
        SVector::from([-1.1]),
        SVector::from([0.2]),
    );
    let fd = finite_difference_jacobians(&p, t, &q, &v, &u, DEFAULT_RELATIVE_STEP);
    assert_eq!(p.jacobians(t, &q, &v, &u), fd);
    // ∂f/∂θ = −m g l cos θ, ∂f/∂τ = 1: the differences are right too.
    let exact = -p.m * p.g * p.l * q[0].cos();
    assert!((fd.forcing_q[(0, 0)] - exact).abs() < 1e-7 * exact.abs());
    assert!((fd.forcing_u[(0, 0)] - 1.0).abs() < 1e-7);
}
