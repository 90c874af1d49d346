//! The two brick-rod reference models against each other and against numerical
//! derivatives of an independently coded Lagrangian, at random states,
//! parameters and inputs (seeded, so every run sees the same samples).
//!
//! Figures measured when these tests were written are quoted in each test's docs;
//! run with `--nocapture` to print them.

use lagrangian::nalgebra::{DMatrix, Matrix3, SMatrix, Vector2, Vector3};
use lagrangian::runtime::System;
use lagrangian_models::brick_rod::{BrickRodParams, HandWritten, NewtonEuler, hand_written};

mod support;
use support::SplitMix64;

const SAMPLES: usize = 2000;
const EPS: f64 = f64::EPSILON;

struct Sample {
    p: BrickRodParams,
    q: Vector3<f64>,
    v: Vector3<f64>,
    u: Vector2<f64>,
}

/// Parameters over two decades of mass and length, any angle (rods inverted
/// too), fast swings, thrust of either sign. The first sample is the default
/// system at rest without thrust, where q̈ = 0 exactly.
fn samples(seed: u64) -> Vec<Sample> {
    let mut rng = SplitMix64(seed);
    let mut out = vec![Sample {
        p: BrickRodParams::default(),
        q: Vector3::zeros(),
        v: Vector3::zeros(),
        u: Vector2::zeros(),
    }];
    while out.len() < SAMPLES {
        let l = rng.log_uniform(0.1, 3.0);
        let p = BrickRodParams {
            mb: rng.log_uniform(0.1, 10.0),
            w: rng.log_uniform(0.05, 1.0),
            l,
            r: l * rng.log_uniform(0.005, 0.2),
            mr: rng.log_uniform(0.05, 5.0),
            g: rng.uniform(0.0, 20.0),
        };
        p.validate().unwrap();
        let pi = std::f64::consts::PI;
        let q = Vector3::new(
            rng.uniform(-10.0, 10.0),
            rng.uniform(-pi, pi),
            rng.uniform(-pi, pi),
        );
        let v = Vector3::new(
            rng.uniform(-5.0, 5.0),
            rng.uniform(-10.0, 10.0),
            rng.uniform(-10.0, 10.0),
        );
        let u = Vector2::new(rng.uniform(-50.0, 50.0), rng.uniform(-50.0, 50.0));
        out.push(Sample { p, q, v, u });
    }
    out
}

/// The condition number that governs a Cholesky solve: κ₂(D M D) with
/// D = diag(M)^(-1/2) (the forward error of Cholesky does not depend on how the
/// coordinates are scaled, van der Sluis 1969; Higham, *Accuracy and Stability of
/// Numerical Algorithms*, §10.1), so it does not depend on the choice of units.
fn scaled_cond2(m: &Matrix3<f64>) -> f64 {
    let d = Matrix3::from_diagonal(&m.diagonal().map(|x| 1.0 / x.sqrt()));
    let s = (d * m * d).singular_values();
    s.max() / s.min()
}

/// Skeel's condition number ‖ |A⁻¹| |A| ‖∞, which governs LU with partial
/// pivoting and is invariant under row scaling (Higham, §7.2).
fn skeel_cond<const R: usize>(a: &SMatrix<f64, R, R>) -> f64 {
    let inv = DMatrix::from_column_slice(R, R, a.as_slice())
        .try_inverse()
        .unwrap();
    let abs_a = DMatrix::from_column_slice(R, R, a.as_slice()).abs();
    (inv.abs() * abs_a).row_sum().amax()
}

// ---------------------------------------------------------------------------
// An independent Lagrangian, coded from the kinematics of brick-rod.md.

/// Centre-of-mass position of rod j (x, y).
fn rod_position(p: &BrickRodParams, q: &Vector3<f64>, j: usize) -> Vector2<f64> {
    let th = q[1 + j];
    Vector2::new(q[0] + 0.5 * p.l * th.sin(), -0.5 * p.l * th.cos())
}

