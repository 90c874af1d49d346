//! Textbook systems declared through `#[lagrangian]`, against their equations
//! of motion written out by hand from the standard derivations.
//!
//! Every system is checked at `SAMPLES` random parameters, times, states and
//! inputs (seeded SplitMix64): M (and its symmetry), f, T, V, Q, the momenta
//! p = ∂L/∂q̇ and the accelerations. Entries that are identically zero in the
//! hand equations must come out as exact `0.0`. The hand equations are
//! themselves cross-checked against finite differences of a hand-written
//! Lagrangian, so a mistake in them cannot hide behind a matching mistake in
//! the engine.
//!
//! Tolerance (engine against hand): `TOL` = 1e-12 relative to a per-entry
//! scale, the sum of the absolute values of the hand-written terms, widened
//! where noted to the terms the Lagrange form computes before they cancel
//! (the engine does not simplify ∂L/∂q − (∂p/∂q) q̇, so e.g. the
//! θ̇₁² sinθ₁ cosθ₁ terms of the double pendulum are formed and cancel in
//! floating point; their rounding is relative to their own size, not to the
//! result's). Both sides evaluate the same terms in a different order and
//! grouping, a few roundings of ~1.1e-16 each, so the difference is a few ulp
//! of that scale: 1e-12 leaves three orders of magnitude of margin, while a
//! wrong term, coefficient or sign shows up as an O(1) relative error.

use lagrangian::nalgebra::{SMatrix, SVector};
use lagrangian::{System, lagrangian};

mod support;
use support::SplitMix64;

const TOL: f64 = 1e-12;
const SAMPLES: usize = 2000;

/// A hand-written value with the scale its error is measured against.
///
/// A scale of exactly 0 marks an identically zero entry: the engine must
/// return an exact `0.0` there.
#[derive(Debug, Clone, Copy)]
struct Val {
    x: f64,
    scale: f64,
}

impl Val {
    const ZERO: Val = Val { x: 0.0, scale: 0.0 };

    /// Widens the scale by `extra` (terms that cancel in the derived form).
    fn widen(self, extra: f64) -> Val {
        Val {
            scale: self.scale + extra.abs(),
            ..self
        }
    }
}

/// The sum of `terms`, with the sum of their absolute values as scale.
fn terms(terms: &[f64]) -> Val {
    Val {
        x: terms.iter().sum(),
        scale: terms.iter().map(|t| t.abs()).sum(),
    }
}

/// The hand-written equations of a system at one state.
struct Hand<const N: usize> {
    m: [[Val; N]; N],
    f: [Val; N],
    t: Val,
    v: Val,
    q: [Val; N],
    p: [Val; N],
}

fn close(got: f64, want: Val, tol: f64, what: &str) {
    if want.scale == 0.0 {
        assert_eq!(want.x, 0.0, "{what}: a zero scale marks a zero entry");
        assert!(
            got == 0.0,
            "{what}: {got:e} where the hand equations have an exact zero"
        );
        return;
    }
    let rel = (got - want.x).abs() / want.scale;
    assert!(
        rel <= tol,
        "{what}: {got:e} vs hand-written {:e} (scale {:e}, relative error {rel:e})",
        want.x,
        want.scale
    );
}

/// The values of `hand` as a matrix and vector.
fn hand_m_f<const N: usize>(h: &Hand<N>) -> (SMatrix<f64, N, N>, SVector<f64, N>) {
    (
        SMatrix::from_fn(|i, j| h.m[i][j].x),
        SVector::from_fn(|i, _| h.f[i].x),
    )
}

/// A hand-written Lagrangian L(t, q, q̇).
type Lagrangian<'a, const N: usize> = &'a dyn Fn(f64, &[f64; N], &[f64; N]) -> f64;

