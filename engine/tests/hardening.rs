//! Issue 14's macro defects, one regression test each: inputs that used to
//! panic, be silently ignored or give one name two meanings are errors at
//! the offending token; a large diagonal system expands in time linear in
//! its size; `sum` merges like terms in O(terms) and checks its iteration
//! limit before iterating.

use std::time::{Duration, Instant};

use lagrangian_engine::expand::Failure;
use lagrangian_engine::{expand, expand_checked};
use proc_macro2::TokenStream;
use quote::quote;

fn failure(attr: TokenStream, item: TokenStream) -> Failure {
    // The proc-macro entry point must not panic either.
    let tokens = expand(attr.clone(), item.clone()).to_string();
    assert!(tokens.contains("compile_error"), "no compile_error!");
    match expand_checked(attr, item) {
        Ok(_) => panic!("expected an error, the expansion succeeded"),
        Err(f) => f,
    }
}

/// The messages, each with the text of the source it points at.
fn messages(attr: TokenStream, item: TokenStream) -> Vec<String> {
    failure(attr, item)
        .error
        .into_iter()
        .map(|e| e.to_string())
        .collect()
}

fn assert_one(attr: TokenStream, item: TokenStream, expected: &str) {
    let got = messages(attr, item);
    assert_eq!(got.len(), 1, "messages: {got:#?}");
    assert!(
        got[0].contains(expected),
        "expected `{expected}` in `{}`",
        got[0]
    );
}

fn plain() -> TokenStream {
    quote!(
        pub struct S {
            pub m: f64,
        }
    )
}