/// Centre-of-mass velocity of rod j, the time derivative of [`rod_position`].
fn rod_velocity(p: &BrickRodParams, q: &Vector3<f64>, v: &Vector3<f64>, j: usize) -> Vector2<f64> {
    let th = q[1 + j];
    Vector2::new(
        v[0] + 0.5 * p.l * th.cos() * v[1 + j],
        0.5 * p.l * th.sin() * v[1 + j],
    )
}

fn kinetic(p: &BrickRodParams, q: &Vector3<f64>, v: &Vector3<f64>) -> f64 {
    let jc = p.mr * (3.0 * p.r * p.r + p.l * p.l) / 12.0;
    0.5 * p.mb * v[0] * v[0]
        + (0..2)
            .map(|j| {
                0.5 * p.mr * rod_velocity(p, q, v, j).norm_squared() + 0.5 * jc * v[1 + j].powi(2)
            })
            .sum::<f64>()
}

fn potential(p: &BrickRodParams, q: &Vector3<f64>) -> f64 {
    (0..2).map(|j| p.mr * p.g * rod_position(p, q, j).y).sum()
}

fn lagrangian(p: &BrickRodParams, q: &Vector3<f64>, v: &Vector3<f64>) -> f64 {
    kinetic(p, q, v) - potential(p, q)
}

/// Thrust power P = Σ F_j · v_cm,j.
fn thrust_power(p: &BrickRodParams, q: &Vector3<f64>, v: &Vector3<f64>, u: &Vector2<f64>) -> f64 {
    (0..2)
        .map(|j| {
            let th = q[1 + j];
            u[j] * Vector2::new(th.cos(), th.sin()).dot(&rod_velocity(p, q, v, j))
        })
        .sum()
}

fn unit(i: usize) -> Vector3<f64> {
    let mut e = Vector3::zeros();
    e[i] = 1.0;
    e
}

/// A bound on the size of the terms of L at velocities up to |v| + hv: the scale
/// of its round-off.
fn lagrangian_scale(p: &BrickRodParams, v: &Vector3<f64>, hv: f64) -> f64 {
    let a = v.abs().add_scalar(hv);
    let j = p.rod_inertia_pivot();
    0.5 * (p.mb + 2.0 * p.mr) * a[0] * a[0]
        + 0.5 * p.l * p.mr * a[0] * (a[1] + a[2])
        + 0.5 * j * (a[1] * a[1] + a[2] * a[2])
        + p.mr * p.g * p.l
}

/// Velocity step for derivatives in q̇: L is quadratic and P linear in q̇, so
/// central differences in q̇ have no truncation error at any step, and a large
/// step keeps round-off small.
fn velocity_step(v: &Vector3<f64>) -> f64 {
    1.0 + v.amax()
}

/// ∂L/∂q̇ by central differences, exact for a quadratic up to round-off.
fn dl_dv(p: &BrickRodParams, q: &Vector3<f64>, v: &Vector3<f64>, hv: f64) -> Vector3<f64> {
    Vector3::from_fn(|i, _| {
        let e = unit(i) * hv;
        (lagrangian(p, q, &(v + e)) - lagrangian(p, q, &(v - e))) / (2.0 * hv)
    })
}

// ---------------------------------------------------------------------------

