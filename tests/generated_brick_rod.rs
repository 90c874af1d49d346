//! The `#[lagrangian]`-generated brick-rod model against the hand-written
//! equations of `brick-rod.md`.
//!
//! Tolerance: 1e-12 relative to the entry's scale, the sum of the absolute
//! values of the terms of the hand-written expression. The two evaluate the
//! same terms in a different order and grouping (a handful of roundings of
//! ~1.1e-16 each, at most a few terms per entry), so their difference is a
//! few ulp of that scale; 1e-12 leaves three orders of magnitude of margin
//! while any wrong term, coefficient or sign shows up as an O(1) error.

use lagrangian::nalgebra::{Matrix3, Vector2, Vector3};
use lagrangian::runtime::System;
use lagrangian_models::brick_rod::{self, BrickRodParams, BrickRods, HandWritten};

mod support;
use support::SplitMix64;

const TOL: f64 = 1e-12;
const SAMPLES: usize = 5000;

fn random_case(rng: &mut SplitMix64) -> (BrickRodParams, Vector3<f64>, Vector3<f64>, Vector2<f64>) {
    let p = BrickRodParams {
        mb: rng.uniform(0.1, 20.0),
        w: rng.uniform(0.01, 2.0),
        l: rng.uniform(0.05, 5.0),
        r: rng.uniform(0.001, 0.2),
        mr: rng.uniform(0.01, 10.0),
        g: rng.uniform(0.0, 30.0),
    };
    let q = Vector3::new(
        rng.uniform(-10.0, 10.0),
        rng.uniform(-7.0, 7.0),
        rng.uniform(-7.0, 7.0),
    );
    let v = Vector3::new(
        rng.uniform(-5.0, 5.0),
        rng.uniform(-10.0, 10.0),
        rng.uniform(-10.0, 10.0),
    );
    let u = Vector2::new(rng.uniform(-50.0, 50.0), rng.uniform(-50.0, 50.0));
    (p, q, v, u)
}

fn close(a: f64, b: f64, scale: f64, what: &str) {
    assert!(
        (a - b).abs() <= TOL * scale.max(f64::MIN_POSITIVE),
        "{what}: generated {a:e} vs hand-written {b:e} (scale {scale:e})"
    );
}

#[test]
fn mass_matrix_and_forcing_match_the_hand_written_equations() {
    let mut rng = SplitMix64(2026);
    for _ in 0..SAMPLES {
        let (p, q, v, u) = random_case(&mut rng);
        let gen_sys = BrickRods::from(p);
        let hand = HandWritten(p);
        let mg = gen_sys.mass_matrix(0.0, &q);
        let mh: Matrix3<f64> = brick_rod::hand_written::mass_matrix(&p, &q);
        let half_lm = p.l * p.mr / 2.0;
        let j = p.mr * (4.0 * p.l * p.l + 3.0 * p.r * p.r) / 12.0;
        let m_scale = Matrix3::new(
            p.mb + 2.0 * p.mr,
            half_lm,
            half_lm,
            half_lm,
            j,
            0.0,
            half_lm,
            0.0,
            j,
        );
        for i in 0..3 {
            for k in 0..3 {
                close(
                    mg[(i, k)],
                    mh[(i, k)],
                    m_scale[(i, k)],
                    &format!("M[{i}][{k}]"),
                );
                assert_eq!(mg[(i, k)], mg[(k, i)], "M is symmetric");
            }
        }
        assert_eq!(mg[(1, 2)], 0.0, "M[1][2] is an exact zero");

        let fg = gen_sys.forcing(0.0, &q, &v, &u);
        let fh = hand.forcing(0.0, &q, &v, &u);
        let (s1, c1) = q[1].sin_cos();
        let (s2, c2) = q[2].sin_cos();
        let f_scale = [
            half_lm * ((s1 * v[1] * v[1]).abs() + (s2 * v[2] * v[2]).abs())
                + (u[0] * c1).abs()
                + (u[1] * c2).abs(),
            p.l / 2.0 * (u[0].abs() + (p.mr * p.g * s1).abs()),
            p.l / 2.0 * (u[1].abs() + (p.mr * p.g * s2).abs()),
        ];
        for i in 0..3 {
            close(fg[i], fh[i], f_scale[i], &format!("f[{i}]"));
        }

        // The combined function computes the same values, up to the rounding
        // of additions it groups differently (its partial sums are shared
        // across M and f).
        let (m2, f2) = gen_sys.mass_matrix_and_forcing(0.0, &q, &v, &u);
        for i in 0..3 {
            for k in 0..3 {
                close(m2[(i, k)], mh[(i, k)], m_scale[(i, k)], "combined M");
            }
            close(f2[i], fh[i], f_scale[i], "combined f");
        }

        // Energies, forces and momenta.
        let e_scale =
            hand.kinetic_energy(0.0, &q, &v).abs() + 0.5 * (mh.abs() * v.abs()).dot(&v.abs());
        close(
            gen_sys.kinetic_energy(0.0, &q, &v),
            hand.kinetic_energy(0.0, &q, &v),
            e_scale,
            "T",
        );
        let v_scale = p.mr * p.g * p.l / 2.0 * (c1.abs() + c2.abs());
        close(
            gen_sys.potential_energy(0.0, &q),
            hand.potential_energy(0.0, &q),
            v_scale,
            "V",
        );
        let qg = gen_sys.generalized_forces(0.0, &q, &v, &u);
        let qh = hand.generalized_forces(0.0, &q, &v, &u);
        let q_scale = [
            (u[0] * c1).abs() + (u[1] * c2).abs(),
            p.l / 2.0 * u[0].abs(),
            p.l / 2.0 * u[1].abs(),
        ];
        for i in 0..3 {
            close(qg[i], qh[i], q_scale[i], &format!("Q[{i}]"));
        }
        let pg = gen_sys.momenta(0.0, &q, &v);
        let ph = mh * v;
        let p_scale = mh.abs() * v.abs();
        for i in 0..3 {
            close(pg[i], ph[i], p_scale[i], &format!("p[{i}]"));
        }
    }
}

