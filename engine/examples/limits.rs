//! The expansion at the documented limits, one case per process so that
//! `/usr/bin/time -v` reports its peak memory:
//!
//! - `diagonal N`: `const N`, `coordinates(th[N])`, a diagonal mass matrix
//!   (`sum(0..N, |i| 0.5 * m[i] * dt(th[i]).powi(2))`) and a spring per
//!   coordinate; N = 10000 is the largest indexed name; `diagonal-jacobians
//!   N` the same with `jacobians`;
//! - `sum N`: one coordinate and a potential that is a `sum` of N distinct
//!   terms (N = 1000000 is the iteration limit); `sum-like N`: N like terms
//!   that merge into one;
//! - `budget N`: the N-link pendulum with `jacobians`, which past N ≈ 24
//!   runs into the default node budget (the error path).
//!
//! Prints the time of `Derived::new` and of `generate`, the bytes of the
//! emitted tokens and the operations of the written-out solve (or that
//! `accelerations` calls the runtime's loop), or the error.
//!
//! `cargo run --release -p lagrangian-engine --example limits -- diagonal 10000`
use std::time::Instant;

use proc_macro2::{Literal, TokenStream};
use quote::quote;

fn case(kind: &str, n: usize) -> (TokenStream, TokenStream) {
    let nl = Literal::usize_unsuffixed(n);
    match kind {
        "diagonal" | "diagonal-jacobians" => {
            let jacobians = if kind == "diagonal" {
                quote!()
            } else {
                quote!(jacobians,)
            };
            (
                quote!(
                    const N = #nl,
                    coordinates(th[N]),
                    kinetic = sum(0..N, |i| 0.5 * m[i] * dt(th[i]).powi(2)),
                    potential = sum(0..N, |i| 0.5 * k * th[i].powi(2)),
                    #jacobians
                ),
                quote!(pub struct D { pub m: [f64; #nl], pub k: f64 }),
            )
        }
        "sum" => (
            quote!(
                coordinates(x),
                kinetic = 0.5 * m * dt(x).powi(2),
                potential = sum(0..#nl, |i| k * (x - i).powi(2)),
            ),
            quote!(
                pub struct S {
                    pub m: f64,
                    pub k: f64,
                }
            ),
        ),
        "sum-like" => (
            quote!(
                coordinates(x),
                kinetic = 0.5 * m * dt(x).powi(2),
                potential = sum(0..#nl, |i| k * x.powi(2)),
            ),
            quote!(
                pub struct S {
                    pub m: f64,
                    pub k: f64,
                }
            ),
        ),
        "budget" => (
            quote!(
                const N = #nl,
                coordinates(theta[N]),
                let p = scan(0..N, [0.0, 0.0, 0.0], |prev, i| {
                    prev + l[i] * [theta[i].sin(), -theta[i].cos(), 0.0]
                }),
                kinetic = sum(0..N, |i| 0.5 * m[i] * dt(p[i]).norm_squared()),
                potential = sum(0..N, |i| m[i] * g * p[i][1]),
                jacobians,
            ),
            quote!(pub struct P { pub m: [f64; #nl], pub l: [f64; #nl], pub g: f64 }),
        ),
        other => {
            panic!("unknown case `{other}`: diagonal, diagonal-jacobians, sum, sum-like or budget")
        }
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (kind, n, budget) = match &args[..] {
        [kind, n] => (kind, n, None),
        [kind, n, b] => (kind, n, Some(b.parse::<usize>().expect("an emit budget"))),
        _ => {
            panic!("usage: limits diagonal|diagonal-jacobians|sum|sum-like|budget N [EMIT_BUDGET]")
        }
    };
    let n: usize = n.parse().expect("N is an integer");
    let (mut attr, item) = case(kind, n);
    if let Some(b) = budget {
        let b = Literal::usize_unsuffixed(b);
        attr.extend(quote!(emit_budget = #b,));
    }
    let t = Instant::now();
    match lagrangian_engine::Derived::new(attr, item) {
        Ok(d) => {
            let derived = t.elapsed().as_secs_f64();
            let nodes = d.graph.len();
            let emitted = d.emitted_estimate();
            let t = Instant::now();
            let tokens = d.generate();
            let generated = t.elapsed().as_secs_f64();
            let bytes = tokens.to_string().len();
            let solve = match d.solve_plan() {
                Some(p) => format!("a written-out solve of {} operations", p.op_count()),
                None => "the runtime's Cholesky".to_string(),
            };
            println!(
                "{kind} {n}: Derived::new {derived:.3} s ({nodes} nodes, {emitted} of the emit \
                 budget), generate {generated:.3} s, {bytes} bytes of tokens, {solve}"
            );
        }
        Err(f) => println!(
            "{kind} {n}: error after {:.3} s: {}",
            t.elapsed().as_secs_f64(),
            f.error
        ),
    }
}