/// HandWritten's q̈ (Cholesky of the 3×3 M) and NewtonEuler's q̈ (LU of the
/// scaled 13×13 constraint system) agree to 1e-12 relative.
///
/// The scale is `s = ‖ |M⁻¹| |f|ₜ ‖∞`, where `|f|ₜ` sums the absolute values of
/// the terms of each component of f: the size of what is added up, so that a
/// q̈ that cancels to zero is still compared meaningfully. The forward error of
/// a backward-stable solve is about `cond · ε` relative to that scale; the test
/// measures the condition numbers that govern each solve (κ₂ of the
/// diagonally scaled M for Cholesky, Skeel's for LU, both independent of units)
/// and checks that `(κ(M) + κ(A)) ε` stays below a tenth of the tolerance, so
/// the tolerance is justified at every sample.
///
/// Measured (2000 samples): max relative difference 1.9e-15; max κ(M) 12, max
/// κ(A) 4.1e2, so (κ(M) + κ(A)) ε ≤ 9.3e-14.
#[test]
fn hand_written_and_newton_euler_accelerations_agree() {
    const TOL: f64 = 1e-12;
    let mut worst = 0.0_f64;
    let (mut worst_cm, mut worst_ca) = (0.0_f64, 0.0_f64);
    for (k, s) in samples(1).iter().enumerate() {
        let hw = HandWritten(s.p);
        let ne = NewtonEuler(s.p);
        let a = hw.accelerations(0.0, &s.q, &s.v, &s.u).unwrap();
        let b = ne.accelerations(0.0, &s.q, &s.v, &s.u).unwrap();
        let m = hw.mass_matrix(0.0, &s.q);
        let (c1, c2) = (s.q[1].cos(), s.q[2].cos());
        let (s1, s2) = (s.q[1].sin(), s.q[2].sin());
        let h = 0.5 * s.p.l;
        let f_terms = Vector3::new(
            h * s.p.mr * (s1.abs() * s.v[1].powi(2) + s2.abs() * s.v[2].powi(2))
                + (s.u[0] * c1).abs()
                + (s.u[1] * c2).abs(),
            h * (s.u[0].abs() + (s.p.mr * s.p.g * s1).abs()),
            h * (s.u[1].abs() + (s.p.mr * s.p.g * s2).abs()),
        );
        let m_inv = m.try_inverse().unwrap();
        let scale = (m_inv.abs() * f_terms).amax().max(a.amax());
        let diff = (a - b).amax();
        let rel = if scale > 0.0 { diff / scale } else { diff };
        assert!(
            rel <= TOL,
            "sample {k}: hand-written {a:?} vs Newton-Euler {b:?}, relative {rel:e}"
        );
        let (lin_a, _) = ne.linear_system(&s.q, &s.v, &s.u);
        let (cm, ca) = (scaled_cond2(&m), skeel_cond(&lin_a));
        assert!(
            (cm + ca) * EPS < TOL / 10.0,
            "sample {k}: cond(M) {cm:e}, cond(A) {ca:e}"
        );
        worst = worst.max(rel);
        worst_cm = worst_cm.max(cm);
        worst_ca = worst_ca.max(ca);
    }
    println!(
        "q̈ agreement: max relative difference {worst:.2e}; max cond(M) {worst_cm:.2e}, max cond(A) {worst_ca:.2e}"
    );
}

/// The default Cholesky path on NewtonEuler's own M and f (f = M q̈_NE) gives back
/// its q̈, and its mass matrix (built from body Jacobians) equals the
/// hand-written one. Measured: max relative difference of M 4.6e-16.
#[test]
fn newton_euler_mass_matrix_and_forcing_are_consistent() {
    let mut worst_m = 0.0_f64;
    for s in samples(2) {
        let hw = HandWritten(s.p);
        let ne = NewtonEuler(s.p);
        let m_hw = hw.mass_matrix(0.0, &s.q);
        let m_ne = ne.mass_matrix(0.0, &s.q);
        let rel = (m_hw - m_ne).amax() / m_hw.amax();
        assert!(rel < 1e-14, "M differs by {rel:e}");
        worst_m = worst_m.max(rel);
        let a = ne.accelerations(0.0, &s.q, &s.v, &s.u).unwrap();
        let f = ne.forcing(0.0, &s.q, &s.v, &s.u);
        let b = lagrangian::runtime::solve_spd(m_ne, f).unwrap();
        assert!((a - b).amax() <= 1e-12 * a.amax().max(1.0));
    }
    println!("mass matrices: max relative difference {worst_m:.2e}");
}

