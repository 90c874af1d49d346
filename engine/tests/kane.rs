//! The forcing of declarations with `rigid_body(..)` terms, formed body by
//! body (Kane's method, `engine/src/kane.rs`), against the Lagrangian
//! forcing of the same energy written out without `rigid_body` (½ m |ṗ|² +
//! ½ ωᵀ I ω by hand, which no body is recorded for): M and f at random
//! states, relative to the largest entry, within 1e-11 (both are sums of
//! the same terms regrouped; round-off is about 1e-15 of the largest term,
//! the bound leaves four digits of slack for cancellation). Also that the
//! body-by-body route is the one taken where it is smaller.

use lagrangian_engine::Derived;
use lagrangian_engine::emit::Program;
use lagrangian_engine::expand::ForcingRoute;
use lagrangian_engine::expr::Sym;
use proc_macro2::TokenStream;
use quote::quote;

fn derived(attr: TokenStream, item: &TokenStream) -> Derived {
    match Derived::new(attr, item.clone()) {
        Ok(d) => d,
        Err(f) => panic!("unexpected error: {}", f.error),
    }
}

/// A seeded generator of values in [lo, hi).
struct Rng(u64);

impl Rng {
    fn next(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
}

/// M (dense) and f of `d` at a state.
fn mass_and_forcing(d: &Derived, env: &dyn Fn(Sym) -> f64) -> (Vec<f64>, Vec<f64>) {
    let eq = &d.equations;
    let mass: Vec<_> = eq.mass.to_dense().into_iter().flatten().collect();
    let values = d
        .graph
        .eval_all(&[mass.clone(), eq.forcing.clone()].concat(), env);
    let at = |ids: &[lagrangian_engine::expr::Id]| -> Vec<f64> {
        ids.iter().map(|id| values[id.0 as usize]).collect()
    };
    (at(&mass), at(&eq.forcing))
}

fn forcing_ops(d: &Derived) -> usize {
    Program::new(&d.graph, &d.equations.forcing).op_count()
}

/// Compares the declaration `with_bodies` against `by_hand` at 50 states.
fn agree(with_bodies: TokenStream, by_hand: TokenStream, item: TokenStream) -> (Derived, Derived) {
    let a = derived(with_bodies, &item);
    let b = derived(by_hand, &item);
    let (n, params, inputs) = (
        a.model.coords.len(),
        a.model.params.len(),
        a.model.inputs.len(),
    );
    let mut rng = Rng(0x5eed);
    let mut worst = 0.0f64;
    for _ in 0..50 {
        let p: Vec<f64> = (0..params).map(|_| rng.next(0.5, 2.0)).collect();
        let x: Vec<f64> = (0..2 * n + inputs).map(|_| rng.next(-2.0, 2.0)).collect();
        let t = rng.next(0.0, 3.0);
        let env = |s: Sym| match s {
            Sym::Time => t,
            Sym::Param(i) => p[i as usize],
            Sym::Coord(i) => x[i as usize],
            Sym::Vel(i) => x[n + i as usize],
            Sym::Input(i) => x[2 * n + i as usize],
            Sym::Var(_) => unreachable!("no integral here"),
        };
        let (ma, fa) = mass_and_forcing(&a, &env);
        let (mb, fb) = mass_and_forcing(&b, &env);
        let scale = |v: &[f64]| v.iter().fold(1e-300f64, |m, x| m.max(x.abs()));
        for (got, want) in [(&ma, &mb), (&fa, &fb)] {
            let s = scale(want);
            for (g, w) in got.iter().zip(want.iter()) {
                worst = worst.max((g - w).abs() / s);
            }
        }
    }
    assert!(
        worst < 1e-11,
        "M, f differ by {worst:e} of the largest entry"
    );
    (a, b)
}

fn double_pendulum(kinetic: TokenStream) -> TokenStream {
    quote!(
        coordinates(a1, b1, a2, b2),
        let r1 = rot_y(a1) * rot_x(b1),
        let r2 = r1 * rot_y(a2) * rot_x(b2),
        let down = [0.0, 0.0, -1.0],
        let c1 = 0.5 * l1 * (r1 * down),
        let c2 = l1 * (r1 * down) + 0.5 * l2 * (r2 * down),
        let i1 = diag(j1, j1, k1),
        let i2 = diag(j2, j2, k2),
        kinetic = #kinetic,
        potential = g * (m1 * c1[2] + m2 * c2[2]),
    )
}

fn by_hand(m: TokenStream, i: TokenStream, r: TokenStream, p: TokenStream) -> TokenStream {
    quote!((0.5 * #m * dt(#p).norm_squared()
        + 0.5 * body_angular_velocity(#r).dot(#i * body_angular_velocity(#r))))
}

#[test]
fn double_pendulum_of_rods_on_universal_joints() {
    let item = quote!(
        pub struct Dp {
            pub m1: f64,
            pub m2: f64,
            pub l1: f64,
            pub l2: f64,
            pub j1: f64,
            pub j2: f64,
            pub k1: f64,
            pub k2: f64,
            pub g: f64,
        }
    );
    let bodies = double_pendulum(quote!(
        rigid_body(m1, i1, r1, c1) + rigid_body(m2, i2, r2, c2)
    ));
    let b1 = by_hand(quote!(m1), quote!(i1), quote!(r1), quote!(c1));
    let b2 = by_hand(quote!(m2), quote!(i2), quote!(r2), quote!(c2));
    let hand = double_pendulum(quote!(#b1 + #b2));
    let (a, b) = agree(bodies, hand, item);
    assert_eq!(a.forcing_route, ForcingRoute::Bodies);
    assert_eq!(b.forcing_route, ForcingRoute::Lagrange);
    // The route taken: body by body, smaller than the Lagrangian forcing
    // of the same energy (measured 380 against 518 operations of M+f).
    assert!(
        forcing_ops(&a) < forcing_ops(&b),
        "{} >= {}",
        forcing_ops(&a),
        forcing_ops(&b)
    );
}

/// A body on a driven, time-dependent mount (rheonomic), a point mass on a
/// prismatic slider along a turning arm (p depends on q through a
/// non-rotated length), a body counted twice, a body in a `let` that the
/// kinetic energy does not use, and a kinetic term that is no body: every
/// case the bodies' forcing must handle exactly.
#[test]
fn mixed_declaration_with_time_prismatic_and_extra_terms() {
    let item = quote!(
        pub struct Mixed {
            pub m: f64,
            pub mu: f64,
            pub j: f64,
            pub k: f64,
            pub w: f64,
            pub c: f64,
            pub g: f64,
        }
    );
    let decl = |b1: TokenStream, b2: TokenStream, b3: TokenStream| {
        quote!(
            coordinates(th, s, ph),
            let mount = rot_z(w * t) * rot_x(th),
            let arm = mount * rot_y(ph),
            let p1 = mount * [0.0, 0.0, -1.0],
            let p2 = p1 + s * (arm * [1.0, 0.0, 0.0]),
            let unused = rigid_body(m, diag(j, j, k), arm, p2),
            kinetic = #b1 + 2.0 * #b2 + #b3 + 0.5 * c * dt(s) * dt(s) * th,
            potential = g * (m * p1[2] + mu * p2[2]) + 0.5 * k * s * s,
        )
    };
    let with_bodies = decl(
        quote!(rigid_body(m, diag(j, 2.0 * j, k), mount, p1)),
        quote!(rigid_body(mu, diag(0.0, 0.0, 0.0), arm, p2)),
        quote!(rigid_body(
            m,
            [[j, 0.1, 0.0], [0.1, k, 0.2], [0.0, 0.2, j]],
            arm,
            p2 + p1
        )),
    );
    let hand = decl(
        by_hand(
            quote!(m),
            quote!(diag(j, 2.0 * j, k)),
            quote!(mount),
            quote!(p1),
        ),
        by_hand(
            quote!(mu),
            quote!(diag(0.0, 0.0, 0.0)),
            quote!(arm),
            quote!(p2),
        ),
        by_hand(
            quote!(m),
            quote!([[j, 0.1, 0.0], [0.1, k, 0.2], [0.0, 0.2, j]]),
            quote!(arm),
            quote!((p2 + p1)),
        ),
    );
    let (a, _) = agree(with_bodies, hand, item);
    assert_eq!(a.forcing_route, ForcingRoute::Bodies);
}

/// A mass that varies (here with time) is not a constant-mass body: Kane's
/// form would miss ṁ ṗ, so such a body keeps the Lagrangian route, and the
/// equations are still right.
#[test]
fn varying_mass_keeps_the_lagrangian_route() {
    let item = quote!(
        pub struct Burning {
            pub m: f64,
            pub r: f64,
            pub j: f64,
            pub g: f64,
        }
    );
    let decl = |body: TokenStream| {
        quote!(
            coordinates(a, b),
            let rot = rot_x(a) * rot_y(b),
            let p = rot * [0.0, 0.0, -1.0],
            kinetic = #body,
            potential = g * m * (1.0 + r * t) * p[2],
        )
    };
    let with_bodies = decl(quote!(rigid_body(m * (1.0 + r * t), diag(j, j, j), rot, p)));
    let hand = decl(by_hand(
        quote!((m * (1.0 + r * t))),
        quote!(diag(j, j, j)),
        quote!(rot),
        quote!(p),
    ));
    let (a, _) = agree(with_bodies, hand, item);
    assert_eq!(a.forcing_route, ForcingRoute::Lagrange);
}
