//! `integral(a..b, |s| ..)`, `diff(.., s)` and user functions `|k, s| ..`,
//! through `Derived::new` (no rustc): a cantilever on a cart against its
//! polynomial integrals written out by hand, a non-polynomial integrand by
//! Gauss–Legendre against its closed form, exact rational coefficients in
//! the printed equations, and the errors (each an `Err` at its token, never a
//! panic; the spans are checked by `tests/ui` in the root crate).

use lagrangian_engine::Derived;
use lagrangian_engine::expand::Failure;
use lagrangian_engine::expr::{Id, Sym};
use proc_macro2::TokenStream;
use quote::quote;

fn derived(attr: TokenStream, item: TokenStream) -> Derived {
    match Derived::new(attr, item) {
        Ok(d) => d,
        Err(f) => panic!("unexpected error: {}", f.error),
    }
}

fn failure(attr: TokenStream, item: TokenStream) -> Failure {
    match Derived::new(attr, item) {
        Ok(_) => panic!("expected an error"),
        Err(f) => f,
    }
}

/// Asserts one error message containing `expected`.
fn assert_error(attr: TokenStream, item: TokenStream, expected: &str) {
    let f = failure(attr, item);
    let got: Vec<String> = f.error.into_iter().map(|e| e.to_string()).collect();
    assert_eq!(got.len(), 1, "messages: {got:#?}");
    assert!(
        got[0].contains(expected),
        "expected `{expected}` in `{}`",
        got[0]
    );
}

fn show(d: &Derived, x: Id) -> String {
    let s = |v: &[lagrangian_engine::expand::Elem]| v.iter().map(|e| e.name()).collect::<Vec<_>>();
    let (p, c, u) = (s(&d.model.params), s(&d.model.coords), s(&d.model.inputs));
    let names = lagrangian_engine::print::Names {
        params: &p,
        coords: &c,
        inputs: &u,
    };
    lagrangian_engine::print::print(&d.graph, &names, x, lagrangian_engine::print::Style::Text)
}

fn cart_item() -> TokenStream {
    quote!(
        pub struct Cart {
            pub mc: f64,
            pub mu: f64,
            pub ei: f64,
            pub l: f64,
        }
    )
}

/// A cantilever of length `l` clamped upright on a cart on a rail, bending
/// along the rail: N assumed modes φₖ(s) = (s/l)^(k+2), no gravity.
fn cantilever(n: usize) -> Derived {
    let n = proc_macro2::Literal::usize_unsuffixed(n);
    derived(
        quote!(
            const N = #n,
            coordinates(x, a[N]),
            let phi = |k, s| (s / l).powi(k + 2),
            let w = |s| sum(0..N, |k| a[k] * phi(k, s)),
            kinetic = 0.5 * mc * dt(x).powi(2)
                + 0.5 * mu * integral(0.0..l, |s| (dt(x) + dt(w(s))).powi(2)),
            potential = 0.5 * ei * integral(0.0..l, |s| diff(w(s), s, 2).powi(2)),
        ),
        cart_item(),
    )
}

/// The cart's parameters: mc, mu, ei, l.
const CART: [f64; 4] = [2.0, 0.7, 3.1, 1.3];

#[test]
fn a_cantilever_on_a_cart_has_the_hand_integrals() {
    for n in 1..=6usize {
        let d = cantilever(n);
        let [mc, mu, ei, l] = CART;
        // By hand: ∫₀ˡ φₖ ds = l/(k+3), ∫₀ˡ φⱼφₖ ds = l/(j+k+5), and with
        // φₖ'' = (k+2)(k+1) sᵏ/l^(k+2), ∫₀ˡ φⱼ''φₖ'' ds =
        // (j+2)(j+1)(k+2)(k+1) / ((j+k+1) l³).
        let mass = |i: usize, j: usize| -> f64 {
            match (i, j) {
                (0, 0) => mc + mu * l,
                (0, k) | (k, 0) => mu * l / (k as f64 + 2.0),
                (j, k) => mu * l / ((j - 1 + k - 1) as f64 + 5.0),
            }
        };
        let stiffness = |j: usize, k: usize| -> f64 {
            let (j, k) = (j as f64, k as f64);
            ei * (j + 2.0) * (j + 1.0) * (k + 2.0) * (k + 1.0) / ((j + k + 1.0) * l.powi(3))
        };
        let a: Vec<f64> = (0..n).map(|k| 0.1 * (k as f64 + 1.0) - 0.27).collect();
        let env = |s: Sym| match s {
            Sym::Param(i) => CART[i as usize],
            Sym::Coord(0) => 0.4,
            Sym::Coord(i) => a[i as usize - 1],
            Sym::Vel(i) => 0.3 - 0.2 * f64::from(i),
            _ => f64::NAN,
        };
        let m = d.equations.mass.to_dense();
        for (i, row) in m.iter().enumerate() {
            for (j, &x) in row.iter().enumerate() {
                let (got, want) = (d.graph.eval(x, &env), mass(i, j));
                assert!(
                    (got - want).abs() <= 1e-15 * want.abs(),
                    "N = {n}: M[{i}][{j}] = {got}, by hand {want}"
                );
            }
        }
        // f = −K a: the mass matrix is constant, so no velocity terms.
        let f = &d.equations.forcing;
        assert_eq!(d.graph.as_const(f[0]), Some(0.0), "N = {n}: f[x]");
        for j in 0..n {
            let want: f64 = -(0..n).map(|k| stiffness(j, k) * a[k]).sum::<f64>();
            let got = d.graph.eval(f[j + 1], &env);
            assert!(
                (got - want).abs() <= 1e-13 * want.abs().max(1.0),
                "N = {n}: f[a{j}] = {got}, by hand {want}"
            );
        }
    }
}

