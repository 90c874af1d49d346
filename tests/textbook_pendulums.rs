//! Textbook pendulums (simple, double of rods, driven pivot) against their
//! equations of motion written out by hand from the standard derivations, at
//! random parameters, times, states and inputs (see `tests/support/textbook.rs`
//! for what is checked and the tolerances).

use lagrangian::lagrangian;
use lagrangian::nalgebra::SVector;

mod support;
use support::SplitMix64;
use support::textbook::*;

// ---------------------------------------------------------------------------
// 1. Simple pendulum: point mass m on a massless rod l, angle θ from the
//    downward vertical, torque τ through `forces`.

#[lagrangian(
    coordinates(theta),
    inputs(tau),
    let bob = [l * theta.sin(), -l * theta.cos(), 0.0],
    kinetic = 0.5 * m * dt(bob).norm_squared(),
    potential = m * g * bob[1],
    forces = [tau],
)]
#[derive(Debug, Clone, Copy)]
struct Pendulum {
    m: f64,
    l: f64,
    g: f64,
}

fn pendulum_sample(
    rng: &mut SplitMix64,
) -> (
    Pendulum,
    f64,
    SVector<f64, 1>,
    SVector<f64, 1>,
    SVector<f64, 1>,
) {
    let s = Pendulum {
        m: rng.uniform(0.1, 10.0),
        l: rng.uniform(0.1, 3.0),
        g: rng.uniform(0.0, 20.0),
    };
    (
        s,
        rng.uniform(0.0, 100.0),
        rng.vector(-7.0, 7.0),
        rng.vector(-10.0, 10.0),
        rng.vector(-50.0, 50.0),
    )
}

/// L = ½ m l² θ̇² + m g l cos θ, Q = τ.
fn pendulum_hand(
    s: &Pendulum,
    _t: f64,
    q: &SVector<f64, 1>,
    v: &SVector<f64, 1>,
    u: &SVector<f64, 1>,
) -> Hand<1> {
    let (th, w, tau) = (q[0], v[0], u[0]);
    let ml2 = s.m * s.l * s.l;
    let mgl = s.m * s.g * s.l;
    Hand {
        m: [[terms(&[ml2])]],
        f: [terms(&[-mgl * th.sin(), tau])],
        t: terms(&[0.5 * ml2 * w * w]),
        v: terms(&[-mgl * th.cos()]),
        q: [terms(&[tau])],
        p: [terms(&[ml2 * w])],
    }
}

fn pendulum_lagrangian(s: &Pendulum, _t: f64, q: &[f64; 1], v: &[f64; 1]) -> f64 {
    0.5 * s.m * s.l * s.l * v[0] * v[0] + s.m * s.g * s.l * q[0].cos()
}

#[test]
fn pendulum_matches_the_textbook_equations() {
    check_system(1, pendulum_sample, pendulum_hand, pendulum_lagrangian);
    assert!(
        Pendulum::EQUATIONS.contains("\nM[0][0] = m*l^2\n"),
        "{}",
        Pendulum::EQUATIONS
    );
    assert!(
        Pendulum::EQUATIONS.contains("\nf[0] = tau - m*l*g*sin(theta)"),
        "{}",
        Pendulum::EQUATIONS
    );
    assert_eq!(Pendulum::COORDINATES, ["theta"]);
    assert_eq!(Pendulum::INPUTS, ["tau"]);
}

#[test]
fn pendulum_small_angle_frequency_is_g_over_l() {
    // K = −∂f/∂θ at rest by central differences with h = 1e-5: truncation
    // h²/6 ≈ 2e-11 relative, rounding eps/h ≈ 1e-11 relative; ω² = K/M must
    // equal g/l to 1e-8.
    const H: f64 = 1e-5;
    let mut rng = SplitMix64(11);
    let zero = SVector::<f64, 1>::zeros();
    for _ in 0..SAMPLES {
        let s = Pendulum {
            m: rng.uniform(0.1, 10.0),
            l: rng.uniform(0.1, 3.0),
            g: rng.uniform(0.5, 20.0),
        };
        let t = rng.uniform(0.0, 100.0);
        let f = |th: f64| s.forcing(t, &SVector::from([th]), &zero, &zero)[0];
        let k = -(f(H) - f(-H)) / (2.0 * H);
        let omega2 = k / s.mass_matrix(t, &zero)[(0, 0)];
        let want = s.g / s.l;
        assert!(
            (omega2 - want).abs() <= 1e-8 * want,
            "ω² = {omega2} vs g/l = {want}"
        );
        assert_eq!(f(0.0), 0.0, "the hanging pendulum is at rest");
    }
}

// ---------------------------------------------------------------------------
// 2. Double pendulum of two uniform rods (masses m1, m2, lengths l1, l2),
//    absolute angles from the downward vertical, inertia m l²/12 about each
//    rod's centre, kinematics declared as the centres' positions.

