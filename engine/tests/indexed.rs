//! The indexed declaration syntax: `const N = ..`, indexed coordinates,
//! inputs and array parameters, `sum(range, |i| ..)`, `scan(range, init,
//! |prev, i| ..)` and integer indices, through `Derived::new` (no rustc).
//! Values are compared by evaluating the derived graphs; errors by message
//! (their spans are checked by the root crate's `tests/ui`).

use lagrangian_engine::Derived;
use lagrangian_engine::expr::{Id, Sym};
use lagrangian_engine_fixtures::pendulum;
use proc_macro2::TokenStream;
use quote::{format_ident, quote};

fn derived(attr: TokenStream, item: TokenStream) -> Derived {
    match Derived::new(attr, item) {
        Ok(d) => d,
        Err(f) => panic!("unexpected error: {}", f.error),
    }
}

/// The messages of a declaration that must fail.
fn errors(attr: TokenStream, item: TokenStream) -> Vec<String> {
    match Derived::new(attr, item) {
        Ok(_) => panic!("expected an error"),
        Err(f) => f.error.into_iter().map(|e| e.to_string()).collect(),
    }
}

fn assert_error(attr: TokenStream, item: TokenStream, expected: &str) {
    let got = errors(attr, item);
    assert_eq!(got.len(), 1, "messages: {got:#?}");
    assert!(
        got[0].contains(expected),
        "expected `{expected}` in `{}`",
        got[0]
    );
}

/// The values of `roots` with every symbol given by `env`.
fn eval(d: &Derived, roots: &[Id], env: &dyn Fn(Sym) -> f64) -> Vec<f64> {
    let all = d.graph.eval_all(roots, env);
    roots.iter().map(|r| all[r.0 as usize]).collect()
}

/// A fixed, irregular value for every symbol.
fn env(s: Sym) -> f64 {
    match s {
        Sym::Time => 0.3,
        Sym::Param(i) => 0.7 + 0.13 * i as f64,
        Sym::Coord(i) => 0.4 - 0.31 * i as f64,
        Sym::Vel(i) => -0.9 + 0.27 * i as f64,
        Sym::Input(i) => 1.1 + 0.5 * i as f64,
        Sym::Var(_) => f64::NAN,
    }
}

fn mass_and_forcing(d: &Derived) -> Vec<f64> {
    let mut roots: Vec<Id> = d.equations.mass.to_dense().concat();
    roots.extend(&d.equations.forcing);
    eval(d, &roots, &env)
}

fn op_count(d: &Derived) -> usize {
    d.programs()
        .iter()
        .find(|(name, _)| *name == "mass_matrix_and_forcing")
        .map(|(_, p)| p.op_count())
        .expect("program")
}

/// The N-link pendulum in the indexed syntax.
fn indexed_pendulum(n: usize) -> Derived {
    let (attr, item) = pendulum::indexed_pendulum(n);
    derived(attr, item)
}