#[test]
fn integrated_coefficients_print_as_exact_fractions() {
    let d = cantilever(2);
    let m = d.equations.mass.to_dense();
    // μ l/3, μ l/4 and μ l/7: no 0.3333333333333333 in sight.
    let texts: Vec<String> = [m[0][1], m[0][2], m[2][2]]
        .iter()
        .map(|&x| show(&d, x))
        .collect();
    assert!(texts[0].contains("1/3"), "{}", texts[0]);
    assert!(texts[1].contains("1/4"), "{}", texts[1]);
    assert!(texts[2].contains("1/7"), "{}", texts[2]);
    for t in &texts {
        assert!(
            !t.contains("0.3") && !t.contains("0.1") && !t.contains("0.2"),
            "{t}"
        );
    }
    // Stiffness of mode 1 with itself: ei (3·2)²/(3 l³) = 12 ei / l³.
    let k11 = show(&d, d.equations.forcing[2]);
    assert!(k11.contains("12"), "{k11}");
}

#[test]
fn a_function_of_s_needs_gauss_points_and_then_matches_the_closed_form() {
    let item = quote!(
        pub struct S {
            pub l: f64,
        }
    );
    assert_error(
        quote!(
            coordinates(x),
            kinetic = 0.5 * integral(0.0..l, |s| (s / l).sin()) * dt(x).powi(2),
        ),
        item.clone(),
        "this integrand is not a polynomial in `s` that can be integrated exactly: it takes a \
         function (such as `sin`) of `s`; give the number of Gauss–Legendre points, \
         `integral(a..b, points = n, |s| ...)`",
    );
    assert_error(
        quote!(
            coordinates(x),
            kinetic = 0.5 * integral(0.0..l, |s| 1.0 / (1.0 + s)) * dt(x).powi(2),
        ),
        item.clone(),
        "it divides by `s`",
    );
    let d = derived(
        quote!(
            coordinates(x),
            kinetic = 0.5 * integral(0.0..l, points = 8, |s| (s / l).sin()) * dt(x).powi(2),
        ),
        item,
    );
    for l in [0.5, 1.0, 2.5] {
        let env = |s: Sym| match s {
            Sym::Param(_) => l,
            _ => 0.0,
        };
        let got = d.graph.eval(d.equations.mass[(0, 0)], &env);
        // ∫₀ˡ sin(s/l) ds = l (1 − cos 1); 8 points leave an error of order
        // (1/2)^16 / 16! ≈ 1e-18 relative: round-off only.
        let want = l * (1.0 - 1f64.cos());
        assert!(
            (got - want).abs() <= 4e-16 * want,
            "l = {l}: {got} vs {want}"
        );
    }
}

#[test]
fn integrals_and_functions_compose_with_sum_scan_and_each_other() {
    // A double integral over the unit square of (x + y)², 7/6, times m; a
    // user function inside `scan`; an integral inside a `sum`.
    let d = derived(
        quote!(
            const N = 3,
            coordinates(q[N]),
            let sq = |v| v * v,
            let p = scan(0..N, 0.0, |prev, i| prev + sq(q[i])),
            let inner = integral(0.0..1.0, |x| integral(0.0..1.0, |y| sq(x + y))),
            kinetic = 0.5 * m * inner * sum(0..N, |i| integral(0.0..(i + 1), |s| s) * dt(q[i]).powi(2)),
            potential = k * p[N - 1],
        ),
        quote!(
            pub struct S {
                pub m: f64,
                pub k: f64,
            }
        ),
    );
    let env = |s: Sym| match s {
        Sym::Param(0) => 1.7,
        Sym::Param(_) => 0.9,
        Sym::Coord(i) => 0.1 + f64::from(i),
        _ => 0.0,
    };
    for i in 0..3 {
        // ∫₀^(i+1) s ds = (i + 1)²/2.
        let want = 1.7 * 7.0 / 6.0 * (i as f64 + 1.0).powi(2) / 2.0;
        let got = d.graph.eval(d.equations.mass[(i, i)], &env);
        assert!(
            (got - want).abs() <= 1e-15 * want,
            "M[{i}][{i}] = {got} vs {want}"
        );
        // V = k Σ qᵢ², f = −∂V/∂q = −2 k qᵢ.
        let f = d.graph.eval(d.equations.forcing[i], &env);
        let want_f = -2.0 * 0.9 * (0.1 + i as f64);
        assert!((f - want_f).abs() <= 1e-15, "f[{i}] = {f} vs {want_f}");
    }
}