#[lagrangian(
    coordinates(theta1, theta2),
    let c1 = [l1 / 2.0 * theta1.sin(), -l1 / 2.0 * theta1.cos(), 0.0],
    let c2 = [
        l1 * theta1.sin() + l2 / 2.0 * theta2.sin(),
        -l1 * theta1.cos() - l2 / 2.0 * theta2.cos(),
        0.0
    ],
    kinetic = 0.5 * m1 * dt(c1).norm_squared()
        + 0.5 * (m1 * l1 * l1 / 12.0) * dt(theta1).powi(2)
        + 0.5 * m2 * dt(c2).norm_squared()
        + 0.5 * (m2 * l2 * l2 / 12.0) * dt(theta2).powi(2),
    potential = g * (m1 * c1[1] + m2 * c2[1]),
)]
#[derive(Debug, Clone, Copy)]
struct DoubleRodPendulum {
    m1: f64,
    m2: f64,
    l1: f64,
    l2: f64,
    g: f64,
}

fn double_sample(rng: &mut SplitMix64) -> Case2<DoubleRodPendulum> {
    let s = DoubleRodPendulum {
        m1: rng.uniform(0.1, 10.0),
        m2: rng.uniform(0.1, 10.0),
        l1: rng.uniform(0.1, 3.0),
        l2: rng.uniform(0.1, 3.0),
        g: rng.uniform(0.0, 20.0),
    };
    (
        s,
        rng.uniform(0.0, 100.0),
        rng.vector(-7.0, 7.0),
        rng.vector(-10.0, 10.0),
        SVector::zeros(),
    )
}

/// T = ½(m1/3 + m2) l1² θ̇1² + ½ m2 l1 l2 cos(θ1−θ2) θ̇1θ̇2 + ½ (m2/3) l2² θ̇2²,
/// V = −(m1/2 + m2) g l1 cos θ1 − (m2/2) g l2 cos θ2:
///
/// M = [[(m1/3 + m2) l1², (m2 l1 l2/2) cos Δ], [·, m2 l2²/3]], Δ = θ1 − θ2,
/// f1 = −(m2 l1 l2/2) sin Δ θ̇2² − (m1/2 + m2) g l1 sin θ1,
/// f2 = (m2 l1 l2/2) sin Δ θ̇1² − (m2/2) g l2 sin θ2.
fn double_hand(
    s: &DoubleRodPendulum,
    _t: f64,
    q: &SVector<f64, 2>,
    v: &SVector<f64, 2>,
    _u: &SVector<f64, 0>,
) -> Hand<2> {
    let (m1, m2, l1, l2, g) = (s.m1, s.m2, s.l1, s.l2, s.g);
    let (w1, w2) = (v[0], v[1]);
    let (sd, cd) = (q[0] - q[1]).sin_cos();
    let k = m2 * l1 * l2 / 2.0;
    let m11 = terms(&[m1 * l1 * l1 / 3.0, m2 * l1 * l1]);
    // The engine forms cos Δ as cos θ1 cos θ2 + sin θ1 sin θ2 (and sin Δ
    // likewise), whose rounding is relative to k, not to k |cos Δ|.
    let m12 = terms(&[k * cd]).widen(k);
    let m22 = terms(&[m2 * l2 * l2 / 3.0]);
    // ∂L/∂θ and (∂p/∂θ)·θ̇ both carry m2 l_i l_j θ̇_i θ̇_j terms that cancel.
    let vel1 = m2 * l1 * (l1 * w1 * w1 + l2 * (w1 * w2).abs() + l2 * w2 * w2);
    let vel2 = m2 * l2 * (l1 * w1 * w1 + l1 * (w1 * w2).abs() + l2 * w2 * w2);
    Hand {
        m: [[m11, m12], [m12, m22]],
        f: [
            terms(&[-k * sd * w2 * w2, -(m1 / 2.0 + m2) * g * l1 * q[0].sin()]).widen(vel1),
            terms(&[k * sd * w1 * w1, -(m2 / 2.0) * g * l2 * q[1].sin()]).widen(vel2),
        ],
        t: terms(&[
            0.5 * m11.x * w1 * w1,
            m12.x * w1 * w2,
            0.5 * m22.x * w2 * w2,
        ])
        .widen(k * w1 * w2),
        v: terms(&[
            -(m1 / 2.0) * g * l1 * q[0].cos(),
            -m2 * g * l1 * q[0].cos(),
            -(m2 / 2.0) * g * l2 * q[1].cos(),
        ]),
        q: [Val::ZERO, Val::ZERO],
        p: [
            terms(&[m11.x * w1, m12.x * w2]).widen(k * w2),
            terms(&[m12.x * w1, m22.x * w2]).widen(k * w1),
        ],
    }
}