/// The same pendulum written out link by link, with the parameters in the
/// same order (so the same `Sym`s).
fn written_out_pendulum(n: usize) -> Derived {
    let th: Vec<_> = (0..n).map(|i| format_ident!("th{}", i)).collect();
    let m: Vec<_> = (0..n).map(|i| format_ident!("m{}", i)).collect();
    let l: Vec<_> = (0..n).map(|i| format_ident!("l{}", i)).collect();
    let p: Vec<_> = (0..n).map(|i| format_ident!("p{}", i)).collect();
    let mut lets = TokenStream::new();
    for i in 0..n {
        let (pi, li, ti) = (&p[i], &l[i], &th[i]);
        let prev = if i == 0 {
            quote!([0.0, 0.0, 0.0])
        } else {
            let q = &p[i - 1];
            quote!(#q)
        };
        lets.extend(quote!(let #pi = #prev + #li * [#ti.sin(), -#ti.cos(), 0.0],));
    }
    derived(
        quote! {
            coordinates(#(#th),*),
            #lets
            kinetic = #(0.5 * #m * dt(#p).norm_squared())+*,
            potential = #(#m * g * #p[1])+*,
        },
        quote!(pub struct P { #(pub #m: f64,)* #(pub #l: f64,)* pub g: f64 }),
    )
}

#[test]
fn indexed_pendulum_equals_the_written_out_one() {
    for n in [1, 2, 3, 6] {
        let a = indexed_pendulum(n);
        let b = written_out_pendulum(n);
        assert_eq!(op_count(&a), op_count(&b), "N = {n}");
        let (x, y) = (mass_and_forcing(&a), mass_and_forcing(&b));
        for (u, w) in x.iter().zip(&y) {
            assert!(
                (u - w).abs() <= 1e-13 * (1.0 + w.abs()),
                "N = {n}: {u} vs {w}"
            );
        }
    }
}

#[test]
fn names_of_indexed_elements() {
    let d = indexed_pendulum(3);
    let src = d.generate().to_string();
    // Display names `theta[0]`, generated locals `theta_0`, fields `self.m[0]`.
    assert!(
        src.contains("\"theta[0]\" , \"theta[1]\" , \"theta[2]\""),
        "{src}"
    );
    assert!(src.contains("theta_2"), "{src}");
    assert!(src.contains("self . m [0]"), "{src}");
    let text = d.equations_text(lagrangian_engine::print::Style::Text);
    assert!(text.contains("theta_dot[1]"), "{text}");
    let latex = d.equations_text(lagrangian_engine::print::Style::Latex);
    assert!(latex.contains("\\theta_{2}"), "{latex}");
    // A const-length field is checked against the Rust constant.
    assert!(src.contains("assert ! (N == 3"), "{src}");
}

#[test]
fn nested_sums_over_triangular_ranges() {
    // M_ii = Σ_{j ≥ i} m_j from `i..N`, and Σ_{j ≤ i} m_j from `0..=i`.
    let item = quote!(
        pub struct S {
            pub m: [f64; 4],
        }
    );
    for (range, lower) in [(quote!(i..N), false), (quote!(0..=i), true)] {
        let d = derived(
            quote! {
                const N = 4,
                coordinates(x[N]),
                kinetic = 0.5 * sum(0..N, |i| sum(#range, |j| m[j]) * dt(x[i]).powi(2)),
            },
            item.clone(),
        );
        let diag: Vec<Id> = (0..4).map(|i| d.equations.mass[(i, i)]).collect();
        let got = eval(&d, &diag, &env);
        for (i, g) in got.iter().enumerate() {
            let want: f64 = (0..4)
                .filter(|&j| if lower { j <= i } else { j >= i })
                .map(|j| env(Sym::Param(j as u32)))
                .sum();
            assert!(
                (g - want).abs() < 1e-14,
                "{range}: M[{i}][{i}] = {g}, want {want}"
            );
        }
    }
}

#[test]
fn sums_of_vectors_and_index_arithmetic() {
    // c = Σ_i [x_i, 2 x_i, 0]; V = k c[1] + Σ_{i ≥ 1} x[i] x[i - 1].
    let d = derived(
        quote! {
            coordinates(x[3]),
            let c = sum(0..3, |i| [x[i], 2.0 * x[i], 0.0]),
            kinetic = sum(0..3, |i| 0.5 * dt(x[i]).powi(2)),
            potential = k * c[1] + sum(1..3, |i| x[i] * x[i - 1]),
        },
        quote!(
            pub struct S {
                pub k: f64,
            }
        ),
    );
    let got = eval(&d, &d.equations.forcing, &env);
    let (k, x) = (env(Sym::Param(0)), |i: u32| env(Sym::Coord(i)));
    let want = [-2.0 * k - x(1), -2.0 * k - x(0) - x(2), -2.0 * k - x(1)];
    for i in 0..3 {
        assert!(
            (got[i] - want[i]).abs() < 1e-14,
            "f[{i}] = {}, want {}",
            got[i],
            want[i]
        );
    }
}

#[test]
fn mixed_lists_indexed_inputs_and_loop_variables_as_numbers() {
    // forces = [u, tau[0], tau[1]] with a plain coordinate before the family;
    // `(i + 1)` as a number scales the masses.
    let d = derived(
        quote! {
            const K = 2,
            coordinates(s, y[K]),
            inputs(u, tau[K]),
            kinetic = 0.5 * dt(s).powi(2) + sum(0..K, |i| 0.5 * (i + 1) * dt(y[i]).powi(2)),
            forces = [u, tau[0], tau[K - 1]],
        },
        quote!(
            pub struct S {}
        ),
    );
    assert_eq!(d.model.coords.len(), 3);
    assert_eq!(d.model.inputs.len(), 3);
    let names: Vec<String> = d.model.coords.iter().map(|e| e.name()).collect();
    assert_eq!(names, ["s", "y[0]", "y[1]"]);
    let diag: Vec<Id> = (0..3).map(|i| d.equations.mass[(i, i)]).collect();
    assert_eq!(eval(&d, &diag, &env), [1.0, 1.0, 2.0]);
    let q = eval(&d, &d.equations.forces, &env);
    assert_eq!(
        q,
        [env(Sym::Input(0)), env(Sym::Input(1)), env(Sym::Input(2))]
    );
}

#[test]
fn plain_and_array_fields_mix_and_other_types_are_rejected() {
    let d = derived(
        quote!(
            coordinates(x),
            kinetic = 0.5 * (a + b[0] + b[1]) * dt(x).powi(2)
        ),
        quote!(
            pub struct S {
                pub a: f64,
                pub b: [f64; 2],
                pub c: f64,
            }
        ),
    );
    let names: Vec<String> = d.model.params.iter().map(|e| e.name()).collect();
    assert_eq!(names, ["a", "b[0]", "b[1]", "c"]);
    assert_error(
        quote!(coordinates(x), kinetic = 0.5 * dt(x).powi(2)),
        quote!(
            pub struct S {
                pub b: [i32; 2],
            }
        ),
        "parameter field `b` must be `f64`",
    );
    assert_error(
        quote!(coordinates(x), kinetic = 0.5 * dt(x).powi(2)),
        quote!(
            pub struct S {
                pub b: [f64; K],
            }
        ),
        "unknown constant `K`; declare it in the attribute",
    );
}

fn pendulum_item() -> TokenStream {
    quote!(
        pub struct S {
            pub m: [f64; 3],
            pub g: f64,
        }
    )
}

#[test]
fn index_errors_are_at_the_index() {
    let cases: &[(TokenStream, &str)] = &[
        (
            quote!(kinetic = sum(0..3, |i| 0.5 * m[i + 1] * dt(q[i]).powi(2))),
            "index 3 is out of bounds for a 3-vector: `m` has indices 0 to 2",
        ),
        (
            quote!(kinetic = 0.5 * m[-1] * dt(q[0]).powi(2)),
            "index -1 is out of bounds",
        ),
        (
            quote!(kinetic = 0.5 * m[g] * dt(q[0]).powi(2)),
            "`g` is not an integer",
        ),
        (
            quote!(kinetic = 0.5 * m[j] * dt(q[0]).powi(2)),
            "unknown integer `j`",
        ),
        (
            quote!(kinetic = 0.5 * m[1.0] * dt(q[0]).powi(2)),
            "an index or a range bound must be an integer",
        ),
        (
            quote!(kinetic = 0.5 * m[3 / 2] * dt(q[0]).powi(2)),
            "integer expressions use `+ - *` only",
        ),
        (
            quote!(kinetic = 0.5 * m[9223372036854775807 + 1] * dt(q[0]).powi(2)),
            "integer overflow",
        ),
        (
            quote!(kinetic = 0.5 * g[0] * dt(q[0]).powi(2)),
            "expected a vector `[a, b, c]`, found a scalar",
        ),
    ];
    for (decl, expected) in cases {
        assert_error(quote!(coordinates(q[3]), #decl), pendulum_item(), expected);
    }
}

#[test]
fn sum_and_scan_errors() {
    let cases: &[(TokenStream, &str)] = &[
        (quote!(sum(3, |i| m[i])), "expected a range of integers"),
        (quote!(sum(0.., |i| m[i])), "a range needs both bounds"),
        (quote!(sum(0..3, m[0])), "expected a closure `|i| ...`"),
        (
            quote!(sum(0..3, |i, j| m[i])),
            "expected 1 closure parameter",
        ),
        (quote!(sum(0..3, |g| m[0])), "`g` is already declared"),
        (
            quote!(sum(0..3, |i| sum(0..3, |i| m[i]))),
            "`i` is already declared",
        ),
        (
            quote!(sum(0..2, |i| if i == 0 { 1.0 } else { 2.0 })),
            "unsupported expression",
        ),
        (
            quote!(sum(0..3, |i| scan(0..2, 0.0, |prev, j| [prev, 0.0])[0])),
            "each element of a `scan` has the shape of the start value, a scalar",
        ),
        (
            quote!(scan(0..0, 0.0, |p, i| p)[0]),
            "`scan` over an empty range",
        ),
        (
            quote!(scan(0..2, 0.0, |p, p| p)[0]),
            "`p` is already declared",
        ),
        (
            quote!(sum(0..100000000, |i| m[0])),
            "take more than 1000000 iterations",
        ),
        (
            quote!(sum(0..1000000, |i| sum(0..1000000, |j| m[0]))),
            "take more than 1000000 iterations",
        ),
        (
            quote!(0.0 * scan(0..3, [0.0], |p, i| p + [m[i]])),
            "cannot apply `*` to a scalar and a list of 3 vectors",
        ),
    ];
    for (pot, expected) in cases {
        assert_error(
            quote!(coordinates(q[3]), kinetic = 0.5 * dt(q[0]).powi(2), potential = #pot),
            pendulum_item(),
            expected,
        );
    }
    // A vector sum whose terms change shape.
    let got = errors(
        quote!(
            coordinates(q[3]),
            kinetic = 0.5 * dt(q[0]).powi(2),
            potential = sum(0..2, |i| scan(0..i + 1, 0.0, |p, j| p + m[j])).dot([1.0, 1.0])
        ),
        pendulum_item(),
    );
    assert!(
        got[0].contains("the terms of a sum must all be scalars or all vectors of one length"),
        "{got:?}"
    );
    // An unknown name inside a sum is reported once, not once per term.
    let got = errors(
        quote!(
            coordinates(q[3]),
            kinetic = sum(0..3, |i| 0.5 * mm[i] * dt(q[i]).powi(2))
        ),
        pendulum_item(),
    );
    assert_eq!(got.len(), 1, "{got:?}");
    assert!(got[0].contains("unknown identifier `mm`"), "{got:?}");
}

#[test]
fn declaration_errors() {
    let item = quote!(
        pub struct S {
            pub m: f64,
        }
    );
    let kin = quote!(kinetic = 0.5 * m * dt(q[0]).powi(2));
    assert_error(
        quote!(coordinates(q[M]), #kin),
        item.clone(),
        "unknown constant `M`",
    );
    assert_error(
        quote!(coordinates(q[100000]), #kin),
        item.clone(),
        "an indexed name has at most 10000 elements",
    );
    assert_error(
        quote!(const m = 2, coordinates(q[2]), #kin),
        item.clone(),
        "`m` is declared twice: it is already a parameter (struct field)",
    );
    assert_error(
        quote!(coordinates(q[2], q), #kin),
        item.clone(),
        "`q` is declared twice",
    );
    assert_error(
        quote!(coordinates(q[2], q_1), #kin),
        item.clone(),
        "`q[1]` and `q_1` are both bound as `q_1` in the generated code",
    );
    assert_error(
        quote!(coordinates(x), kinetic = 0.5 * dt(x).powi(2)),
        quote!(
            pub struct S {
                pub m: [f64; 1],
                pub m_0: f64,
            }
        ),
        "`m[0]` and `m_0` are both bound as `m_0`",
    );
    for (attr, expected) in [
        (quote!(const N = -1,), "a `const` is a non-negative integer"),
        (quote!(const N = 1.5,), "expected integer literal"),
        (
            quote!(const N = 2u8,),
            "a `const` is a non-negative integer",
        ),
        (quote!(const N: f64 = 2,), "expected `usize`"),
    ] {
        let got = errors(quote!(#attr coordinates(q[2]), #kin), item.clone());
        assert!(got[0].contains(expected), "{attr}: {got:?}");
    }
    let got = errors(quote!(coordinates(q[2 + 1]), #kin), item.clone());
    assert!(got[0].contains("expected `]`"), "{got:?}");
    let got = errors(quote!(coordinates(q[]), #kin), item);
    assert!(
        got[0].contains("expected integer literal or identifier"),
        "{got:?}"
    );
}