/// Kinetic and potential energies of both models (HandWritten: ½ q̇ᵀ M q̇;
/// NewtonEuler: Σ ½ m |v|² + ½ Jc ω² and Σ m g y), and their momenta (M q̇ vs
/// the body momenta projected through the Jacobians), agree to 1e-13 of their
/// scale. Measured: T 4.5e-16, V 2.9e-16, p 5.2e-16 relative.
#[test]
fn energies_and_momenta_agree() {
    let (mut wt, mut wv, mut wp) = (0.0_f64, 0.0_f64, 0.0_f64);
    for s in samples(3) {
        let hw = HandWritten(s.p);
        let ne = NewtonEuler(s.p);
        let t_scale = lagrangian_scale(&BrickRodParams { g: 0.0, ..s.p }, &s.v, 0.0);
        let v_scale = s.p.mr * s.p.g * s.p.l;
        let dt = (hw.kinetic_energy(0.0, &s.q, &s.v) - ne.kinetic_energy(0.0, &s.q, &s.v)).abs();
        let dv = (hw.potential_energy(0.0, &s.q) - ne.potential_energy(0.0, &s.q)).abs();
        let p_hw = hw.momenta(0.0, &s.q, &s.v);
        let p_ne = ne.momenta(0.0, &s.q, &s.v);
        let p_scale = hw.mass_matrix(0.0, &s.q).abs() * s.v.abs();
        let dp = (p_hw - p_ne)
            .abs()
            .component_div(&p_scale.add_scalar(f64::MIN_POSITIVE))
            .amax();
        let (rt, rv) = (
            dt / t_scale.max(f64::MIN_POSITIVE),
            dv / v_scale.max(f64::MIN_POSITIVE),
        );
        assert!(
            rt < 1e-13 && rv < 1e-13 && dp < 1e-13,
            "T {rt:e}, V {rv:e}, p {dp:e}"
        );
        // And the energies of this file's own Lagrangian.
        assert!(
            (kinetic(&s.p, &s.q, &s.v) - hw.kinetic_energy(0.0, &s.q, &s.v)).abs()
                < 1e-13 * t_scale.max(1e-300)
        );
        assert!((potential(&s.p, &s.q) - hw.potential_energy(0.0, &s.q)).abs() <= 1e-13 * v_scale);
        wt = wt.max(rt);
        wv = wv.max(rv);
        wp = wp.max(dp);
    }
    println!("energies: T {wt:.2e}, V {wv:.2e}, momenta {wp:.2e} relative");
}

/// HandWritten's momenta are M q̇, and M q̇ is ∂L/∂q̇ of this file's Lagrangian
/// (central differences, exact for a quadratic up to round-off, bounded by
/// `8 ε L_scale / hv`). Measured: max error 0.16 of that bound.
#[test]
fn momenta_are_m_qdot_and_dl_dqdot() {
    let mut worst = 0.0_f64;
    for s in samples(4) {
        let hw = HandWritten(s.p);
        let p = hw.momenta(0.0, &s.q, &s.v);
        let mv = hw.mass_matrix(0.0, &s.q) * s.v;
        assert_eq!(p, mv);
        let hv = velocity_step(&s.v);
        let num = dl_dv(&s.p, &s.q, &s.v, hv);
        let bound = 8.0 * EPS * lagrangian_scale(&s.p, &s.v, hv) / hv;
        let err = (p - num).amax();
        assert!(err <= bound, "p {p:?} vs ∂L/∂q̇ {num:?}");
        worst = worst.max(err / bound);
    }
    println!("momenta vs ∂L/∂q̇: max error {worst:.2e} of the round-off bound");
}

/// Q = ∂P/∂q̇ for the thrust power P = Σ F_j·v_cm,j, by central differences.
/// P is linear in q̇, so the truncation error is zero at any step; the bound is
/// the round-off of the difference quotient, `8 ε P_scale / hv`. Checked for both
/// models. Measured: max error 0.11 of that bound.
#[test]
fn generalized_forces_are_the_derivative_of_the_thrust_power() {
    let mut worst = 0.0_f64;
    for s in samples(5) {
        let hv = velocity_step(&s.v);
        let a = s.v.abs().add_scalar(hv);
        let p_scale = (s.u[0].abs() + s.u[1].abs()) * (a[0] + 0.5 * s.p.l * a.amax());
        let num = Vector3::from_fn(|i, _| {
            let e = unit(i) * hv;
            (thrust_power(&s.p, &s.q, &(s.v + e), &s.u)
                - thrust_power(&s.p, &s.q, &(s.v - e), &s.u))
                / (2.0 * hv)
        });
        let bound = 8.0 * EPS * p_scale / hv + f64::MIN_POSITIVE;
        for q in [
            HandWritten(s.p).generalized_forces(0.0, &s.q, &s.v, &s.u),
            NewtonEuler(s.p).generalized_forces(0.0, &s.q, &s.v, &s.u),
        ] {
            let err = (q - num).amax();
            assert!(err <= bound, "Q {q:?} vs ∂P/∂q̇ {num:?}");
            worst = worst.max(err / bound);
        }
    }
    println!("Q vs ∂P/∂q̇: max error {worst:.2e} of the round-off bound");
}

