//! Defined behaviour at the edges of the declaration language, through the
//! macro's entry point without rustc: deep nesting, huge literals and
//! exponents, constant singularities and derivations that outgrow the node
//! budget. Each ends in generated code or a `syn::Error` that says what to do.

use std::time::{Duration, Instant};

use lagrangian_engine::expand_checked;
use lagrangian_engine::parse::MAX_DEPTH;
use proc_macro2::TokenStream;

fn item() -> TokenStream {
    "pub struct S { pub m: f64, pub k: f64 }".parse().unwrap()
}

/// Expands `attr` in a thread with a 2 MiB stack (rustc gives a proc-macro
/// more), returning the error messages, or `None` for generated code.
fn expand(attr: String) -> Option<Vec<String>> {
    expand_counted(attr).0
}

/// [`expand`], with the expression nodes the expansion asked for
/// (`lagrangian_engine::work::interned`, counted on the expanding thread).
fn expand_counted(attr: String) -> (Option<Vec<String>>, u64) {
    std::thread::Builder::new()
        .stack_size(2 << 20)
        .spawn(move || {
            let attr: TokenStream = attr.parse().expect("attribute tokens");
            let before = lagrangian_engine::work::interned();
            let out = match expand_checked(attr, item()) {
                Ok(tokens) => {
                    syn::parse2::<syn::File>(tokens).expect("generated code is a Rust file");
                    None
                }
                Err(f) => Some(f.error.into_iter().map(|e| e.to_string()).collect()),
            };
            (out, lagrangian_engine::work::interned() - before)
        })
        .unwrap()
        .join()
        .expect("no panic")
}

fn with_potential(v: &str) -> String {
    format!("coordinates(x), kinetic = 0.5 * m * dt(x).powi(2), potential = {v}")
}

fn assert_error(attr: String, expected: &str) -> Vec<String> {
    let errors = expand(attr).expect("an error");
    assert!(
        errors.iter().any(|e| e.contains(expected)),
        "expected `{expected}` in {errors:#?}"
    );
    errors
}

/// `n` levels of each kind of nesting around `x`.
fn nested(kind: &str, n: usize) -> String {
    match kind {
        "parens" => format!("{}x{}", "(".repeat(n), ")".repeat(n)),
        "minus" => format!("{}x", "-".repeat(n)),
        "spaced minus" => format!("{}x", "- ".repeat(n)),
        "sums" => format!("{}x{}", "(x + ".repeat(n), ")".repeat(n)),
        "blocks" => format!("{}x{}", "{".repeat(n), "}".repeat(n)),
        "lets" => {
            let mut s = String::new();
            for i in 0..n {
                s.push_str(&format!("{{ let a{i} = x; "));
            }
            s.push('x');
            s.push_str(&" }".repeat(n));
            s
        }
        "calls" => format!("{}x{}", "sin(".repeat(n), ")".repeat(n)),
        "methods" => format!("x{}", ".sin()".repeat(n)),
        "dt" => format!("{}x{}", "dt(".repeat(n), ")".repeat(n)),
        "indexes" => format!("[x]{}", "[0]".repeat(n)),
        "fields" => format!("x{}", ".a".repeat(n)),
        "vectors" => format!("{}x{}.norm()", "[".repeat(n), "]".repeat(n)),
        _ => unreachable!(),
    }
}

const KINDS: &[&str] = &[
    "parens",
    "minus",
    "spaced minus",
    "sums",
    "blocks",
    "lets",
    "calls",
    "methods",
    "dt",
    "indexes",
    "fields",
    "vectors",
];

#[test]
fn nesting_1000_levels_deep_is_an_error_not_a_stack_overflow() {
    for kind in KINDS {
        let start = Instant::now();
        let (errors, interned) = expand_counted(with_potential(&nested(kind, 1000)));
        let errors = errors.expect("an error");
        let took = start.elapsed();
        // Refused while parsing, or at the nested term after a few nodes of
        // the kinetic energy (measured: 0, or 12 for methods, indexes and
        // fields); deriving through the nesting would ask for thousands.
        assert!(interned <= 100, "{kind}: {interned} nodes");
        // Time only as a hang guard, far above any loaded machine.
        assert!(took < Duration::from_secs(60), "{kind}: {took:?}");
        if !matches!(*kind, "indexes" | "fields") {
            let msg = format!("expression nested more than {MAX_DEPTH} levels deep");
            assert!(
                errors.iter().any(|e| e.contains(&msg)),
                "{kind}: {errors:#?}"
            );
        }
    }
}

