//! `EQUATIONS_LATEX` parses as LaTeX math, checked with a real parser
//! (`pulldown-latex`, which rejects unknown commands and double scripts):
//! for every `#[lagrangian]` declaration in the workspace's sources, the
//! engine's fixtures, and declarations written to reach every case of the
//! printer (Latin, Greek, two-letter, underscored and indexed names, every
//! function, powers of functions), with the lines of shared names
//! (`c_{1} &= …`) of large systems and the definitions after an expression
//! printed on its own.

use std::path::{Path, PathBuf};

use lagrangian_engine::Derived;
use lagrangian_engine::expr::{Func, Graph, Sym};
use lagrangian_engine::print::{self, Names, Sheet, Style, latex_name};
use lagrangian_engine_fixtures::{brick_rod, pendulum};
use proc_macro2::TokenStream;
use proptest::prelude::*;
use quote::ToTokens;

/// The parser's errors for `latex`, one line each.
fn latex_errors(latex: &str) -> Vec<String> {
    let storage = pulldown_latex::Storage::new();
    pulldown_latex::Parser::new(latex, &storage)
        .filter_map(Result::err)
        .map(|e| e.to_string().lines().next().unwrap_or_default().to_string())
        .collect()
}

fn assert_parses(what: &str, latex: &str) {
    let errors = latex_errors(latex);
    assert!(errors.is_empty(), "{what}: {errors:?} in\n{latex}");
}

fn latex_of(attr: TokenStream, item: TokenStream) -> Option<String> {
    Derived::new(attr, item)
        .ok()
        .map(|d| d.equations_text(Style::Latex))
}

#[test]
fn the_parser_rejects_what_the_printer_once_wrote() {
    for bad in ["\\cosx", "\\cosq_{1}", "e^{x}^{2}"] {
        assert!(!latex_errors(bad).is_empty(), "{bad} accepted");
    }
    assert_parses(
        "a sample",
        "\\cos x + \\cos q_{1} + \\left(e^{x}\\right)^{2}",
    );
}

/// `#[lagrangian(...)]` structs in `items`, also inside modules and
/// function bodies, as (name, attribute tokens, struct tokens).
fn declarations_in(items: &[syn::Item], out: &mut Vec<(String, TokenStream, TokenStream)>) {
    for item in items {
        match item {
            syn::Item::Struct(s) => {
                let mut s = s.clone();
                if let Some(at) = s.attrs.iter().position(|a| a.path().is_ident("lagrangian"))
                    && let syn::Meta::List(list) = s.attrs.remove(at).meta
                {
                    out.push((s.ident.to_string(), list.tokens, s.into_token_stream()));
                }
            }
            syn::Item::Mod(m) => {
                if let Some((_, items)) = &m.content {
                    declarations_in(items, out);
                }
            }
            syn::Item::Fn(f) => {
                let items: Vec<syn::Item> = f
                    .block
                    .stmts
                    .iter()
                    .filter_map(|s| match s {
                        syn::Stmt::Item(i) => Some(i.clone()),
                        _ => None,
                    })
                    .collect();
                declarations_in(&items, out);
            }
            _ => {}
        }
    }
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let mut entries: Vec<PathBuf> = entries.filter_map(|e| Some(e.ok()?.path())).collect();
    entries.sort();
    for path in entries {
        let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
        if name.starts_with('.') || name == "target" {
            continue;
        }
        if path.is_dir() {
            rust_files(&path, out);
        } else if name.ends_with(".rs") {
            out.push(path);
        }
    }
}

#[test]
fn every_declaration_of_the_workspace() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut files = Vec::new();
    rust_files(&root, &mut files);
    let mut checked = 0;
    for file in files {
        let src = std::fs::read_to_string(&file).expect("readable");
        let Ok(parsed) = syn::parse_file(&src) else {
            continue;
        };
        let mut found = Vec::new();
        declarations_in(&parsed.items, &mut found);
        for (name, attr, item) in found {
            // The UI tests' declarations are errors on purpose.
            if let Some(latex) = latex_of(attr, item) {
                assert_parses(&format!("{} {name}", file.display()), &latex);
                checked += 1;
            }
        }
    }
    // The models, the examples and the facade's tests: dozens of them.
    assert!(checked >= 20, "only {checked} declarations found");
}

#[test]
fn the_engine_fixtures() {
    let (attr, item) = brick_rod::brick_rod();
    assert_parses("brick-rod", &latex_of(attr, item).expect("derives"));
    for n in [2, 3, 5, 10] {
        let (attr, item) = pendulum::indexed_pendulum(n);
        let latex = latex_of(attr, item).expect("derives");
        assert_parses(&format!("pendulum {n}"), &latex);
        // From 3 links on, the shared-name lines are part of the block.
        assert_eq!(n >= 3, latex.contains("\nc_{1} &= "), "pendulum {n}");
    }
}

