//! The printed equations of large systems: shared subexpressions named
//! `c₁ = …` before the lines that use them, per-entry texts that define the
//! names they use, sizes that grow with the DAG, and small systems printed
//! inline exactly as derived.

use lagrangian_engine::Derived;
use lagrangian_engine::expr::{Func, Graph, Sym};
use lagrangian_engine::print::{self, MAX_INLINE_DEPTH, Names, Style};
use lagrangian_engine_fixtures::{brick_rod, pendulum};
use proc_macro2::TokenStream;
use quote::quote;

fn derived(attr: TokenStream, item: TokenStream) -> Derived {
    Derived::new(attr, item).ok().expect("derives")
}

fn with_jacobians(attr: TokenStream) -> TokenStream {
    quote!(#attr jacobians,)
}

/// Whether `c` is a subscript digit.
fn subscript(c: char) -> bool {
    ('₀'..='₉').contains(&c)
}

/// The shared names (`c₁`, `w₁₂`) in `text`, in order of appearance.
fn names_in(text: &str) -> Vec<String> {
    let chars: Vec<char> = text.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        if chars[i].is_ascii_alphabetic() && chars.get(i + 1).is_some_and(|&c| subscript(c)) {
            let mut j = i + 1;
            while j < chars.len() && subscript(chars[j]) {
                j += 1;
            }
            out.push(chars[i..j].iter().collect());
            i = j;
        } else {
            i += 1;
        }
    }
    out
}

/// Checks that every name `text` uses is defined on an earlier line, once,
/// and that every definition is used; returns the number of definitions.
fn check_definitions(text: &str) -> usize {
    let mut defined = Vec::new();
    for line in text.lines() {
        let (lhs, rhs) = line.split_once(" = ").expect("`lhs = rhs` lines");
        for name in names_in(rhs) {
            assert!(
                defined.contains(&name),
                "{name} used before it is defined: {line}"
            );
        }
        if names_in(lhs).len() == 1 {
            assert!(!defined.contains(&lhs.to_string()), "{lhs} defined twice");
            defined.push(lhs.to_string());
        }
    }
    for name in &defined {
        let uses = text.matches(name.as_str()).count();
        assert!(uses >= 2, "{name} defined but never used");
    }
    defined.len()
}

#[test]
fn small_systems_print_inline_as_derived() {
    let (attr, item) = brick_rod::brick_rod();
    let text = derived(attr, item).equations_text(Style::Text);
    // T, V, Q (3), M (6), f (3), and the rod tips' outputs (2 × 3).
    assert_eq!(text.lines().count(), 20, "{text}");
    assert!(text.contains("\ntip1[0] = x + l*sin(theta1)\n"), "{text}");
    assert!(names_in(&text).is_empty(), "{text}");
    assert!(
        text.contains("\nf[1] = 1/2*l*(f1 - mr*g*sin(theta1))\n"),
        "{text}"
    );
    let d = derived(
        quote! {
            coordinates(x, theta1, theta2),
            let p1 = [x + l1 * theta1.sin(), -l1 * theta1.cos(), 0.0],
            let p2 = p1 + [l2 * theta2.sin(), -l2 * theta2.cos(), 0.0],
            kinetic = 0.5 * m0 * dt(x).powi(2) + 0.5 * m1 * dt(p1).norm_squared()
                + 0.5 * m2 * dt(p2).norm_squared(),
            potential = g * (m1 * p1[1] + m2 * p2[1]),
        },
        quote!(
            pub struct S {
                pub m0: f64,
                pub m1: f64,
                pub m2: f64,
                pub l1: f64,
                pub l2: f64,
                pub g: f64,
            }
        ),
    );
    let text = d.equations_text(Style::Text);
    assert!(names_in(&text).is_empty(), "{text}");
}

