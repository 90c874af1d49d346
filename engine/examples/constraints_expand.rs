//! Times the expansion (derivation, CSE, emission, `GENERATED_RUST`) of the
//! constrained declarations of `models/src/linkages.rs` and prints the
//! operations of each generated program (BENCHMARKS.md, "Constraints").
//!
//! `cargo run --release -p lagrangian-engine --example constraints_expand`

use std::time::Instant;

use quote::ToTokens;

fn main() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../models/src/linkages.rs");
    let text = std::fs::read_to_string(path).expect("models/src/linkages.rs");
    let file = syn::parse_file(&text).expect("it parses");
    for item in file.items {
        let syn::Item::Struct(mut s) = item else {
            continue;
        };
        let Some(pos) = s.attrs.iter().position(|a| a.path().is_ident("lagrangian")) else {
            continue;
        };
        let attr = s.attrs.remove(pos);
        let syn::Meta::List(list) = attr.meta else {
            continue;
        };
        let (args, item) = (list.tokens, s.to_token_stream());
        let mut times = Vec::new();
        for _ in 0..11 {
            let t = Instant::now();
            let d = lagrangian_engine::Derived::new(args.clone(), item.clone())
                .unwrap_or_else(|_| panic!("{} expands", s.ident));
            std::hint::black_box(d.generate());
            times.push(t.elapsed().as_secs_f64());
        }
        times.sort_by(f64::total_cmp);
        let Ok(d) = lagrangian_engine::Derived::new(args, item) else {
            continue;
        };
        let ops: Vec<String> = d
            .programs()
            .iter()
            .filter(|(name, _)| {
                name.starts_with("constraint") || name.starts_with("mass_matrix_and")
            })
            .map(|(name, p)| format!("{name} {}", p.op_count()))
            .collect();
        println!(
            "{:<18} expansion median {:.1} ms; ops: {}",
            s.ident,
            times[5] * 1e3,
            ops.join(", ")
        );
    }
}