#[test]
fn raw_identifier_coordinate_is_an_error_not_a_panic() {
    assert_one(
        quote!(coordinates(r#type), kinetic = 0.5 * m * dt(r#type).powi(2)),
        plain(),
        "raw identifier `r#type`",
    );
    assert_one(
        quote!(
            coordinates(x),
            inputs(r#fn[2]),
            kinetic = 0.5 * m * dt(x).powi(2),
            power = (r#fn[0] + r#fn[1]) * dt(x)
        ),
        plain(),
        "raw identifier `r#fn`",
    );
}

#[test]
fn struct_field_named_t_is_an_error_at_the_field() {
    assert_one(
        quote!(
            coordinates(x),
            kinetic = 0.5 * m * dt(x).powi(2),
            potential = t * x
        ),
        quote!(
            pub struct S {
                pub m: f64,
                pub t: f64,
            }
        ),
        "field `t`",
    );
}

#[test]
fn coordinate_named_like_a_velocity_is_an_error() {
    assert_one(
        quote!(
            coordinates(x, x_dot),
            kinetic = 0.5 * m * (dt(x).powi(2) + dt(x_dot).powi(2))
        ),
        plain(),
        "`x_dot` is the velocity of the coordinate `x`",
    );
    // The local `theta_1_dot` of `theta_dot[1]`.
    assert_one(
        quote!(
            coordinates(theta[2], theta_1_dot),
            kinetic =
                0.5 * m * (dt(theta[0]).powi(2) + dt(theta[1]).powi(2) + dt(theta_1_dot).powi(2))
        ),
        plain(),
        "`theta_1_dot` is the velocity of the coordinate `theta[1]`",
    );
    // An input, and a family `x_dot[2]` whose names are `x_dot[0]`, ...
    assert_one(
        quote!(
            coordinates(x),
            inputs(x_dot),
            kinetic = 0.5 * m * dt(x).powi(2),
            power = x_dot * dt(x)
        ),
        plain(),
        "`x_dot` is the velocity of the coordinate `x`",
    );
    assert_one(
        quote!(
            coordinates(theta[2]),
            inputs(theta_dot[2]),
            kinetic = 0.5 * m * (dt(theta[0]).powi(2) + dt(theta[1]).powi(2)),
            power = theta_dot[0] * dt(theta[0]) + theta_dot[1] * dt(theta[1])
        ),
        plain(),
        "`theta_dot[0]` is the velocity of the coordinate `theta[0]`",
    );
    // A parameter.
    assert_one(
        quote!(coordinates(x), kinetic = 0.5 * m * dt(x).powi(2) + x_dot),
        quote!(
            pub struct S {
                pub m: f64,
                pub x_dot: f64,
            }
        ),
        "`x_dot` is the velocity of the coordinate `x`",
    );
}

/// A diagonal system of `n` coordinates (the declaration).
fn diagonal(n: usize, extra: TokenStream) -> (TokenStream, TokenStream) {
    let nl = proc_macro2::Literal::usize_unsuffixed(n);
    (
        quote!(
            const N = #nl,
            coordinates(th[N]),
            kinetic = sum(0..N, |i| 0.5 * m[i] * dt(th[i]).powi(2)),
            #extra
        ),
        quote!(pub struct D { pub m: [f64; #nl] }),
    )
}

#[test]
fn emitted_code_is_bounded_before_it_is_built() {
    // N = 10000 (the largest indexed name) ran 7 minutes and 24 GB. Its
    // diagonal M now costs 10⁴ entries (`engine/tests/sparse.rs`) and, with
    // `jacobians`, its derivatives only their nonzero entries
    // (`engine/tests/sparse_jacobians.rs`); what the shape alone implies
    // (f, Q and p: 10 entries per coordinate, 100,000) is still checked
    // before lowering, here against a budget below it (at `coordinates`: the
    // UI case `emit_budget`).
    let (attr, item) = diagonal(10_000, quote!(jacobians, emit_budget = 50000,));
    let t = Instant::now();
    let before = lagrangian_engine::work::interned();
    let got = messages(attr, item);
    let interned = lagrangian_engine::work::interned() - before;
    let took = t.elapsed();
    // Refused from the shape alone, before lowering asks for any node.
    assert_eq!(interned, 0, "nodes asked for before the refusal");
    assert_eq!(got.len(), 1, "{got:#?}");
    assert!(
        got[0].contains("about 100000 operations and entries, more than the emit budget of 50000")
            && got[0].contains("N = 10000 coordinates")
            && got[0].contains("`jacobians` adds the entries")
            && got[0].contains("emit_budget = <integer>"),
        "{}",
        got[0]
    );
    // Time only as a hang guard, far above any loaded machine.
    assert!(took < Duration::from_secs(60), "took {took:?}");
}

#[test]
fn emit_budget_is_an_attribute_key() {
    // 60 coordinates (a diagonal M: 60 entries written) emit some
    // thousands of entries and operations: refused under a budget one
    // below that, accepted at it and by default.
    let (attr, item) = diagonal(60, quote!());
    let size = lagrangian_engine::Derived::new(attr.clone(), item.clone())
        .unwrap_or_else(|f| panic!("{}", f.error))
        .emitted_estimate();
    assert!((1000..20_000).contains(&size), "{size}");
    let below = proc_macro2::Literal::usize_unsuffixed(size - 1);
    let (attr_below, _) = diagonal(60, quote!(emit_budget = #below,));
    let got = messages(attr_below, item.clone());
    assert_eq!(got.len(), 1, "{got:#?}");
    assert!(
        got[0].contains(&format!("emit budget of {}", size - 1)),
        "{}",
        got[0]
    );
    let at = proc_macro2::Literal::usize_unsuffixed(size);
    let (attr_at, _) = diagonal(60, quote!(emit_budget = #at,));
    assert!(expand_checked(attr_at, item.clone()).is_ok());
    assert!(expand_checked(attr, item).is_ok());
    // After derivation: a one-coordinate system whose energies are large
    // is measured by its operations, not its shape.
    let attr = quote!(
        coordinates(x),
        kinetic = 0.5 * m * dt(x).powi(2),
        potential = sum(0..300, |i| m * (x - i).sin()),
        emit_budget = 1000
    );
    let got = messages(attr, plain());
    assert_eq!(got.len(), 1, "{got:#?}");
    assert!(got[0].contains("emit budget of 1000"), "{}", got[0]);
}

#[test]
fn iteration_limit_is_checked_before_iterating() {
    // 10^12 iterations: refused at once, not after the first 10^6. Each
    // term is new nodes, so iterating first would stop at the node budget
    // (2,000,000 nodes) with the wrong message, or take minutes.
    let attr = quote!(
        coordinates(x),
        kinetic = 0.5 * m * dt(x).powi(2),
        potential = sum(0..1000000000000, |i| (x - i).sin()
            * (x + i).cos()
            * (m * i).exp())
    );
    let t = Instant::now();
    let before = lagrangian_engine::work::interned();
    let got = messages(attr, plain());
    let interned = lagrangian_engine::work::interned() - before;
    assert_eq!(got.len(), 1, "{got:#?}");
    assert!(
        got[0].contains("take more than 1000000 iterations"),
        "{}",
        got[0]
    );
    // A check before the loop asks for the kinetic energy's few nodes
    // (measured: 22); the first 10^6 terms would be millions.
    assert!(interned <= 1000, "{interned} nodes asked for");
    // Time only as a hang guard, far above any loaded machine.
    assert!(
        t.elapsed() < Duration::from_secs(60),
        "took {:?}",
        t.elapsed()
    );
    // The same for `scan` (iterating, each element would be a sum one
    // term longer than the last: quadratic).
    let attr = quote!(
        coordinates(x),
        let s = scan(0..2000000, 0.0, |prev, i| prev + (x - i).sin()),
        kinetic = 0.5 * m * dt(x).powi(2),
        potential = m * s[0]
    );
    let t = Instant::now();
    let before = lagrangian_engine::work::interned();
    let got = messages(attr, plain());
    let interned = lagrangian_engine::work::interned() - before;
    assert!(
        got[0].contains("take more than 1000000 iterations"),
        "{}",
        got[0]
    );
    // Measured: 26 nodes.
    assert!(interned <= 1000, "{interned} nodes asked for");
    assert!(
        t.elapsed() < Duration::from_secs(60),
        "took {:?}",
        t.elapsed()
    );
}