#[test]
fn a_large_system_names_what_it_shares() {
    let (attr, item) = pendulum::indexed_pendulum(10);
    let d = derived(attr, item);
    let text = d.equations_text(Style::Text);
    assert!(!text.contains("too large"), "{text}");
    let defs = check_definitions(&text);
    assert!(defs >= 10, "{defs} names in\n{text}");
    // The lines of the entries, unchanged where small: M inline.
    assert!(text.contains("\nM[9][9] = m[9]*l[9]^2\n"), "{text}");
    // Numbered in the order they are met.
    let first: Vec<String> = text
        .lines()
        .filter_map(|l| l.split_once(" = "))
        .map(|(lhs, _)| lhs.to_string())
        .filter(|lhs| names_in(lhs).len() == 1)
        .take(3)
        .collect();
    assert_eq!(first, ["c₁", "c₂", "c₃"]);
    // LaTeX has the same lines, in the same order.
    let latex = d.equations_text(Style::Latex);
    assert_eq!(latex.lines().count(), text.lines().count() + 2);
    assert!(latex.contains("\nc_{1} &= "), "{latex}");
    assert!(latex.contains(&format!("\nc_{{{defs}}} &= ")), "{latex}");
}

#[test]
fn entry_texts_define_the_names_they_use() {
    let (attr, item) = pendulum::indexed_pendulum(10);
    let d = derived(attr, item);
    let text = d.equations_text(Style::Text);
    let (mass, forcing) = d.entry_texts();
    let mut with_names = 0;
    for (i, entry) in forcing.iter().enumerate() {
        let line = text
            .lines()
            .find_map(|l| l.strip_prefix(&format!("f[{i}] = ")))
            .expect("an f line");
        let Some((head, defs)) = entry.split_once(", where ") else {
            assert_eq!(entry, line);
            assert!(names_in(entry).is_empty(), "{entry}");
            continue;
        };
        with_names += 1;
        assert_eq!(head, line, "f[{i}]");
        // Each definition, in order, uses only names defined before it,
        // and everything the entry uses is defined.
        let mut defined = Vec::new();
        for def in defs.split("; ") {
            let (name, rhs) = def.split_once(" = ").expect("`name = rhs`");
            for used in names_in(rhs) {
                assert!(
                    defined.contains(&used),
                    "f[{i}]: {used} before its definition"
                );
            }
            // The same definition as in EQUATIONS.
            assert!(text.contains(&format!("\n{def}\n")), "f[{i}]: {def}");
            defined.push(name.to_string());
        }
        for used in names_in(head) {
            assert!(defined.contains(&used), "f[{i}]: {used} undefined");
        }
        // No more than it uses: each definition is needed by something.
        for name in &defined {
            assert!(
                entry.matches(name.as_str()).count() >= 2,
                "f[{i}]: {name} unused"
            );
        }
    }
    assert!(with_names >= 5, "{with_names} of the f entries use names");
    for (i, row) in mass.iter().enumerate() {
        for (j, entry) in row.iter().enumerate() {
            assert!(!entry.contains("where"), "M[{i}][{j}] = {entry}");
            assert_eq!(entry, &mass[j][i]);
        }
    }
}

#[test]
fn names_do_not_clash_with_the_symbols() {
    // `c[i]` prints as c_{i} and `k[i]` as k_{i} in LaTeX: the names take
    // the next free letter.
    let attr = quote! {
        const N = 4,
        coordinates(theta[N]),
        let p = scan(0..N, [0.0, 0.0, 0.0], |prev, i| {
            prev + k[i] * [theta[i].sin(), -theta[i].cos(), 0.0]
        }),
        kinetic = sum(0..N, |i| 0.5 * c[i] * dt(p[i]).norm_squared()),
        potential = sum(0..N, |i| c[i] * g * p[i][1]),
    };
    let item = quote!(
        pub struct P {
            pub c: [f64; N],
            pub k: [f64; N],
            pub g: f64,
        }
    );
    let d = derived(attr, item);
    let text = d.equations_text(Style::Text);
    let latex = d.equations_text(Style::Latex);
    assert!(text.contains("\nw₁ = "), "{text}");
    assert!(!text.contains("c₁"), "{text}");
    assert!(latex.contains("\nw_{1} &= "), "{latex}");
    check_definitions(&text);
}

