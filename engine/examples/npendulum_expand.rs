//! Times the expansion of the brick-rod declaration, and of an N-link
//! pendulum declaration written out link by link and with the indexed syntax
//! (`coordinates(theta[N])`, `scan`, `sum`), and prints the emitted operation
//! counts (the two pendulum forms must agree).
//!
//! `cargo run --release -p lagrangian-engine --example npendulum_expand`
use std::time::Instant;

/// The same system in the indexed syntax.
#[path = "../tests/common/pendulum.rs"]
mod pendulum;

/// The brick-rod of `models/src/brick_rod/generated.rs`, with symbolic
/// Jacobians as declared there.
#[path = "../tests/common/brick_rod.rs"]
mod brick_rod;

use proc_macro2::TokenStream;
use quote::{format_ident, quote};

fn declaration(n: usize) -> (TokenStream, TokenStream) {
    let th: Vec<_> = (0..n).map(|i| format_ident!("th{}", i)).collect();
    let m: Vec<_> = (0..n).map(|i| format_ident!("m{}", i)).collect();
    let l: Vec<_> = (0..n).map(|i| format_ident!("l{}", i)).collect();
    let p: Vec<_> = (0..n).map(|i| format_ident!("p{}", i)).collect();
    let mut lets = TokenStream::new();
    for i in 0..n {
        let (pi, li, ti) = (&p[i], &l[i], &th[i]);
        if i == 0 {
            lets.extend(quote!(let #pi = [#li * #ti.sin(), -#li * #ti.cos(), 0.0],));
        } else {
            let prev = &p[i - 1];
            lets.extend(quote!(let #pi = #prev + [#li * #ti.sin(), -#li * #ti.cos(), 0.0],));
        }
    }
    let kin = (0..n).map(|i| {
        let (mi, pi) = (&m[i], &p[i]);
        quote!(0.5 * #mi * dt(#pi).norm_squared())
    });
    let pot = (0..n).map(|i| {
        let (mi, pi) = (&m[i], &p[i]);
        quote!(#mi * g * #pi[1])
    });
    let attr = quote! {
        coordinates(#(#th),*),
        #lets
        kinetic = #(#kin)+*,
        potential = #(#pot)+*,
    };
    let item = quote!(pub struct P { #(pub #m: f64,)* #(pub #l: f64,)* pub g: f64 });
    (attr, item)
}

/// The operations of the generated `accelerations`: its program for M's
/// lower triangle and f, plus the written-out solve (`None` when the system
/// is too big for one and the runtime's loop solves it).
fn accelerations_ops(d: &lagrangian_engine::Derived) -> Option<usize> {
    let program = d
        .programs()
        .into_iter()
        .find(|(name, _)| *name == "accelerations (M and f)")
        .map(|(_, p)| p.op_count())
        .unwrap();
    d.solve_plan().map(|plan| program + plan.op_count())
}

/// Median expansion time over five runs, the M+f op count, the size of the
/// emitted tokens (bytes of their text) and the q̈ op count.
fn measure(attr: &TokenStream, item: &TokenStream) -> (f64, usize, usize, Option<usize>) {
    let mut times = Vec::new();
    let mut ops = 0;
    let mut bytes = 0;
    let mut qdd = None;
    for _ in 0..5 {
        let t = Instant::now();
        let d = lagrangian_engine::Derived::new(attr.clone(), item.clone())
            .ok()
            .unwrap();
        let toks = d.generate();
        times.push(t.elapsed().as_secs_f64());
        ops = d
            .programs()
            .iter()
            .find(|(name, _)| *name == "mass_matrix_and_forcing")
            .map(|(_, p)| p.op_count())
            .unwrap();
        bytes = toks.to_string().len();
        qdd = accelerations_ops(&d);
    }
    times.sort_by(f64::total_cmp);
    (times[2], ops, bytes, qdd)
}

/// Least-squares slope of log y against log x: the exponent p of y ~ xᵖ.
fn exponent(points: &[(f64, f64)]) -> f64 {
    let n = points.len() as f64;
    let (lx, ly): (Vec<f64>, Vec<f64>) = points.iter().map(|(x, y)| (x.ln(), y.ln())).unzip();
    let (mx, my) = (lx.iter().sum::<f64>() / n, ly.iter().sum::<f64>() / n);
    let sxy: f64 = lx.iter().zip(&ly).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = lx.iter().map(|x| (x - mx).powi(2)).sum();
    sxy / sxx
}

fn qdd_text(qdd: Option<usize>) -> String {
    match qdd {
        Some(ops) => format!("q̈ ops {ops} (solve written out)"),
        None => "q̈ by the runtime's Cholesky loop".into(),
    }
}

fn main() {
    if std::env::args().nth(1).as_deref() == Some("show") {
        show(3);
        return;
    }
    let (attr, item) = brick_rod::brick_rod();
    let (time, ops, bytes, qdd) = measure(&attr, &item);
    println!(
        "brick-rod: expansion median {time:.4} s, M+f ops {ops}, emitted {bytes} bytes, {}",
        qdd_text(qdd)
    );
    let mut fits: [Vec<(f64, f64)>; 3] = Default::default();
    for n in [2usize, 3, 5, 10, 20, 40] {
        let (attr, item) = declaration(n);
        let (time, ops, bytes, _) = measure(&attr, &item);
        let (iattr, iitem) = pendulum::indexed_pendulum(n);
        let (itime, iops, _, qdd) = measure(&iattr, &iitem);
        println!(
            "N = {n:2}: expansion median {time:.4} s, M+f ops {ops}, emitted {bytes} bytes; \
             indexed syntax: {itime:.4} s, M+f ops {iops}; {}",
            qdd_text(qdd)
        );
        assert_eq!(ops, iops, "the two declarations differ");
        if n >= 5 {
            let x = n as f64;
            fits[0].push((x, itime));
            fits[1].push((x, bytes as f64));
            fits[2].push((x, ops as f64));
        }
    }
    println!(
        "fitted exponents over N = 5..40 (y ~ N^p): expansion time (indexed) {:.2}, \
         emitted bytes {:.2}, M+f ops {:.2}",
        exponent(&fits[0]),
        exponent(&fits[1]),
        exponent(&fits[2])
    );
}

#[allow(dead_code)]
fn show(n: usize) {
    let (attr, item) = declaration(n);
    let d = lagrangian_engine::Derived::new(attr, item).ok().unwrap();
    println!(
        "{}",
        d.equations_text(lagrangian_engine::print::Style::Text)
    );
}
