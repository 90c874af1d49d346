//! The generated code names everything by absolute path and keeps its own
//! locals apart from the user's names (after serde's `test_gen.rs`): prelude
//! names are shadowed around the macro uses, and the declarations use names
//! the generated code also uses internally (`q`, `u`, `v`, `tmp0`, `m`,
//! `f`; a parameter named like a velocity, `x_dot`, is refused since it would
//! mean two things). It must compile, warning-free, and give the right equations.
#![deny(warnings)]
#![allow(dead_code)]

// Shadow prelude items: the generated code must not use them unqualified.
struct Result;
struct Option;
struct Vec;
struct Box;
struct String;
struct Clone;
struct Copy;
struct Default;
struct Some;
struct None;
struct Ok;
struct Err;
struct SVector;
struct SMatrix;
mod nalgebra {}
mod runtime {}
mod __private {}

use lagrangian::lagrangian;

/// Two masses on springs, with every name the generated code uses inside:
/// coordinates `x` and `u`, input `v`, parameters `q` (mass of `x`), `m`
/// (mass of `u`), `tmp0` (spring to the wall), `tmp2` (spring between the
/// masses), `tmp3` (damper on `x`) and `f` (a constant force on `u`).
#[lagrangian(
    coordinates(x, u),
    inputs(v),
    let tmp1 = u - x,
    kinetic = 0.5 * q * dt(x).powi(2) + 0.5 * m * dt(u).powi(2),
    potential = 0.5 * tmp0 * x * x + 0.5 * tmp2 * tmp1 * tmp1 - f * u,
    power = v * dt(u),
    dissipation = 0.5 * tmp3 * dt(x).powi(2),
)]
pub struct Names {
    pub q: f64,
    pub m: f64,
    pub tmp0: f64,
    pub tmp2: f64,
    pub tmp3: f64,
    pub f: f64,
}

/// A struct named like the runtime's trait, in a module of its own.
mod shadow {
    use lagrangian::lagrangian;

    /// A mass on a spring whose struct is named `System`.
    #[lagrangian(
        coordinates(x),
        kinetic = 0.5 * mass * dt(x).powi(2),
        potential = 0.5 * k * x * x,
    )]
    pub struct System {
        pub mass: f64,
        pub k: f64,
    }
}

const P: Names = Names {
    q: 2.0,
    m: 3.0,
    tmp0: 5.0,
    tmp2: 7.0,
    tmp3: 0.5,
    f: 1.5,
};

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * (1.0 + b.abs())
}

#[test]
fn equations_are_the_hand_written_ones() {
    use lagrangian::nalgebra::{Matrix2, Vector1, Vector2};

    let (x, u, xd, ud, v) = (0.3, -0.7, 1.1, -0.4, 2.5);
    let q = Vector2::new(x, u);
    let dq = Vector2::new(xd, ud);
    let input = Vector1::new(v);

    let m = P.mass_matrix(0.0, &q);
    assert_eq!(m, Matrix2::new(P.q, 0.0, 0.0, P.m));

    let want = Vector2::new(
        -P.tmp0 * x + P.tmp2 * (u - x) - P.tmp3 * xd,
        -P.tmp2 * (u - x) + P.f + v,
    );
    let f = P.forcing(0.0, &q, &dq, &input);
    for i in 0..2 {
        assert!(close(f[i], want[i]), "f[{i}] = {}, want {}", f[i], want[i]);
    }
    let (m2, f2) = P.mass_matrix_and_forcing(0.0, &q, &dq, &input);
    assert_eq!(m2, m);
    for i in 0..2 {
        assert!(
            close(f2[i], want[i]),
            "combined f[{i}] = {}, want {}",
            f2[i],
            want[i]
        );
    }

    let t = 0.5 * P.q * xd * xd + 0.5 * P.m * ud * ud;
    assert!(close(P.kinetic_energy(0.0, &q, &dq), t));
    let pot = 0.5 * P.tmp0 * x * x + 0.5 * P.tmp2 * (u - x) * (u - x) - P.f * u;
    assert!(close(P.potential_energy(0.0, &q), pot));
    let forces = P.generalized_forces(0.0, &q, &dq, &input);
    assert!(close(forces[0], -P.tmp3 * xd) && close(forces[1], v));
    let p = P.momenta(0.0, &q, &dq);
    assert!(close(p[0], P.q * xd) && close(p[1], P.m * ud));

    let a = P.accelerations(0.0, &q, &dq, &input).unwrap();
    assert!(close(a[0], want[0] / P.q) && close(a[1], want[1] / P.m));
    // The same through the trait.
    let a2 = lagrangian::runtime::System::accelerations(&P, 0.0, &q, &dq, &input).unwrap();
    assert_eq!(a, a2);
    assert_eq!(
        <Names as lagrangian::runtime::System<2, 1>>::COORDINATES,
        ["x", "u"]
    );
    assert_eq!(Names::INPUTS, ["v"]);
}

#[test]
fn a_struct_named_system() {
    use lagrangian::nalgebra::{SVector as Vector, Vector1};

    let s = shadow::System { mass: 2.0, k: 8.0 };
    let q = Vector1::new(0.25);
    // No inputs: the inherent methods take no `u`; the trait keeps it.
    let f = s.forcing(0.0, &q, &Vector1::zeros());
    assert!(close(f[0], -8.0 * 0.25));
    assert_eq!(s.mass_matrix(0.0, &q)[(0, 0)], 2.0);
    let a = <shadow::System as lagrangian::runtime::System<1, 0>>::accelerations(
        &s,
        0.0,
        &q,
        &Vector1::zeros(),
        &Vector::<f64, 0>::zeros(),
    )
    .unwrap();
    assert!(close(a[0], -1.0));
}