#[test]
fn nesting_up_to_the_limit_is_fine() {
    // Every level within the limit, with the declaration around it.
    for kind in ["parens", "sums", "blocks", "lets", "calls", "methods"] {
        let n = MAX_DEPTH - 4;
        assert_eq!(expand(with_potential(&nested(kind, n))), None, "{kind}");
    }
}

#[test]
fn long_sums_and_products_are_not_deep() {
    for op in ["+", "*", "-"] {
        let e = format!("x{}", format!(" {op} x").repeat(5000));
        assert_eq!(expand(with_potential(&e)), None, "{op}");
    }
}

#[test]
fn deep_struct_is_an_error() {
    let e = std::thread::Builder::new()
        .stack_size(2 << 20)
        .spawn(|| {
            let attr: TokenStream = "coordinates(x), kinetic = dt(x).powi(2)".parse().unwrap();
            let item = format!(
                "struct S {{ a: {}f64{} }}",
                "(".repeat(1000),
                ")".repeat(1000)
            );
            let item: TokenStream = item.parse().unwrap();
            expand_checked(attr, item)
                .err()
                .map(|f| f.error.to_string())
        })
        .unwrap()
        .join()
        .unwrap()
        .expect("an error");
    assert!(e.contains("nested more than"), "{e}");
}

#[test]
fn huge_literals_are_too_large_for_f64() {
    for lit in [
        "1e309",
        "1e400",
        &"9".repeat(400),
        &format!("{}.0", "9".repeat(400)),
    ] {
        assert_error(
            with_potential(&format!("k * x * {lit}")),
            "too large for f64",
        );
    }
    // Large but finite, and subnormal, are fine.
    for lit in [
        "1e308",
        "1.7976931348623157e308",
        "1e-320",
        "-0.0",
        "18446744073709551616",
    ] {
        assert_eq!(
            expand(with_potential(&format!("k * x * {lit}"))),
            None,
            "{lit}"
        );
    }
}

#[test]
fn huge_integer_exponents_become_powf() {
    // Documented in `Graph::powi`: exponents beyond ±64 become `powf`.
    for k in [
        "65",
        "-65",
        "2147483647",
        "-2147483648",
        "9223372036854775807",
    ] {
        let e = format!("k * (x * x + 1.0).powi({k})");
        assert_eq!(expand(with_potential(&e)), None, "powi({k})");
    }
    // Beyond i64 the exponent is no integer literal `powi` can take.
    assert_error(
        with_potential("x.powi(99999999999999999999)"),
        "`powi` takes an integer exponent",
    );
    // A constant raised that far overflows, and says so.
    assert_error(
        with_potential("(2.0).powi(2147483647) * x"),
        "evaluates to inf",
    );
}

#[test]
fn division_by_a_literal_zero_is_an_error() {
    for e in [
        "x / 0.0",
        "x / 0",
        "x / -0.0",
        "x / (1.0 - 1.0)",
        "[x, x][0] / 0.0",
        "x.recip() / (0.0 * k)",
    ] {
        assert_error(with_potential(e), "division by zero");
    }
    assert_error(with_potential("(0.0).recip() * x"), "reciprocal of zero");
    assert_error(
        with_potential("(0.0).powi(-1) * x"),
        "negative power of zero",
    );
}

#[test]
fn nan_constants_are_errors() {
    for e in [
        "(-1.0).sqrt() * x",
        "ln(0.0) * x",
        "(-1.0).ln() * x",
        "(2.0).acos() * x",
        "(0.0).powf(-1.0) * x",
        "(1e308).exp() * x",
        "(1e308 * 10.0) * x",
    ] {
        let errors = expand(with_potential(e)).expect("an error");
        assert!(
            errors
                .iter()
                .any(|m| m.contains("this constant expression evaluates to")),
            "{e}: {errors:#?}"
        );
    }
    assert_error(with_potential("(-1.0).sqrt() * x"), "evaluates to NaN");
}