/// Lagrange's equation by finite differences of a hand-written L(t, q, q̇):
/// M = ∂²L/∂q̇², f = Q + ∂L/∂q − (∂²L/∂q̇∂q) q̇ − ∂²L/∂q̇∂t, and p = ∂L/∂q̇.
///
/// Every T here is a quadratic polynomial in q̇, so central differences in q̇
/// are exact up to rounding for any step: unit steps keep that rounding at
/// eps·|L|. Derivatives in t and q use central differences with step `H`,
/// truncation ~H²/6 of the third derivative (~1e-11 relative) and rounding
/// ~eps·|L|/H (~2e-11·|L|).
fn finite_differences<const N: usize>(
    lag: Lagrangian<N>,
    forces: [f64; N],
    t: f64,
    q: [f64; N],
    v: [f64; N],
) -> ([[f64; N]; N], [f64; N], [f64; N]) {
    const H: f64 = 1e-5;
    let shifted = |x: [f64; N], i: usize, d: f64| {
        let mut y = x;
        y[i] += d;
        y
    };
    let p = |t: f64, q: &[f64; N], v: &[f64; N], i: usize| {
        (lag(t, q, &shifted(*v, i, 1.0)) - lag(t, q, &shifted(*v, i, -1.0))) / 2.0
    };
    let mut m = [[0.0; N]; N];
    let mut f = [0.0; N];
    let mut mom = [0.0; N];
    for i in 0..N {
        mom[i] = p(t, &q, &v, i);
        m[i] = std::array::from_fn(|j| {
            (p(t, &q, &shifted(v, j, 1.0), i) - p(t, &q, &shifted(v, j, -1.0), i)) / 2.0
        });
        let dl_dq = (lag(t, &shifted(q, i, H), &v) - lag(t, &shifted(q, i, -H), &v)) / (2.0 * H);
        let dp_dt = (p(t + H, &q, &v, i) - p(t - H, &q, &v, i)) / (2.0 * H);
        let dp_dq_v: f64 = (0..N)
            .map(|j| {
                (p(t, &shifted(q, j, H), &v, i) - p(t, &shifted(q, j, -H), &v, i)) / (2.0 * H)
                    * v[j]
            })
            .sum();
        f[i] = forces[i] + dl_dq - dp_dq_v - dp_dt;
    }
    (m, f, mom)
}

/// Checks `sys` against `hand` at `SAMPLES` random cases, and `hand` against
/// finite differences of `lag`.
fn check_system<S, const N: usize, const K: usize>(
    seed: u64,
    sample: impl Fn(&mut SplitMix64) -> (S, f64, SVector<f64, N>, SVector<f64, N>, SVector<f64, K>),
    hand: impl Fn(&S, f64, &SVector<f64, N>, &SVector<f64, N>, &SVector<f64, K>) -> Hand<N>,
    lag: impl Fn(&S, f64, &[f64; N], &[f64; N]) -> f64,
) where
    S: System<N, K>,
{
    // Finite differences against hand: errors of ~1e-11 relative to |T| + |V|
    // (see `finite_differences`) plus ~1e-11 of the entry; 1e-7 of the entry
    // scale plus |T| + |V| (parameters are O(1) in SI units, so joules are
    // commensurate with the entries) leaves a wide margin, while a wrong term
    // in the hand equations is an O(1) error.
    const FD_TOL: f64 = 1e-7;
    let mut rng = SplitMix64(seed);
    for _ in 0..SAMPLES {
        let (sys, t, q, v, u) = sample(&mut rng);
        let h = hand(&sys, t, &q, &v, &u);

        let m = sys.mass_matrix(t, &q);
        for i in 0..N {
            for j in 0..N {
                close(m[(i, j)], h.m[i][j], TOL, &format!("M[{i}][{j}]"));
                assert_eq!(m[(i, j)], m[(j, i)], "M is symmetric");
            }
        }
        let f = sys.forcing(t, &q, &v, &u);
        for i in 0..N {
            close(f[i], h.f[i], TOL, &format!("f[{i}]"));
        }
        let (m2, f2) = sys.mass_matrix_and_forcing(t, &q, &v, &u);
        // The same values up to the rounding of additions grouped
        // differently (partial sums shared across M and f).
        for i in 0..N {
            for j in 0..N {
                close(m2[(i, j)], h.m[i][j], TOL, &format!("combined M[{i}][{j}]"));
            }
            close(f2[i], h.f[i], TOL, &format!("combined f[{i}]"));
        }
        close(sys.kinetic_energy(t, &q, &v), h.t, TOL, "T");
        close(sys.potential_energy(t, &q), h.v, TOL, "V");
        let gq = sys.generalized_forces(t, &q, &v, &u);
        let p = sys.momenta(t, &q, &v);
        for i in 0..N {
            close(gq[i], h.q[i], TOL, &format!("Q[{i}]"));
            close(p[i], h.p[i], TOL, &format!("p[{i}]"));
        }

        // q̈ = M⁻¹f. Each side's M and f are within TOL of their scales (just
        // checked), and each solve is backward stable (a perturbation of a few
        // eps·|M|); first-order perturbation then bounds the difference by
        // ‖M⁻¹‖ (2·TOL‖f scale‖ + (2·TOL‖M scale‖ + 1e-14‖M‖)‖q̈‖).
        let (mh, fh) = hand_m_f(&h);
        let minv = mh.try_inverse().expect("hand M is invertible");
        let ah = minv * fh;
        let a = sys
            .accelerations(t, &q, &v, &u)
            .expect("M is positive definite");
        let m_scale = SMatrix::<f64, N, N>::from_fn(|i, j| h.m[i][j].scale).norm();
        let f_scale = SVector::<f64, N>::from_fn(|i, _| h.f[i].scale).norm();
        let bound = minv.norm()
            * (2.0 * TOL * f_scale + (2.0 * TOL * m_scale + 1e-14 * mh.norm()) * ah.norm());
        let rel = (a - ah).norm() / bound;
        assert!(rel <= 1.0, "q̈: {a} vs hand-written {ah} (bound {bound:e})");

        // The hand equations against finite differences of the hand L.
        let arr = |x: &SVector<f64, N>| -> [f64; N] { std::array::from_fn(|i| x[i]) };
        let hq: [f64; N] = std::array::from_fn(|i| h.q[i].x);
        let (mf, ff, pf) =
            finite_differences(&|t, q, v| lag(&sys, t, q, v), hq, t, arr(&q), arr(&v));
        let energy = h.t.x.abs() + h.v.x.abs();
        let widen = |x: Val| x.widen(energy);
        for i in 0..N {
            for (j, (&fd, &want)) in mf[i].iter().zip(&h.m[i]).enumerate() {
                close(fd, widen(want), FD_TOL, &format!("FD M[{i}][{j}]"));
            }
            close(ff[i], widen(h.f[i]), FD_TOL, &format!("FD f[{i}]"));
            close(pf[i], widen(h.p[i]), FD_TOL, &format!("FD p[{i}]"));
        }
    }
}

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

