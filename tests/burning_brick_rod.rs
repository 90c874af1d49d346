//! A brick-rod whose thrusters burn the rods' mass, mr(t) = mr0 − rate·t:
//! explicit time dependence of the Lagrangian, against a hand derivation.
//!
//! M(t, q) is the mass matrix of `brick-rod.md` with mr = mr(t). With
//! p = M(t, q) q̇ and ṁr = −rate, the time derivative of p at fixed (q, q̇) is
//!
//! ```text
//! ∂p/∂t = (∂M/∂t) q̇ = −rate · | 2 ẋ + (l/2)(cos θ1 θ̇1 + cos θ2 θ̇2) |
//!                             | (l/2) cos θ1 ẋ + J1 θ̇1              |
//!                             | (l/2) cos θ2 ẋ + J1 θ̇2              |
//! ```
//!
//! with J1 = ∂J/∂mr = (4 l² + 3 r²) / 12, and f = f_brick-rod(mr(t)) − ∂p/∂t.
//! The forces stay in the `power` form.

use lagrangian::nalgebra::{SVector, Vector3};
use lagrangian_models::brick_rod::BurningBrickRods;

mod support;
use support::SplitMix64;

/// Engine against hand, relative to the sum of the absolute values of the
/// hand terms widened by |M| |q̇|² for the ∂L/∂q − (∂p/∂q) q̇ terms that the
/// Lagrange form builds and cancels (as in tests/support/textbook.rs).
const TOL: f64 = 1e-12;

#[test]
fn burning_brick_rod_matches_the_hand_derivation() {
    let mut rng = SplitMix64(11);
    for _ in 0..2000 {
        let p = BurningBrickRods {
            mb: rng.uniform(0.5, 5.0),
            w: rng.uniform(0.1, 1.0),
            l: rng.uniform(0.2, 2.0),
            r: rng.uniform(0.01, 0.1),
            mr0: rng.uniform(0.5, 2.0),
            rate: rng.uniform(0.0, 0.04),
            g: rng.uniform(1.0, 20.0),
        };
        // mr(t) stays positive for t ≤ 10 since rate ≤ 0.04 and mr0 ≥ 0.5.
        let t = rng.uniform(0.0, 10.0);
        let q = Vector3::from_fn(|_, _| rng.uniform(-3.0, 3.0));
        let v = Vector3::from_fn(|_, _| rng.uniform(-3.0, 3.0));
        let u = SVector::<f64, 2>::from_fn(|_, _| rng.uniform(-5.0, 5.0));
        let mr = p.mr0 - p.rate * t;
        let l = p.l;
        let j1 = (4.0 * l * l + 3.0 * p.r * p.r) / 12.0;
        let (c1, s1, c2, s2) = (q[1].cos(), q[1].sin(), q[2].cos(), q[2].sin());
        let m_hand = [
            [mb_total(&p, mr), l * mr / 2.0 * c1, l * mr / 2.0 * c2],
            [l * mr / 2.0 * c1, mr * j1, 0.0],
            [l * mr / 2.0 * c2, 0.0, mr * j1],
        ];
        let (f1, f2) = (u[0], u[1]);
        let f_terms: [Vec<f64>; 3] = [
            vec![
                l * mr / 2.0 * s1 * v[1] * v[1],
                l * mr / 2.0 * s2 * v[2] * v[2],
                f1 * c1,
                f2 * c2,
                p.rate * 2.0 * v[0],
                p.rate * l / 2.0 * (c1 * v[1] + c2 * v[2]),
            ],
            vec![
                l / 2.0 * f1,
                -l / 2.0 * mr * p.g * s1,
                p.rate * l / 2.0 * c1 * v[0],
                p.rate * j1 * v[1],
            ],
            vec![
                l / 2.0 * f2,
                -l / 2.0 * mr * p.g * s2,
                p.rate * l / 2.0 * c2 * v[0],
                p.rate * j1 * v[2],
            ],
        ];
        let m = p.mass_matrix(t, &q);
        let f = p.forcing(t, &q, &v, &u);
        let widen = (p.mb + 2.0 * mr + mr * l * l) * v.norm_squared();
        for i in 0..3 {
            for k in 0..3 {
                let scale = m_hand[i][k].abs().max(p.mb);
                assert!(
                    (m[(i, k)] - m_hand[i][k]).abs() <= TOL * scale,
                    "M[{i}][{k}] at t = {t}: engine {} hand {}",
                    m[(i, k)],
                    m_hand[i][k]
                );
            }
            let fh: f64 = f_terms[i].iter().sum();
            let scale: f64 = f_terms[i].iter().map(|x| x.abs()).sum::<f64>() + widen;
            assert!(
                (f[i] - fh).abs() <= TOL * scale,
                "f[{i}] at t = {t}: engine {} hand {fh}",
                f[i]
            );
        }
    }
}

fn mb_total(p: &BurningBrickRods, mr: f64) -> f64 {
    p.mb + 2.0 * mr
}

/// With the rate set to zero the system is the plain brick-rod of the crate.
#[test]
fn zero_rate_is_the_brick_rod() {
    let p = BurningBrickRods {
        mb: 2.0,
        w: 0.3,
        l: 1.0,
        r: 0.025,
        mr0: 0.5,
        rate: 0.0,
        g: 9.81,
    };
    let b = lagrangian_models::brick_rod::BrickRods::default();
    let q = Vector3::new(0.3, -0.4, 0.9);
    let v = Vector3::new(1.0, 2.0, -0.5);
    let u = SVector::<f64, 2>::new(0.7, -0.2);
    assert!((p.forcing(5.0, &q, &v, &u) - b.forcing(5.0, &q, &v, &u)).norm() < 1e-13);
    assert!((p.mass_matrix(5.0, &q) - b.mass_matrix(5.0, &q)).norm() < 1e-13);
}
