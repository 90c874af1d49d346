//! Textbook spring systems (spring-mass-damper, elastic pendulum) against their
//! equations of motion written out by hand from the standard derivations, at
//! random parameters, times, states and inputs (see `tests/support/textbook.rs`
//! for what is checked and the tolerances).

use lagrangian::lagrangian;
use lagrangian::nalgebra::SVector;

mod support;
use support::SplitMix64;
use support::textbook::*;

// ---------------------------------------------------------------------------
// 4. Spring-mass-damper: mass m, spring k, viscous damping c through
//    `forces = [F − c ẋ]`.

#[lagrangian(
    coordinates(x),
    inputs(force),
    kinetic = 0.5 * m * dt(x).powi(2),
    potential = 0.5 * k * x.powi(2),
    forces = [force - c * dt(x)],
)]
#[derive(Debug, Clone, Copy)]
struct SpringMassDamper {
    m: f64,
    k: f64,
    c: f64,
}

fn smd_sample(
    rng: &mut SplitMix64,
) -> (
    SpringMassDamper,
    f64,
    SVector<f64, 1>,
    SVector<f64, 1>,
    SVector<f64, 1>,
) {
    let s = SpringMassDamper {
        m: rng.uniform(0.1, 10.0),
        k: rng.uniform(0.0, 100.0),
        c: rng.uniform(0.0, 10.0),
    };
    (
        s,
        rng.uniform(0.0, 100.0),
        rng.vector(-5.0, 5.0),
        rng.vector(-10.0, 10.0),
        rng.vector(-50.0, 50.0),
    )
}

/// M = m, f = F − c ẋ − k x, Q = F − c ẋ.
fn smd_hand(
    s: &SpringMassDamper,
    _t: f64,
    q: &SVector<f64, 1>,
    v: &SVector<f64, 1>,
    u: &SVector<f64, 1>,
) -> Hand<1> {
    let (x, xd, force) = (q[0], v[0], u[0]);
    Hand {
        m: [[terms(&[s.m])]],
        f: [terms(&[force, -s.c * xd, -s.k * x])],
        t: terms(&[0.5 * s.m * xd * xd]),
        v: terms(&[0.5 * s.k * x * x]),
        q: [terms(&[force, -s.c * xd])],
        p: [terms(&[s.m * xd])],
    }
}

fn smd_lagrangian(s: &SpringMassDamper, _t: f64, q: &[f64; 1], v: &[f64; 1]) -> f64 {
    0.5 * s.m * v[0] * v[0] - 0.5 * s.k * q[0] * q[0]
}

#[test]
fn spring_mass_damper_matches_the_textbook_equations() {
    check_system(6, smd_sample, smd_hand, smd_lagrangian);
    let eq = SpringMassDamper::EQUATIONS;
    assert!(eq.contains("\nQ[0] = force - c*x_dot\n"), "{eq}");
    assert!(eq.contains("\nM[0][0] = m\n"), "{eq}");
    assert!(eq.ends_with("\nf[0] = force - c*x_dot - k*x"), "{eq}");
}

// 4b. Elastic pendulum in polar coordinates: bob m on a spring of stiffness k
//     and rest length r0, r the length, θ from the downward vertical
//     (Coriolis and centripetal terms).

#[lagrangian(
    coordinates(r, theta),
    let bob = [r * theta.sin(), -r * theta.cos()],
    kinetic = 0.5 * m * dt(bob).norm_squared(),
    potential = 0.5 * k * (r - r0).powi(2) + m * g * bob[1],
)]
#[derive(Debug, Clone, Copy)]
struct ElasticPendulum {
    m: f64,
    k: f64,
    r0: f64,
    g: f64,
}

fn elastic_sample(rng: &mut SplitMix64) -> Case2<ElasticPendulum> {
    let s = ElasticPendulum {
        m: rng.uniform(0.1, 10.0),
        k: rng.uniform(0.0, 100.0),
        r0: rng.uniform(0.1, 3.0),
        g: rng.uniform(0.0, 20.0),
    };
    let q = SVector::from([rng.uniform(0.05, 5.0), rng.uniform(-7.0, 7.0)]);
    (
        s,
        rng.uniform(0.0, 100.0),
        q,
        rng.vector(-10.0, 10.0),
        SVector::zeros(),
    )
}

/// L = ½ m (ṙ² + r² θ̇²) − ½ k (r − r0)² + m g r cos θ:
/// M = diag(m, m r²), f = [m r θ̇² − k (r − r0) + m g cos θ,
/// −2 m r ṙ θ̇ − m g r sin θ].
fn elastic_hand(
    s: &ElasticPendulum,
    _t: f64,
    q: &SVector<f64, 2>,
    v: &SVector<f64, 2>,
    _u: &SVector<f64, 0>,
) -> Hand<2> {
    let (m, k, r0, g) = (s.m, s.k, s.r0, s.g);
    let (r, th, rd, w) = (q[0], q[1], v[0], v[1]);
    let (sn, cs) = th.sin_cos();
    // The velocity terms of f are formed from ṙ θ̇, r θ̇² (and ṙ², r ṙ θ̇,
    // r² θ̇² in f[1]) products of sines and cosines that cancel.
    let vel0 = m * ((rd * w).abs() + r * w * w);
    let vel1 = m * (rd * rd + r * (rd * w).abs() + r * r * w * w);
    Hand {
        m: [[terms(&[m]), Val::ZERO], [Val::ZERO, terms(&[m * r * r])]],
        f: [
            terms(&[m * r * w * w, -k * r, k * r0, m * g * cs]).widen(vel0),
            terms(&[-2.0 * m * r * rd * w, -m * g * r * sn]).widen(vel1),
        ],
        t: terms(&[0.5 * m * rd * rd, 0.5 * m * r * r * w * w])
            .widen(m * (rd.abs() + r * w.abs()).powi(2)),
        v: terms(&[0.5 * k * (r - r0).powi(2), -m * g * r * cs]),
        q: [Val::ZERO, Val::ZERO],
        // The engine's ∂T/∂ṙ and ∂T/∂θ̇ form r θ̇ and ṙ terms that cancel.
        p: [
            terms(&[m * rd]).widen(m * r * w),
            terms(&[m * r * r * w]).widen(m * r * rd),
        ],
    }
}

fn elastic_lagrangian(s: &ElasticPendulum, _t: f64, q: &[f64; 2], v: &[f64; 2]) -> f64 {
    // Cartesian velocity of the bob, from x = r sin θ, y = −r cos θ.
    let (sn, cs) = q[1].sin_cos();
    let xd = v[0] * sn + q[0] * cs * v[1];
    let yd = -v[0] * cs + q[0] * sn * v[1];
    0.5 * s.m * (xd * xd + yd * yd) - 0.5 * s.k * (q[0] - s.r0).powi(2) + s.m * s.g * q[0] * cs
}

#[test]
fn elastic_pendulum_matches_the_textbook_equations() {
    check_system(7, elastic_sample, elastic_hand, elastic_lagrangian);
    let eq = ElasticPendulum::EQUATIONS;
    assert!(
        eq.contains("\nM[0][0] = m\nM[0][1] = 0\nM[1][1] = m*r^2\n"),
        "{eq}"
    );
    assert!(eq.contains("\nQ[0] = 0\nQ[1] = 0\n"), "{eq}");
}