#[test]
fn the_twenty_link_pendulum_prints_in_bounded_size() {
    // Measured: EQUATIONS 72 kB, EQUATIONS_LATEX 89 kB, the per-entry texts
    // 275 kB in all (each f entry repeats the definitions it uses). The
    // bounds leave room for changes of the derivation, not for growth with
    // the expression tree, which is far beyond them.
    let (attr, item) = pendulum::indexed_pendulum(20);
    let d = derived(with_jacobians(attr), item);
    let text = d.equations_text(Style::Text);
    let latex = d.equations_text(Style::Latex);
    let (mass, forcing) = d.entry_texts();
    let entries: usize = mass.iter().flatten().chain(&forcing).map(String::len).sum();
    assert!(text.len() < 150_000, "EQUATIONS {} bytes", text.len());
    assert!(
        latex.len() < 180_000,
        "EQUATIONS_LATEX {} bytes",
        latex.len()
    );
    assert!(entries < 550_000, "entries {entries} bytes");
    check_definitions(&text);
}

/// `e_{k+1} = sin(e_k) + e_k·cos(e_k)`: a DAG of 4 nodes per level whose
/// tree doubles in size at every level.
fn doubling(g: &mut Graph, levels: usize) -> lagrangian_engine::expr::Id {
    let x = g.sym(Sym::Coord(0));
    let y = g.sym(Sym::Param(0));
    let mut e = g.add(x, y);
    for _ in 0..levels {
        let s = g.func(Func::Sin, e);
        let c = g.func(Func::Cos, e);
        let ec = g.mul(e, c);
        e = g.add(s, ec);
    }
    e
}

#[test]
fn an_exponential_tree_prints_in_linear_size() {
    let mut g = Graph::new();
    let e = doubling(&mut g, 60);
    let params = vec!["a".to_string()];
    let coords = vec!["x".to_string()];
    let names = Names {
        params: &params,
        coords: &coords,
        inputs: &[],
    };
    let text = print::print(&g, &names, e, Style::Text);
    // The tree has about 2⁶⁰ nodes. A level is 7 nodes over the one below,
    // under `SHARE_MIN_NODES`, so every second level gets a name: 30
    // definitions of about 100 bytes.
    assert!(text.len() < 60 * 80, "{} bytes: {text}", text.len());
    let (head, defs) = text.split_once(", where ").expect("names");
    assert!(names_in(head).len() >= 2, "{head}");
    assert_eq!(defs.split("; ").count(), 30, "{defs}");
}

#[test]
fn deep_nesting_is_cut_by_names() {
    let mut g = Graph::new();
    let mut e = g.sym(Sym::Coord(0));
    for _ in 0..500 {
        e = g.func(Func::Sin, e);
    }
    let coords = vec!["x".to_string()];
    let names = Names {
        params: &[],
        coords: &coords,
        inputs: &[],
    };
    let text = print::print(&g, &names, e, Style::Text);
    for part in text.split([',', ';']) {
        let depth = part.matches('(').count();
        assert!(depth <= MAX_INLINE_DEPTH as usize, "depth {depth}: {part}");
    }
    // 500 nested sines, every one written once.
    assert_eq!(text.matches("sin(").count(), 500);
}

#[test]
fn excerpts_for_the_method_docs_define_their_names() {
    let (attr, item) = pendulum::indexed_pendulum(10);
    let d = derived(attr, item);
    let forcing = d.equations_excerpt(&["f[", "Q["]);
    let defs = check_definitions(&forcing);
    assert!(defs >= 10, "{forcing}");
    assert_eq!(forcing.lines().filter(|l| l.starts_with("f[")).count(), 10);
    assert_eq!(forcing.lines().filter(|l| l.starts_with("Q[")).count(), 10);
    // M prints inline: its excerpt is the M lines of EQUATIONS.
    let text = d.equations_text(Style::Text);
    let mass: Vec<&str> = text.lines().filter(|l| l.starts_with("M[")).collect();
    assert_eq!(d.equations_excerpt(&["M["]), mass.join("\n"));
}
