//! The flexible brick-rods of `models/src/flexible.rs` (N = 1 … 6 assumed
//! modes per rod), read from the models' source: the declaration with its
//! energies as `integral(..)`s along the rods against the one with every
//! integral worked out by hand. Prints the expansion time (median of 5),
//! the nodes of the derivation and the emitted operation counts of
//! `mass_matrix_and_forcing` and `accelerations`.
//!
//! `cargo run --release -p lagrangian-engine --example flexible_expand`
use std::time::Instant;

use lagrangian_engine_fixtures::brick_rod::declaration_in_macro;
use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};

fn ops(d: &lagrangian_engine::Derived, name: &str) -> usize {
    d.programs()
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, p)| p.op_count())
        .unwrap()
}

fn main() {
    println!("| N | declaration | expansion (median of 5) | nodes | M+f ops | accelerations ops |");
    println!("| --- | --- | --- | --- | --- | --- |");
    for n in 1..=6usize {
        for (label, mac) in [
            ("integral", "flexible_brick_rods"),
            ("by hand", "hand_flexible_brick_rods"),
        ] {
            let name = format_ident!("Flex{n}");
            let lit = Literal::usize_unsuffixed(n);
            let args: [(&str, TokenStream); 2] = [("name", quote!(#name)), ("n", quote!(#lit))];
            let (attr, item) = declaration_in_macro("models/src/flexible.rs", mac, &args);
            let mut times = Vec::new();
            let (mut nodes, mut mf, mut qdd) = (0, 0, None);
            for _ in 0..5 {
                let t = Instant::now();
                let d = lagrangian_engine::Derived::new(attr.clone(), item.clone())
                    .unwrap_or_else(|f| panic!("{}", f.error));
                let _tokens = d.generate();
                times.push(t.elapsed().as_secs_f64());
                nodes = d.graph.len();
                mf = ops(&d, "mass_matrix_and_forcing");
                qdd = d
                    .solve_plan()
                    .map(|plan| ops(&d, "accelerations (M and f)") + plan.op_count());
            }
            times.sort_by(f64::total_cmp);
            println!(
                "| {n} | {label} | {:.1} ms | {nodes} | {mf} | {} |",
                times[2] * 1e3,
                qdd.map_or("(runtime solve)".to_string(), |n| n.to_string())
            );
        }
    }
}
