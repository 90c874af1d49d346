//! A structurally sparse mass matrix costs its nonzero entries, not N²
//! (issue 14): the emitted tokens of a diagonal system grow linearly in N,
//! the largest indexed system (10⁴ coordinates) expands within the default
//! emit budget, and the sparse layout's generated code and texts say the
//! same as the dense one's (its values are checked in the facade's
//! `tests/sparse_mass.rs`).

use lagrangian_engine::expand::DEFAULT_EMIT_BUDGET;
use lagrangian_engine::{Derived, expand_checked};
use quote::quote;

use lagrangian_engine_fixtures::oscillators::{oscillators, token_trees as count};

fn tokens(n: usize) -> usize {
    let (attr, item) = oscillators(n, false);
    count(expand_checked(attr, item).unwrap_or_else(|f| panic!("{}", f.error)))
}

#[test]
fn diagonal_tokens_grow_linearly() {
    // With M written entry by entry (zeros included) the count grows as N²:
    // a ratio near 4 from N = 200 to 400. Written as its nonzero entries, it
    // is about 2 (the per-coordinate code, texts and docs).
    let (small, large) = (tokens(200), tokens(400));
    let ratio = large as f64 / small as f64;
    println!("tokens: N = 200: {small}, N = 400: {large}, ratio {ratio:.3}");
    assert!(ratio < 2.5, "ratio {ratio}");
    // And far below what 400² entries alone would be.
    assert!(large < 400 * 400, "{large} tokens");
}

#[test]
fn ten_thousand_coordinates_expand_within_the_budget() {
    // The largest indexed name: refused by the emit budget before lowering
    // (it counted the N² entries of M), and before that 7 minutes and
    // 24 GB (issue 14).
    let (attr, item) = oscillators(10_000, false);
    let d = Derived::new(attr, item).unwrap_or_else(|f| panic!("{}", f.error));
    let size = d.emitted_estimate();
    println!(
        "N = 10000: {size} of the emit budget, {} nodes",
        d.graph.len()
    );
    assert!(size < DEFAULT_EMIT_BUDGET, "{size}");
    // M is its diagonal: 10⁴ entries, not 10⁸.
    assert_eq!(d.equations.mass.upper_count(), 10_000);
    assert_eq!(d.equations.mass.nonzero_count(), 10_000);
    let text = d.equations_text(lagrangian_engine::print::Style::Text);
    assert_eq!(text.matches("M[").count(), 10_000);
    assert!(text.contains("M[9999][9999] = m[9999]"), "the last entry");
    assert!(text.contains("\nall other entries of M are 0\n"));
}

#[test]
fn sparse_text_lists_the_nonzero_entries_and_says_the_rest_is_zero() {
    // A diagonal M of 12 (144 > 8 · 12 entries: the sparse layout) and one
    // of 3 (the dense layout, every entry as before).
    let d = |n| {
        let (attr, item) = oscillators(n, false);
        Derived::new(attr, item).unwrap_or_else(|f| panic!("{}", f.error))
    };
    let (sparse, dense) = (d(12), d(3));
    let text = sparse.equations_text(lagrangian_engine::print::Style::Text);
    let mass_lines: Vec<&str> = text.lines().filter(|l| l.starts_with("M[")).collect();
    assert_eq!(mass_lines.len(), 12, "{text}");
    for (i, line) in mass_lines.iter().enumerate() {
        assert_eq!(*line, format!("M[{i}][{i}] = m[{i}]"));
    }
    let rest = text
        .lines()
        .position(|l| l == "all other entries of M are 0");
    let f0 = text.lines().position(|l| l.starts_with("f[0]"));
    assert!(rest.is_some() && rest < f0, "{text}");
    let latex = sparse.equations_text(lagrangian_engine::print::Style::Latex);
    assert!(latex.contains("&\\text{all other entries of } M \\text{ are } 0 \\\\"));
    // Each entry's own text is the same in both layouts: m[i] on the
    // diagonal, 0 elsewhere.
    for d in [&sparse, &dense] {
        let (mass, _) = d.entry_texts();
        let n = mass.len();
        for (i, row) in mass.iter().enumerate() {
            for (j, e) in row.iter().enumerate() {
                let want = if i == j {
                    format!("m[{i}]")
                } else {
                    "0".into()
                };
                assert_eq!(*e, want, "N = {n}, M[{i}][{j}]");
            }
        }
    }
    let dense_text = dense.equations_text(lagrangian_engine::print::Style::Text);
    assert!(dense_text.contains("M[0][1] = 0") && !dense_text.contains("all other"));
    // The generated constants: the sparse one is a zeroed array with the 12
    // diagonal texts written in.
    let generated = sparse.generate().to_string();
    let start = generated
        .find("const MASS_MATRIX_TEXT")
        .expect("the constant");
    let len = generated[start..]
        .find("const FORCING_TEXT")
        .expect("the next constant");
    let text_const = &generated[start..start + len];
    assert!(text_const.contains("[[\"0\" ; 12] ; 12]"), "{text_const}");
    assert_eq!(text_const.matches("\"m[").count(), 12, "{text_const}");
}

#[test]
fn a_dense_mass_matrix_from_few_nodes_stops_at_the_budget() {
    // T = ½ m (Σ q̇ᵢ)²: every entry of M is m, one node, so the node budget
    // never stops its N²/2 = 5·10⁷ entries; the emit budget does, while M
    // is derived.
    let attr = quote!(
        const N = 10000,
        coordinates(th[N]),
        kinetic = 0.5 * m * sum(0..N, |i| dt(th[i])).powi(2),
    );
    let item = quote!(
        pub struct D {
            pub m: f64,
        }
    );
    let t = std::time::Instant::now();
    let err = match Derived::new(attr, item) {
        Ok(_) => panic!("a dense M of 10⁴ coordinates was accepted"),
        Err(f) => f.error.to_string(),
    };
    println!("refused after {:?}: {err}", t.elapsed());
    assert!(
        err.contains("more nonzero entries in its upper triangle than the emit budget of 1000000"),
        "{err}"
    );
}