#[test]
fn bad_integrals_and_user_functions_are_errors_at_their_token() {
    let item = quote!(
        pub struct S {
            pub l: f64,
            pub m: f64,
        }
    );
    assert_error(
        quote!(
            coordinates(x),
            kinetic = 0.5 * m * integral(0.0..x, |s| s) * dt(x).powi(2),
        ),
        item.clone(),
        "the bounds of an integral must not depend on the coordinates",
    );
    assert_error(
        quote!(
            coordinates(x),
            let e = integral(0.0..l, |s| s * x),
            kinetic = 0.5 * m * dt(x).powi(2) + s,
        ),
        item.clone(),
        "`s` is the variable of an `integral(a..b, |s| ...)` and exists only inside that closure",
    );
    assert_error(
        quote!(
            coordinates(x),
            let w = |k| x * s.powi(k),
            kinetic = 0.5 * m * integral(0.0..l, |s| w(2)) * dt(x).powi(2),
        ),
        item.clone(),
        "`s` is the variable of the enclosing `integral`, which a user function does not see",
    );
    assert_error(
        quote!(
            coordinates(x),
            let phi = |k, s| (s / l).powi(k),
            kinetic = 0.5 * m * integral(0.0..l, |s| phi(s)) * dt(x).powi(2),
        ),
        item.clone(),
        "`phi` takes 2 arguments (`|k, s|`), found 1",
    );
    assert_error(
        quote!(
            coordinates(x),
            let f = |v| f(v) + 1.0,
            kinetic = 0.5 * m * f(dt(x)),
        ),
        item.clone(),
        "`f` calls itself: a user function cannot be recursive",
    );
    assert_error(
        quote!(
            coordinates(x),
            kinetic = 0.5 * m * integral(0.0..l, points = 0, |s| s) * dt(x).powi(2),
        ),
        item.clone(),
        "the number of points must be 1 to 64, found 0",
    );
    assert_error(
        quote!(
            coordinates(x),
            kinetic = 0.5 * m * diff(x, x) * dt(x).powi(2),
        ),
        item.clone(),
        "`diff(expr, s)` differentiates along the variable `s` of an enclosing",
    );
    assert_error(
        quote!(
            coordinates(x),
            let f = |v| v,
            kinetic = 0.5 * m * f * dt(x).powi(2),
        ),
        item,
        "this is a user function of 1 argument; call it with its arguments",
    );
}

#[test]
fn vector_integrands_and_explicit_points() {
    // The kinetic energy of a rod of linear density μ(s) = μ₀ (1 + s/l)
    // translating with velocity [ẋ, ẏ], through its momentum ∫ μ(s) ṗ ds
    // (a vector integral) dotted with the velocity; and the same mass by a
    // 3-point rule, exact for the integrand's degree 1 (and up to 5).
    let d = derived(
        quote!(
            coordinates(x, y),
            let momentum = integral(0.0..l, |s| mu * (1.0 + s / l) * [dt(x), dt(y)]),
            let mass3 = integral(0.0..l, points = 3, |s| mu * (1.0 + s / l).powi(5)),
            kinetic = 0.5 * momentum.dot([dt(x), dt(y)]) + 0.5 * mass3 * dt(x).powi(2),
        ),
        quote!(
            pub struct S {
                pub mu: f64,
                pub l: f64,
            }
        ),
    );
    let (mu, l) = (0.8, 1.7);
    let env = |s: Sym| match s {
        Sym::Param(0) => mu,
        Sym::Param(_) => l,
        _ => 0.0,
    };
    // ∫₀ˡ μ(1 + s/l) ds = 3μl/2; ∫₀ˡ μ(1 + s/l)⁵ ds = μl(2⁶ − 1)/6.
    let m_yy = d.graph.eval(d.equations.mass[(1, 1)], &env);
    assert!((m_yy - 1.5 * mu * l).abs() <= 1e-15 * m_yy, "{m_yy}");
    let m_xx = d.graph.eval(d.equations.mass[(0, 0)], &env);
    let want = 1.5 * mu * l + mu * l * 63.0 / 6.0;
    assert!((m_xx - want).abs() <= 4e-15 * want, "{m_xx} vs {want}");
}

#[test]
fn user_functions_cannot_expand_without_bound() {
    // Each function calls the one before it three times: 3^14 ≈ 4.8e6
    // expansions if nothing stopped it, refused past the 10^6 expansions of
    // a declaration.
    let mut lets = quote!(let f0 = |v| v * v,);
    for k in 1..=14usize {
        let f = quote::format_ident!("f{k}");
        let prev = quote::format_ident!("f{}", k - 1);
        lets.extend(quote!(let #f = |v| #prev(v) + #prev(v + 1.0) + #prev(v + 2.0),));
    }
    assert_error(
        quote!(
            coordinates(x),
            #lets
            kinetic = 0.5 * m * f14(dt(x)),
        ),
        quote!(
            pub struct S {
                pub m: f64,
            }
        ),
        "expand more than 1000000 times",
    );
}