type Case2<S> = (S, f64, SVector<f64, 2>, SVector<f64, 2>, SVector<f64, 0>);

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

// ---------------------------------------------------------------------------
// 3. Cart-pole (Tedrake, Underactuated Robotics): cart mass mc on a rail,
//    force F through `power = F * dt(x)`, pole a point mass mp at distance l
//    on a massless rod, θ from the downward vertical.

#[lagrangian(
    coordinates(x, theta),
    inputs(force),
    let bob = [x + l * theta.sin(), -l * theta.cos()],
    kinetic = 0.5 * mc * dt(x).powi(2) + 0.5 * mp * dt(bob).norm_squared(),
    potential = mp * g * bob[1],
    power = force * dt(x),
)]
#[derive(Debug, Clone, Copy)]
struct CartPole {
    mc: f64,
    mp: f64,
    l: f64,
    g: f64,
}

type Case2u<S> = (S, f64, SVector<f64, 2>, SVector<f64, 2>, SVector<f64, 1>);

fn cart_pole_sample(rng: &mut SplitMix64) -> Case2u<CartPole> {
    let s = CartPole {
        mc: rng.uniform(0.1, 10.0),
        mp: rng.uniform(0.1, 10.0),
        l: rng.uniform(0.1, 3.0),
        g: rng.uniform(0.0, 20.0),
    };
    let q = SVector::from([rng.uniform(-10.0, 10.0), rng.uniform(-7.0, 7.0)]);
    (
        s,
        rng.uniform(0.0, 100.0),
        q,
        rng.vector(-10.0, 10.0),
        rng.vector(-50.0, 50.0),
    )
}

