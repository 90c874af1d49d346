//! Textbook cart-poles (Tedrake's, and Barto, Sutton & Anderson's) against their
//! equations of motion written out by hand from the standard derivations, at
//! random parameters, times, states and inputs (see `tests/support/textbook.rs`
//! for what is checked and the tolerances).

use lagrangian::lagrangian;
use lagrangian::nalgebra::SVector;

mod support;
use support::SplitMix64;
use support::textbook::*;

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