fn double_lagrangian(s: &DoubleRodPendulum, _t: f64, q: &[f64; 2], v: &[f64; 2]) -> f64 {
    let (m1, m2, l1, l2, g) = (s.m1, s.m2, s.l1, s.l2, s.g);
    // Straight from the definitions: centre velocities and rotation.
    let c1 = [l1 / 2.0 * q[0].cos() * v[0], l1 / 2.0 * q[0].sin() * v[0]];
    let c2 = [
        l1 * q[0].cos() * v[0] + l2 / 2.0 * q[1].cos() * v[1],
        l1 * q[0].sin() * v[0] + l2 / 2.0 * q[1].sin() * v[1],
    ];
    let t = 0.5 * m1 * (c1[0] * c1[0] + c1[1] * c1[1])
        + 0.5 * m2 * (c2[0] * c2[0] + c2[1] * c2[1])
        + 0.5 * m1 * l1 * l1 / 12.0 * v[0] * v[0]
        + 0.5 * m2 * l2 * l2 / 12.0 * v[1] * v[1];
    let y1 = -l1 / 2.0 * q[0].cos();
    let y2 = -l1 * q[0].cos() - l2 / 2.0 * q[1].cos();
    t - g * (m1 * y1 + m2 * y2)
}

#[test]
fn double_rod_pendulum_matches_the_textbook_equations() {
    check_system(2, double_sample, double_hand, double_lagrangian);
    let eq = DoubleRodPendulum::EQUATIONS;
    assert!(eq.contains("\nM[1][1] = 1/3*m2*l2^2\n"), "{eq}");
    assert!(eq.contains("\nQ[0] = 0\nQ[1] = 0\n"), "{eq}");
}

// 4c. Explicit time dependence: a pendulum (point mass m, massless rod l, θ
//     from the downward vertical) whose pivot is driven horizontally as
//     x_p(t) = a sin(ω t), declared with `t` in the position. Exercises the
//     ∂²L/∂q̇∂t term.

#[lagrangian(
    coordinates(theta),
    let bob = [a * (omega * t).sin() + l * theta.sin(), -l * theta.cos()],
    kinetic = 0.5 * m * dt(bob).norm_squared(),
    potential = m * g * bob[1],
)]
#[derive(Debug, Clone, Copy)]
struct DrivenPivotPendulum {
    m: f64,
    l: f64,
    g: f64,
    a: f64,
    omega: f64,
}

fn driven_sample(
    rng: &mut SplitMix64,
) -> (
    DrivenPivotPendulum,
    f64,
    SVector<f64, 1>,
    SVector<f64, 1>,
    SVector<f64, 0>,
) {
    let s = DrivenPivotPendulum {
        m: rng.uniform(0.1, 10.0),
        l: rng.uniform(0.1, 3.0),
        g: rng.uniform(0.0, 20.0),
        a: rng.uniform(0.0, 0.5),
        omega: rng.uniform(0.1, 20.0),
    };
    (
        s,
        rng.uniform(0.0, 100.0),
        rng.vector(-7.0, 7.0),
        rng.vector(-10.0, 10.0),
        SVector::zeros(),
    )
}

/// T = ½ m (l² θ̇² + 2 a ω l cos(ωt) cos θ θ̇ + a² ω² cos²(ωt)),
/// V = −m g l cos θ: M = m l², p = m l² θ̇ + m a ω l cos(ωt) cos θ,
/// f = −m g l sin θ + m l a ω² sin(ωt) cos θ.
fn driven_hand(
    s: &DrivenPivotPendulum,
    t: f64,
    q: &SVector<f64, 1>,
    v: &SVector<f64, 1>,
    _u: &SVector<f64, 0>,
) -> Hand<1> {
    let (m, l, g, a, om) = (s.m, s.l, s.g, s.a, s.omega);
    let (th, w) = (q[0], v[0]);
    let (sn, cs) = th.sin_cos();
    let (swt, cwt) = (om * t).sin_cos();
    let drive = a * om;
    Hand {
        m: [[terms(&[m * l * l])]],
        // The engine forms m l² θ̇² sin θ cos θ and m l a ω θ̇ cos(ωt) sin θ
        // terms that cancel.
        f: [terms(&[-m * g * l * sn, m * l * a * om * om * swt * cs])
            .widen(m * l * (l * w * w + drive * w.abs()))],
        t: terms(&[
            0.5 * m * l * l * w * w,
            m * drive * l * cwt * cs * w,
            0.5 * m * drive * drive * cwt * cwt,
        ])
        .widen(m * (l * w.abs() + drive).powi(2)),
        v: terms(&[-m * g * l * cs]),
        q: [Val::ZERO],
        p: [terms(&[m * l * l * w, m * drive * l * cwt * cs]).widen(m * l * (l * w.abs() + drive))],
    }
}

fn driven_lagrangian(s: &DrivenPivotPendulum, t: f64, q: &[f64; 1], v: &[f64; 1]) -> f64 {
    let xd = s.a * s.omega * (s.omega * t).cos() + s.l * q[0].cos() * v[0];
    let yd = s.l * q[0].sin() * v[0];
    0.5 * s.m * (xd * xd + yd * yd) + s.m * s.g * s.l * q[0].cos()
}

#[test]
fn driven_pivot_pendulum_matches_the_hand_derivation() {
    check_system(8, driven_sample, driven_hand, driven_lagrangian);
    let eq = DrivenPivotPendulum::EQUATIONS;
    assert!(eq.contains("\nM[0][0] = m*l^2\n"), "{eq}");
    assert!(eq.contains("\nQ[0] = 0\n"), "{eq}");
    assert!(eq.contains("a*omega^2*sin(omega*t)"), "{eq}");
}