/// M = [[mc+mp, mp l cos θ], [mp l cos θ, mp l²]],
/// f = [F + mp l θ̇² sin θ, −mp g l sin θ], Q = [F, 0].
fn cart_pole_hand(
    s: &CartPole,
    _t: f64,
    q: &SVector<f64, 2>,
    v: &SVector<f64, 2>,
    u: &SVector<f64, 1>,
) -> Hand<2> {
    let (mc, mp, l, g) = (s.mc, s.mp, s.l, s.g);
    let (sn, cs) = q[1].sin_cos();
    let (xd, w, force) = (v[0], v[1], u[0]);
    let m11 = terms(&[mc, mp]);
    let m12 = terms(&[mp * l * cs]);
    let m22 = terms(&[mp * l * l]);
    Hand {
        m: [[m11, m12], [m12, m22]],
        f: [
            terms(&[force, mp * l * w * w * sn]),
            terms(&[-mp * g * l * sn]),
        ],
        // T = ½(mc+mp)ẋ² + mp l cos θ ẋθ̇ + ½ mp l² θ̇²; the engine squares
        // ẋ + l θ̇ cos θ, whose rounding is relative to (|ẋ| + l|θ̇|)².
        t: terms(&[
            0.5 * mc * xd * xd,
            0.5 * mp * xd * xd,
            mp * l * cs * xd * w,
            0.5 * mp * l * l * w * w,
        ])
        .widen(mp * (xd.abs() + l * w.abs()).powi(2)),
        v: terms(&[-mp * g * l * cs]),
        q: [terms(&[force]), Val::ZERO],
        p: [
            terms(&[(mc + mp) * xd, mp * l * cs * w]),
            terms(&[mp * l * cs * xd, mp * l * l * w]).widen(mp * l * (xd.abs() + l * w.abs())),
        ],
    }
}

fn cart_pole_lagrangian(s: &CartPole, _t: f64, q: &[f64; 2], v: &[f64; 2]) -> f64 {
    let bob = [v[0] + s.l * q[1].cos() * v[1], s.l * q[1].sin() * v[1]];
    0.5 * s.mc * v[0] * v[0]
        + 0.5 * s.mp * (bob[0] * bob[0] + bob[1] * bob[1])
        + s.mp * s.g * s.l * q[1].cos()
}

#[test]
fn cart_pole_matches_tedrake() {
    check_system(3, cart_pole_sample, cart_pole_hand, cart_pole_lagrangian);
    let eq = CartPole::EQUATIONS;
    assert!(eq.contains("\nM[0][1] = mp*l*cos(theta)\n"), "{eq}");
    assert!(
        eq.contains("\nf[0] = force + mp*l*theta_dot^2*sin(theta)\n"),
        "{eq}"
    );
    assert!(eq.contains("\nQ[0] = force\nQ[1] = 0\n"), "{eq}");
    assert_eq!(CartPole::COORDINATES, ["x", "theta"]);
    assert_eq!(CartPole::INPUTS, ["force"]);
}

// 3b. Cart-pole of Barto, Sutton & Anderson (1983): the pole a uniform rod of
//     mass mp and half-length l (centre at distance l, inertia mp (2l)²/12),
//     θ from the upward vertical.

#[lagrangian(
    coordinates(x, theta),
    inputs(force),
    let centre = [x + l * theta.sin(), l * theta.cos()],
    kinetic = 0.5 * mc * dt(x).powi(2)
        + 0.5 * mp * dt(centre).norm_squared()
        + 0.5 * (mp * (2.0 * l).powi(2) / 12.0) * dt(theta).powi(2),
    potential = mp * g * centre[1],
    power = force * dt(x),
)]
#[derive(Debug, Clone, Copy)]
struct CartPoleRod {
    mc: f64,
    mp: f64,
    l: f64,
    g: f64,
}

fn cart_pole_rod_sample(rng: &mut SplitMix64) -> Case2u<CartPoleRod> {
    let (s, t, q, v, u) = cart_pole_sample(rng);
    let s = CartPoleRod {
        mc: s.mc,
        mp: s.mp,
        l: s.l,
        g: s.g,
    };
    (s, t, q, v, u)
}