/// Declarations whose derivation outgrows a budget of 20000 nodes. (At the
/// default budget the same growth takes seconds to reach it, too slow for a
/// unit test; see the fuzz example's `attr` mode.)
fn explosive() -> Vec<String> {
    // The same product built through `let`s, one factor at a time.
    let mut lets = String::from("let a0 = 1.0, ");
    for i in 1..40 {
        let prev = i - 1;
        lets.push_str(&format!(
            "let a{i} = a{prev} * (x + {i}.0 * y + z / {i}.0).sin(), "
        ));
    }
    let mut product = String::from("1.0");
    for i in 1..40 {
        product.push_str(&format!(" * (x + {i}.0 * y + z / {i}.0).sin()"));
    }
    vec![
        format!(
            "coordinates(x, y, z), node_budget = 5000, {lets} \
             kinetic = 0.5 * m * (dt(x).powi(2) + dt(y).powi(2) + dt(z).powi(2)) * a39, \
             potential = k * a39"
        ),
        format!(
            "coordinates(x, y, z), node_budget = 5000, \
             kinetic = 0.5 * m * (dt(x).powi(2) + dt(y).powi(2) + dt(z).powi(2)) * {product}, \
             potential = k * {product}"
        ),
    ]
}

#[test]
fn over_budget_is_a_quick_error_that_says_what_to_do() {
    for attr in explosive() {
        let start = Instant::now();
        let (errors, interned) = expand_counted(attr.clone());
        let errors = errors.expect("an error");
        assert!(
            errors
                .iter()
                .any(|e| e.contains("exceeded the node budget")),
            "{errors:#?}"
        );
        let took = start.elapsed();
        // Stopped soon after the 5,000 nodes it may create: measured 20,075
        // and 20,425 nodes asked for (memo hits included), bounded here by
        // ten times the budget.
        assert!(interned <= 50_000, "{interned} nodes for {attr}");
        assert!(
            errors.iter().any(|e| e.contains("node_budget = <integer>")),
            "{errors:#?}"
        );
        // Time only as a hang guard, far above any loaded machine.
        assert!(took < Duration::from_secs(60), "{took:?} for {attr}");
    }
}

#[test]
fn node_budget_option_lowers_and_raises_the_budget() {
    let small = "coordinates(x), node_budget = 10, kinetic = 0.5 * m * dt(x).powi(2), \
                 potential = k * x.sin() * x.cos()";
    let errors = assert_error(small.into(), "node budget of 10 expression nodes");
    assert!(errors[0].contains("node_budget"), "{errors:#?}");
    let big = small.replace("= 10,", "= 100000,");
    assert_eq!(expand(big), None);
    assert_error(
        "coordinates(x), node_budget = 99999999999999999999999, kinetic = dt(x)".into(),
        "`node_budget` must be a non-negative integer",
    );
    assert_error(
        "coordinates(x), node_budget = 10, node_budget = 20, kinetic = dt(x)".into(),
        "`node_budget` is declared twice",
    );
}

/// A struct field whose type nests generics `depth` levels deep, besides
/// the `f64` parameters, expanded in a 2 MiB thread (a proc-macro's stack
/// is the compiler's, at least 8 MiB).
fn expand_with_field_type(depth: usize) -> Result<(), Vec<String>> {
    std::thread::Builder::new()
        .stack_size(2 << 20)
        .spawn(move || {
            let ty = format!("{}f64{}", "Option<".repeat(depth), ">".repeat(depth));
            let item: TokenStream = format!("pub struct S {{ pub m: f64, pub extra: {ty} }}")
                .parse()
                .expect("item tokens");
            let attr: TokenStream = "coordinates(x), kinetic = 0.5 * m * dt(x).powi(2)"
                .parse()
                .expect("attribute tokens");
            match expand_checked(attr, item) {
                Ok(_) => Ok(()),
                Err(f) => Err(f.error.into_iter().map(|e| e.to_string()).collect()),
            }
        })
        .unwrap()
        .join()
        .expect("no panic, no stack overflow")
}

#[test]
fn deeply_nested_field_types_are_an_error_not_a_crash() {
    // Shallow: the field is reported as not a parameter (`f64`), normally.
    let shallow = expand_with_field_type(3).expect_err("a non-f64 field");
    assert!(!shallow.is_empty());
    // Deep: nesting past the limit is an error at the struct, before syn
    // (whose type parser recurses several frames per level) sees it.
    let deep = expand_with_field_type(5000).expect_err("too deep");
    assert!(
        deep.iter().any(|e| e.contains("nested more than")),
        "{deep:#?}"
    );
}