/// M is exactly symmetric, for the trait, the free function and NewtonEuler,
/// and positive definite; and M = ∂²L/∂q̇² of this file's Lagrangian (second
/// differences, exact for a quadratic up to round-off `16 ε L_scale / hv²`).
/// Measured: max error 0.06 of that bound.
#[test]
fn mass_matrix_is_symmetric_and_the_hessian_of_l() {
    let mut worst = 0.0_f64;
    for s in samples(6) {
        let m = HandWritten(s.p).mass_matrix(0.0, &s.q);
        assert_eq!(m, m.transpose());
        assert_eq!(m, hand_written::mass_matrix(&s.p, &s.q));
        let m_ne = NewtonEuler(s.p).mass_matrix(0.0, &s.q);
        assert_eq!(m_ne, m_ne.transpose());
        assert!(m.cholesky().is_some());
        let hv = velocity_step(&s.v);
        let hess = Matrix3::from_fn(|i, k| {
            let (ei, ek) = (unit(i) * hv, unit(k) * hv);
            let l = |dv: Vector3<f64>| lagrangian(&s.p, &s.q, &(s.v + dv));
            (l(ei + ek) - l(ei - ek) - l(ek - ei) + l(-ei - ek)) / (4.0 * hv * hv)
        });
        let bound = 16.0 * EPS * lagrangian_scale(&s.p, &s.v, 2.0 * hv) / (hv * hv);
        let err = (m - hess).amax();
        assert!(err <= bound, "M {m:?} vs ∂²L/∂q̇² {hess:?}");
        worst = worst.max(err / bound);
    }
    println!("M vs ∂²L/∂q̇²: max error {worst:.2e} of the round-off bound");
}

/// f = Q + ∂L/∂q − (∂²L/∂q̇∂q) q̇, from numerical derivatives of this file's L:
/// Lagrange's equations d/dt ∂L/∂q̇ − ∂L/∂q = Q with ∂²L/∂q̇² = M.
///
/// ∂L/∂q by central differences with step h in q; (∂²L/∂q̇∂q) q̇ as the derivative
/// along ε of ∂L/∂q̇(q + ε q̇, q̇) (itself a difference in q̇, exact up to round-off),
/// with step hε. Each derivative D(h) is also taken at 2h: for a central
/// difference D(h) − D(2h) ≈ −3 × (truncation error of D(h)), which gives the
/// truncation part of the tolerance; round-off adds `ε L_scale / h` (and
/// `ε L_scale / (hv hε)`) per component. The tolerance is 10 × their sum, plus
/// 1e-13 relative for f itself. Measured: max error 0.09 of the tolerance. A
/// relative change of 1e-6 in one term of f makes this test fail (and one of
/// 1e-9 in NewtonEuler's centripetal term makes the model comparison fail).
#[test]
fn forcing_satisfies_lagranges_equations_numerically() {
    let mut worst = 0.0_f64;
    for (k, s) in samples(7).iter().enumerate() {
        let p = &s.p;
        let hv = velocity_step(&s.v);
        let ls = lagrangian_scale(p, &s.v, hv);
        let h = 1e-5;
        let dl_dq = |h: f64| {
            Vector3::from_fn(|i, _| {
                let e = unit(i) * h;
                (lagrangian(p, &(s.q + e), &s.v) - lagrangian(p, &(s.q - e), &s.v)) / (2.0 * h)
            })
        };
        // Step in time along q̇, so the angles move by at most 1e-4 rad.
        let he = 1e-4 / (1.0 + s.v.amax());
        let mixed = |he: f64| {
            (dl_dv(p, &(s.q + s.v * he), &s.v, hv) - dl_dv(p, &(s.q - s.v * he), &s.v, hv))
                / (2.0 * he)
        };
        let (g1, g2) = (dl_dq(h), dl_dq(2.0 * h));
        let (m1, m2) = (mixed(he), mixed(2.0 * he));
        let q_gen = HandWritten(*p).generalized_forces(0.0, &s.q, &s.v, &s.u);
        let rhs = q_gen + g1 - m1;
        let f = HandWritten(*p).forcing(0.0, &s.q, &s.v, &s.u);
        let f_ne = NewtonEuler(*p).forcing(0.0, &s.q, &s.v, &s.u);
        for i in 0..3 {
            let trunc = (g1[i] - g2[i]).abs() / 3.0 + (m1[i] - m2[i]).abs() / 3.0;
            let round = EPS * ls / h + EPS * ls / (hv * he);
            let tol = 10.0 * (trunc + round) + 1e-13 * (f[i].abs() + q_gen[i].abs() + ls);
            let err = (f[i] - rhs[i]).abs();
            assert!(
                err <= tol,
                "sample {k}, component {i}: f {f:?} vs {rhs:?}, tol {tol:e}"
            );
            assert!(
                (f_ne[i] - rhs[i]).abs() <= tol,
                "sample {k}: Newton-Euler f {f_ne:?} vs {rhs:?}"
            );
            worst = worst.max(err / tol);
        }
    }
    println!("f vs Lagrange's equations: max error {worst:.2e} of the tolerance");
}

