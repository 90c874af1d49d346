//! The flexible brick-rod declared with `integral(..)` along its rods (the
//! model the main job runs, `models::flexible::FlexibleBrickRods1..6`)
//! against the same model with every integral worked out by hand
//! (`HandFlexibleBrickRods1..6`): M, f and the energies at random states,
//! N = 1 … 6.

mod support;

use lagrangian::nalgebra::SVector;
use lagrangian::runtime::System;
use lagrangian_models::brick_rod::BrickRodParams;
use lagrangian_models::flexible::{self, FlexibleParams, Material};
use support::SplitMix64;

/// The worst entry difference of `a` and `b`, relative to the largest entry
/// of `b`.
fn relative<const R: usize, const C: usize>(
    a: &lagrangian::nalgebra::SMatrix<f64, R, C>,
    b: &lagrangian::nalgebra::SMatrix<f64, R, C>,
) -> f64 {
    (a - b).amax() / b.amax().max(f64::MIN_POSITIVE)
}

fn compare<const D: usize, S: System<D, 2>, H: System<D, 2>>(by_integral: &S, by_hand: &H) -> f64 {
    let mut rng = SplitMix64(0x5EED_F1E7 + D as u64);
    let mut worst: f64 = 0.0;
    for _ in 0..20 {
        let mut q: SVector<f64, D> = rng.vector(-1.0, 1.0);
        // Deflection amplitudes of a few centimetres, angles to ±1 rad.
        for k in 3..D {
            q[k] *= 0.05;
        }
        let v: SVector<f64, D> = rng.vector(-2.0, 2.0);
        let u: SVector<f64, 2> = rng.vector(-1.0, 1.0);
        let t = rng.uniform(0.0, 1.0);
        worst = worst
            .max(relative(
                &by_integral.mass_matrix(t, &q),
                &by_hand.mass_matrix(t, &q),
            ))
            .max(relative(
                &by_integral.forcing(t, &q, &v, &u),
                &by_hand.forcing(t, &q, &v, &u),
            ));
        for (a, b) in [
            (
                by_integral.kinetic_energy(t, &q, &v),
                by_hand.kinetic_energy(t, &q, &v),
            ),
            (
                by_integral.potential_energy(t, &q),
                by_hand.potential_energy(t, &q),
            ),
        ] {
            worst = worst.max((a - b).abs() / b.abs().max(1.0));
        }
    }
    worst
}

#[test]
fn the_integral_declaration_equals_the_hand_integrated_one() {
    // Steel rods with the brick-rod's default geometry; the rotary inertia
    // on. Both models are exact, so they differ by round-off only: the
    // bending terms are about E I / l³ ≈ 6e4 times the deflections, and
    // 1e-12 of the largest entry is far above the ulps they carry.
    let p = FlexibleParams::from_rigid(&BrickRodParams::default(), Material::Steel);
    macro_rules! check {
        ($n:literal, $int:ident, $hand:ident) => {{
            let d = compare(&flexible::$int::from(p), &flexible::$hand::from(p));
            eprintln!("N = {}: worst relative difference {d:e}", $n);
            assert!(d < 1e-12, "N = {}: {d:e}", $n);
        }};
    }
    check!(1, FlexibleBrickRods1, HandFlexibleBrickRods1);
    check!(2, FlexibleBrickRods2, HandFlexibleBrickRods2);
    check!(3, FlexibleBrickRods3, HandFlexibleBrickRods3);
    check!(4, FlexibleBrickRods4, HandFlexibleBrickRods4);
    check!(5, FlexibleBrickRods5, HandFlexibleBrickRods5);
    check!(6, FlexibleBrickRods6, HandFlexibleBrickRods6);
}