#[test]
fn accelerations_match_and_fail_cleanly() {
    let mut rng = SplitMix64(7);
    for _ in 0..SAMPLES {
        let (p, q, v, u) = random_case(&mut rng);
        let a = BrickRods::from(p).accelerations(0.0, &q, &v, &u).unwrap();
        let b = HandWritten(p).accelerations(0.0, &q, &v, &u).unwrap();
        // q̈ = M⁻¹f amplifies the entry-level differences by at most cond(M)
        // (below 1e4 over these parameter ranges), so compare to 1e-8 of |q̈|.
        let m = BrickRods::from(p).mass_matrix(0.0, &q);
        let cond = m.singular_values().max() / m.singular_values().min();
        assert!(
            (a - b).norm() <= 1e-15 * cond * 1e3 * b.norm().max(1e-300),
            "{a} vs {b}"
        );
    }
    // A massless system has a singular mass matrix: an error, not NaN.
    let p = BrickRodParams {
        mb: 0.0,
        mr: 0.0,
        ..BrickRodParams::default()
    };
    let r = BrickRods::from(p).accelerations(
        0.0,
        &Vector3::zeros(),
        &Vector3::zeros(),
        &Vector2::zeros(),
    );
    assert_eq!(
        r,
        Err(lagrangian::runtime::MassMatrixError::NotPositiveDefinite)
    );
}

#[test]
fn equations_are_published_as_text_latex_and_rust() {
    assert!(
        BrickRods::EQUATIONS.contains("M[1][2] = 0"),
        "{}",
        BrickRods::EQUATIONS
    );
    assert!(
        BrickRods::EQUATIONS.contains("M[0][0] = mb + 2*mr"),
        "{}",
        BrickRods::EQUATIONS
    );
    assert!(BrickRods::EQUATIONS_LATEX.starts_with("\\begin{aligned}"));
    assert!(BrickRods::GENERATED_RUST.contains("pub fn mass_matrix"));
    assert!(BrickRods::GENERATED_RUST.contains("sin_cos()"));
    for bad in ["0.0 *", "1.0 *", "* 1.0", "* 0.0"] {
        assert!(
            !BrickRods::GENERATED_RUST.contains(bad),
            "`{bad}` in generated code"
        );
    }
    assert_eq!(
        <BrickRods as System<3, 2>>::COORDINATES,
        ["x", "theta1", "theta2"]
    );
    assert_eq!(BrickRods::INPUTS, ["f1", "f2"]);
}