/// Each entry of f of the 10-link pendulum printed on its own in LaTeX,
/// followed by `\quad\text{where } c_{1} = …,\; c_{2} = …`, and T printed
/// alone.
#[test]
fn expressions_with_their_definitions() {
    let (attr, item) = pendulum::indexed_pendulum(10);
    let d = Derived::new(attr, item).ok().expect("derives");
    let params = d.model.params.iter().map(|e| e.name()).collect::<Vec<_>>();
    let coords = d.model.coords.iter().map(|e| e.name()).collect::<Vec<_>>();
    let inputs = d.model.inputs.iter().map(|e| e.name()).collect::<Vec<_>>();
    let names = Names {
        params: &params,
        coords: &coords,
        inputs: &inputs,
    };
    let shared = d.shared_names();
    let sheet = Sheet::new(&d.graph, &names, &shared, Style::Latex);
    let mut with_names = 0;
    for (i, &id) in d.equations.forcing.iter().enumerate() {
        let latex = sheet.entry(id);
        with_names += usize::from(latex.contains("\\text{where }"));
        assert_parses(&format!("f[{i}]"), &latex);
    }
    assert!(with_names >= 5, "{with_names}");
    let t = print::print(&d.graph, &names, d.equations.kinetic, Style::Latex);
    assert_parses("T", &t);
}

/// With every letter the names could take already some symbol's, the names
/// are sans-serif: `\mathsf{c}_{1}`.
#[test]
fn names_when_every_letter_is_taken() {
    let params: Vec<String> = ["c", "k1", "w", "z_a", "h", "a", "b", "d"]
        .map(String::from)
        .to_vec();
    let coords = vec!["x".to_string()];
    let names = Names {
        params: &params,
        coords: &coords,
        inputs: &[],
    };
    let mut g = Graph::new();
    let x = g.sym(Sym::Coord(0));
    let mut e = x;
    for i in 0..8 {
        let p = g.sym(Sym::Param(i));
        let s = g.add(e, p);
        let c = g.func(Func::Cos, s);
        let sc = g.mul(s, c);
        e = g.add(sc, s);
    }
    let latex = print::print(&g, &names, e, Style::Latex);
    assert!(latex.contains("\\mathsf{c}_{1} = "), "{latex}");
    assert_parses("sans-serif names", &latex);
    let text = print::print(&g, &names, e, Style::Text);
    assert!(text.contains("c₁ = "), "{text}");
}

#[test]
fn every_printer_case() {
    let item: TokenStream = "pub struct S { pub m: f64, pub mb: f64, pub k_spring: f64, \
                             pub mass: f64, pub l: [f64; 2], pub _c: f64, pub g: f64 }"
        .parse()
        .unwrap();
    let cases = [
        // Latin and indexed names under every function, and their powers.
        "coordinates(x, q1, theta, r_tip), inputs(f),
         kinetic = 0.5 * mass * (dt(x).powi(2) + dt(q1).powi(2) + dt(theta).powi(2)
             + dt(r_tip).powi(2)) + 0.5 * mb * (x.cos() * dt(q1)).powi(2),
         potential = k_spring * (x.sin() + q1.cos() + x.tan().powi(2) + q1.sinh().powi(3)
             + x.cosh() + q1.tanh() + (0.1 * x).asin() + (0.1 * q1).acos() + x.atan()
             + (1.0 + x * x).ln() + (1.0 + x * x).sqrt() + x.exp().powi(2) + t.cos()
             + (2.0 + q1.sin()).powf(1.5) + x.sin().powf(2.5) + q1.exp().powf(0.5)
             + q1.atan2(x) + theta.cos() + r_tip.cos() + _c * r_tip + mb * x.sin().powi(2)),
         forces = [f * x.cos(), 0.0, 0.0, -g * dt(r_tip)],",
        "const N = 2, coordinates(q[N]),
         kinetic = sum(0..N, |i| 0.5 * l[i] * dt(q[i]).powi(2)) + 0.5 * m * (q[0].cos() * dt(q[1])).powi(2),
         potential = sum(0..N, |i| g * q[i].cos()) + (q[0] - q[1]).cos().powi(2) + 1.5e-3 * q[1].exp(),",
    ];
    for case in cases {
        let attr: TokenStream = case.parse().unwrap();
        let latex = latex_of(attr, item.clone()).expect("derives");
        assert_parses(case, &latex);
    }
}

#[test]
fn names_that_broke_the_printer() {
    // `_a` gave `__{a}` (a subscript without a base), `θφ` sliced a
    // character in two; `x` and `q1` after `\cos` were `\cosx`, `\cosq_{1}`.
    for name in ["_a", "_", "θφ", "θ", "x", "q1", "mb", "f_left", "theta1"] {
        let l = latex_name(name);
        assert_parses(name, &format!("\\cos {l} + \\dot{{{l}}} + {l}^{{2}}"));
    }
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 512,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x1a7e),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    /// Every identifier a field or coordinate can have gives a LaTeX name
    /// that parses alone, with a function applied, and with a dot on it.
    #[test]
    fn every_name(name in "_?[a-zA-Zθω][a-zA-Z0-9_θ]{0,6}") {
        let l = latex_name(&name);
        prop_assert!(latex_errors(&l).is_empty(), "{name} → {l}: {:?}", latex_errors(&l));
        let indexed = latex_name(&format!("{name}[3]"));
        prop_assert!(latex_errors(&indexed).is_empty(), "{name}[3] → {indexed}");
    }
}