/// M = [[mc+mp, mp l cos θ], [mp l cos θ, (4/3) mp l²]],
/// f = [F + mp l θ̇² sin θ, mp g l sin θ], Q = [F, 0].
fn cart_pole_rod_hand(
    s: &CartPoleRod,
    _t: f64,
    q: &SVector<f64, 2>,
    v: &SVector<f64, 2>,
    u: &SVector<f64, 1>,
) -> Hand<2> {
    let (mc, mp, l, g) = (s.mc, s.mp, s.l, s.g);
    let (sn, cs) = q[1].sin_cos();
    let (xd, w, force) = (v[0], v[1], u[0]);
    let m11 = terms(&[mc, mp]);
    let m12 = terms(&[mp * l * cs]);
    let m22 = terms(&[mp * l * l, mp * l * l / 3.0]);
    Hand {
        m: [[m11, m12], [m12, m22]],
        f: [
            terms(&[force, mp * l * w * w * sn]),
            terms(&[mp * g * l * sn]),
        ],
        t: terms(&[
            0.5 * mc * xd * xd,
            0.5 * mp * xd * xd,
            mp * l * cs * xd * w,
            0.5 * mp * l * l * w * w,
            mp * l * l * w * w / 6.0,
        ])
        .widen(mp * (xd.abs() + l * w.abs()).powi(2)),
        v: terms(&[mp * g * l * cs]),
        q: [terms(&[force]), Val::ZERO],
        p: [
            terms(&[(mc + mp) * xd, mp * l * cs * w]),
            terms(&[mp * l * cs * xd, mp * l * l * w, mp * l * l * w / 3.0])
                .widen(mp * l * (xd.abs() + l * w.abs())),
        ],
    }
}

fn cart_pole_rod_lagrangian(s: &CartPoleRod, _t: f64, q: &[f64; 2], v: &[f64; 2]) -> f64 {
    let c = [v[0] + s.l * q[1].cos() * v[1], -s.l * q[1].sin() * v[1]];
    0.5 * s.mc * v[0] * v[0]
        + 0.5 * s.mp * (c[0] * c[0] + c[1] * c[1])
        + 0.5 * s.mp * (2.0 * s.l).powi(2) / 12.0 * v[1] * v[1]
        - s.mp * s.g * s.l * q[1].cos()
}

#[test]
fn cart_pole_rod_matches_the_textbook_equations() {
    check_system(
        4,
        cart_pole_rod_sample,
        cart_pole_rod_hand,
        cart_pole_rod_lagrangian,
    );
    let eq = CartPoleRod::EQUATIONS;
    assert!(eq.contains("\nM[1][1] = 4/3*mp*l^2\n"), "{eq}");
    assert!(eq.contains("\nf[1] = mp*l*g*sin(theta)"), "{eq}");
}

#[test]
fn cart_pole_rod_accelerations_match_barto_sutton_anderson() {
    // Barto, Sutton & Anderson (1983), frictionless:
    //   θ̈ = (g sin θ + cos θ (−F − mp l θ̇² sin θ)/(mc+mp))
    //       / (l (4/3 − mp cos²θ/(mc+mp))),
    //   ẍ = (F + mp l (θ̇² sin θ − θ̈ cos θ))/(mc+mp).
    // The closed form and the Cholesky solve differ by rounding amplified by
    // at most cond(M) (computed per case), times the scale of the terms of
    // each formula; 1e-13·cond (cond ≥ 1) is ~100 times the largest error seen,
    // 1.3e-15 of the scale.
    let mut rng = SplitMix64(5);
    for _ in 0..SAMPLES {
        let (s, t, q, v, u) = cart_pole_rod_sample(&mut rng);
        let (mc, mp, l, g) = (s.mc, s.mp, s.l, s.g);
        let (sn, cs) = q[1].sin_cos();
        let (w, force) = (v[1], u[0]);
        let total = mc + mp;
        let den = l * (4.0 / 3.0 - mp * cs * cs / total);
        let num = terms(&[g * sn, cs * (-force - mp * l * w * w * sn) / total]);
        let th_dd = Val {
            x: num.x / den,
            scale: num.scale / den,
        };
        let x_dd = terms(&[
            force / total,
            mp * l * w * w * sn / total,
            -mp * l * th_dd.x * cs / total,
        ])
        .widen(mp * l * th_dd.scale / total);
        let a = s.accelerations(t, &q, &v, &u).unwrap();
        let m = s.mass_matrix(t, &q);
        let sv = m.singular_values();
        let cond = sv.max() / sv.min();
        close(a[0], x_dd, 1e-13 * cond, "ẍ");
        close(a[1], th_dd, 1e-13 * cond, "θ̈");
    }
}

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
