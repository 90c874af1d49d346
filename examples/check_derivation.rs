//! Checks a hand derivation of the brick-rod's equations of motion against
//! the ones `#[lagrangian]` derives, as a student would after working them
//! out on paper from `brick-rod.md`.
//!
//! The hand derivation below has three mistakes, of the kinds students make:
//! the rod's centre of mass taken at its end (M[0][1] lacks a factor ½), the
//! rod's inertia about its pivot taken as a thin rod's, m l²/3 (the radius
//! term is missing from M[1][1] and M[2][2]), and the third row of f copied
//! from the second without changing the rod. The report names each wrong
//! entry, what the numbers say about it, the state where it is worst and the
//! derived expression beside it; the correct hand derivation
//! (`models::brick_rod::HandWritten`) then passes.
//!
//! ```text
//! cargo run --release --example check_derivation
//! ```

use lagrangian::nalgebra::{Matrix3, Vector2, Vector3};
use lagrangian::runtime::check::{Check, CheckError, Parameters, equations};
use lagrangian_models::brick_rod::{BrickRodParams, BrickRods, HandWritten};

/// The student's mass matrix.
fn mass_matrix(p: &BrickRodParams, q: &Vector3<f64>) -> Matrix3<f64> {
    let (mb, l, mr) = (p.mb, p.l, p.mr);
    // Mistake: the rod's centre of mass at distance l from the pivot, not l/2.
    let c1 = l * mr * q[1].cos();
    let c2 = 0.5 * l * mr * q[2].cos();
    // Mistake: a thin rod about its end, mr l²/3, without the radius.
    let j = mr * l * l / 3.0;
    #[rustfmt::skip]
    let m = Matrix3::new(
        mb + 2.0 * mr, c1,  c2,
        c1,            j,   0.0,
        c2,            0.0, j,
    );
    m
}

/// The student's right-hand side.
fn forcing(
    p: &BrickRodParams,
    q: &Vector3<f64>,
    v: &Vector3<f64>,
    u: &Vector2<f64>,
) -> Vector3<f64> {
    let (l, mr, g) = (p.l, p.mr, p.g);
    let (s1, c1) = q[1].sin_cos();
    let (s2, c2) = q[2].sin_cos();
    let (f1, f2) = (u[0], u[1]);
    Vector3::new(
        0.5 * l * mr * (s1 * v[1] * v[1] + s2 * v[2] * v[2]) + f1 * c1 + f2 * c2,
        0.5 * l * (f1 - mr * g * s1),
        // Mistake: copied from the line above.
        0.5 * l * (f1 - mr * g * s1),
    )
}

/// The parameters of one sample.
fn params(p: &Parameters) -> BrickRodParams {
    BrickRodParams {
        mb: p["mb"],
        w: p["w"],
        l: p["l"],
        r: p["r"],
        mr: p["mr"],
        g: p["g"],
    }
}

fn main() -> Result<(), CheckError> {
    use std::f64::consts::PI;
    // Parameters over wide ranges around the defaults of `brick-rod.md`,
    // so that every term is visible (the radius term of J is 3r²/4l² of it).
    let check = Check::builder()
        .coordinates([-5.0..5.0, -PI..PI, -PI..PI])
        .velocities([-3.0..3.0, -6.0..6.0, -6.0..6.0])
        .inputs([-2.0..2.0, -2.0..2.0])
        .parameter("mb", 0.5..5.0)
        .parameter("w", 0.1..0.5)
        .parameter("l", 0.3..2.0)
        .parameter("r", 0.01..0.2)
        .parameter("mr", 0.1..2.0)
        .parameter("g", 9.0..10.0)
        .seed(1)
        .samples(500)
        .build()?;

    let report = check.run(|p| {
        let p = params(p);
        let hand = equations(
            move |_t, q: &Vector3<f64>| mass_matrix(&p, q),
            move |_t, q: &Vector3<f64>, v: &Vector3<f64>, u: &Vector2<f64>| forcing(&p, q, v, u),
        );
        (BrickRods::from(p), hand)
    });
    println!("The hand derivation with three mistakes:\n{report}\n");

    let correct = check.run(|p| {
        let p = params(p);
        (BrickRods::from(p), HandWritten(p))
    });
    println!("The hand-written equations of brick-rod.md:\n{correct}");
    Ok(())
}