/// The pivot forces balance: the total external force on the system (gravity,
/// thrust, rail) equals Σ m a, and in the default system at rest each pin
/// carries its rod's weight.
#[test]
fn newton_euler_constraint_forces() {
    let p = BrickRodParams::default();
    let rest = NewtonEuler(p)
        .solve(&Vector3::zeros(), &Vector3::zeros(), &Vector2::zeros())
        .unwrap();
    for r in rest.pivot_forces {
        assert!((r - Vector2::new(0.0, p.mr * p.g)).amax() < 1e-13);
    }
    assert!((rest.rail_normal_force - (p.mb + 2.0 * p.mr) * p.g).abs() < 1e-12);
    for s in samples(8) {
        let sol = NewtonEuler(s.p).solve(&s.q, &s.v, &s.u).unwrap();
        let total_mass = s.p.mb + 2.0 * s.p.mr;
        let mut external = Vector2::new(0.0, sol.rail_normal_force - total_mass * s.p.g);
        let mut ma = sol.brick_acceleration * s.p.mb;
        for j in 0..2 {
            external += NewtonEuler::thrust_force(&s.q, &s.u, j);
            ma += sol.rod_accelerations[j] * s.p.mr;
        }
        let scale = total_mass * s.p.g + s.u.abs().sum() + ma.amax();
        assert!((external - ma).amax() <= 1e-12 * scale);
        assert!(sol.brick_acceleration.y.abs() <= 1e-12 * sol.brick_acceleration.amax().max(1.0));
    }
}

/// `validate` names the offending field.
#[test]
fn params_validate_names_the_field() {
    assert!(BrickRodParams::default().validate().is_ok());
    assert!(
        BrickRodParams {
            g: 0.0,
            ..Default::default()
        }
        .validate()
        .is_ok()
    );
    let cases = [
        (
            BrickRodParams {
                mb: 0.0,
                ..Default::default()
            },
            "mb",
        ),
        (
            BrickRodParams {
                mr: -1.0,
                ..Default::default()
            },
            "mr",
        ),
        (
            BrickRodParams {
                l: f64::NAN,
                ..Default::default()
            },
            "l",
        ),
        (
            BrickRodParams {
                r: 0.0,
                ..Default::default()
            },
            "r",
        ),
        (
            BrickRodParams {
                w: -0.1,
                ..Default::default()
            },
            "w",
        ),
        (
            BrickRodParams {
                g: -9.81,
                ..Default::default()
            },
            "g",
        ),
        (
            BrickRodParams {
                g: f64::INFINITY,
                ..Default::default()
            },
            "g",
        ),
    ];
    for (p, field) in cases {
        let e = p.validate().unwrap_err();
        assert_eq!(e.field, field);
        assert!(e.to_string().contains(&format!("`{field}`")), "{e}");
    }
}
