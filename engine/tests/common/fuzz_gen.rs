//! The fuzzer's input generator and oracle, shared by `tests/fuzz.rs` (about
//! 10^4 cases) and `examples/fuzz.rs` (the long run).
//!
//! Six cases in ten are arbitrary token streams, four hostile declarations.
//! Every case is a pure function of `(seed, index)`, drawn from proptest's
//! seeded [`TestRng`], so a failure is reproduced from the two numbers alone.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::time::{Duration, Instant};

use lagrangian_engine::expand_checked;
use proc_macro2::{Delimiter, Group, Ident, Literal, Punct, Spacing, Span, TokenStream, TokenTree};
use proptest::prelude::Rng;
use proptest::test_runner::{RngAlgorithm, TestRng};

/// One generated input.
pub struct Case {
    /// The attribute's tokens.
    pub attr: TokenStream,
    /// The item's tokens.
    pub item: TokenStream,
}

/// How one case ended.
pub enum Outcome {
    /// Tokens that parse as a Rust file.
    Ok,
    /// A `syn::Error`.
    Err,
    /// A panic, or `Ok` tokens that are not a Rust file.
    Bug(String),
}

/// The deterministic RNG of case `index` of run `seed`.
pub fn rng(seed: u64, index: u64) -> TestRng {
    let mut bytes = [0u8; 32];
    bytes[..8].copy_from_slice(&seed.to_le_bytes());
    bytes[8..16].copy_from_slice(&index.to_le_bytes());
    TestRng::from_seed(RngAlgorithm::ChaCha, &bytes)
}

/// Case `index` of run `seed`: an arbitrary token stream or a hostile but
/// well-formed declaration.
pub fn case(seed: u64, index: u64) -> Case {
    let mut r = rng(seed, index);
    match r.random_range(0..10) {
        0..=5 => Case {
            attr: tokens(&mut r, 0),
            item: if r.random_bool(0.5) {
                tokens(&mut r, 0)
            } else {
                item(&mut r)
            },
        },
        _ => declaration(&mut r),
    }
}

/// Runs `expand_checked` on a case under `catch_unwind` and judges the result.
pub fn run(case: &Case) -> (Outcome, Duration) {
    let start = Instant::now();
    let r = catch_unwind(AssertUnwindSafe(|| {
        match expand_checked(case.attr.clone(), case.item.clone()) {
            Ok(tokens) => match syn::parse2::<syn::File>(tokens) {
                Ok(_) => Outcome::Ok,
                Err(e) => Outcome::Bug(format!("Ok tokens are not a Rust file: {e}")),
            },
            Err(f) => {
                // What `expand` does with it.
                let _ = f.error.to_compile_error();
                Outcome::Err
            }
        }
    }));
    let outcome = r.unwrap_or_else(|p| {
        let msg = p
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| p.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "non-string panic".into());
        Outcome::Bug(format!("panic: {msg}"))
    });
    (outcome, start.elapsed())
}

const WORDS: &[&str] = &[
    "coordinates",
    "inputs",
    "kinetic",
    "potential",
    "power",
    "forces",
    "dissipation",
    "let",
    "dt",
    "crate",
    "x",
    "y",
    "t",
    "m",
    "k",
    "u",
    "sin",
    "powi",
    "powf",
    "sqrt",
    "dot",
    "cross",
    "norm",
    "struct",
    "pub",
    "f64",
    "S",
    "consts",
    "PI",
    "self",
    "_",
    "r#type",
    "mut",
    "ref",
    "else",
    "fn",
];

const PUNCT: &[char] = &[
    '=', ',', ';', ':', '.', '+', '-', '*', '/', '#', '!', '<', '>', '&', '|', '^', '%', '@', '?',
    '~', '$', '\'',
];

const LITERALS: &[&str] = &[
    "0",
    "1",
    "2.5",
    "0.0",
    "1e308",
    "1e309",
    "1e400",
    "1e-320",
    "1e-400",
    "18446744073709551616",
    "340282366920938463463374607431768211456",
    "99999999999999999999999999999999999999999999999999999999999999999999999999999999\
     9999999999999999999999999999999999999999999999999999999999999999999999999999999999999999\
     9999999999999999999999999999999999999999999999999999999999999999999999999999999999999999\
     99999999999999999999999999999999999999999999999999999999999999999999999999.0",
    "2147483647",
    "2147483648",
    "9223372036854775807",
    "9223372036854775808",
    "1u8",
    "1f32",
    "1.0f64",
    "0x10",
    "0b1",
    "1_000",
    "\"str\"",
    "b'a'",
    "'c'",
    "true",
];

fn pick<'a>(r: &mut TestRng, xs: &[&'a str]) -> &'a str {
    xs[r.random_range(0..xs.len())]
}

/// An arbitrary token stream: words, punctuation, literals, nested groups.
pub fn tokens(r: &mut TestRng, depth: u32) -> TokenStream {
    let len = r.random_range(0..if depth == 0 { 24 } else { 8 });
    let mut out = TokenStream::new();
    for _ in 0..len {
        let tt: TokenTree = match r.random_range(0..10) {
            0..=3 => {
                let w = pick(r, WORDS);
                match w.strip_prefix("r#") {
                    Some(raw) => Ident::new_raw(raw, Span::call_site()).into(),
                    None => Ident::new(w, Span::call_site()).into(),
                }
            }
            4..=5 => {
                let c = PUNCT[r.random_range(0..PUNCT.len())];
                let spacing = if r.random_bool(0.5) {
                    Spacing::Alone
                } else {
                    Spacing::Joint
                };
                Punct::new(c, spacing).into()
            }
            6..=7 => {
                let l = pick(r, LITERALS);
                match l.parse::<Literal>() {
                    Ok(l) => l.into(),
                    Err(_) => Ident::new(l, Span::call_site()).into(),
                }
            }
            _ if depth < 6 => {
                let d = match r.random_range(0..4) {
                    0 => Delimiter::Parenthesis,
                    1 => Delimiter::Bracket,
                    2 => Delimiter::Brace,
                    _ => Delimiter::None,
                };
                Group::new(d, tokens(r, depth + 1)).into()
            }
            _ => Literal::f64_unsuffixed(r.random::<f64>() * 10.0).into(),
        };
        out.extend([tt]);
    }
    out
}

const PARAMS: &[&str] = &["m", "k", "l", "g"];

fn item(r: &mut TestRng) -> TokenStream {
    let mut s = String::from("pub struct S {");
    for p in PARAMS {
        if r.random_bool(0.9) {
            s.push_str(&format!("pub {p}: f64,"));
        }
    }
    if r.random_bool(0.05) {
        s.push_str("pub bad: i32,");
    }
    s.push('}');
    s.parse().expect("valid item")
}

/// Names in scope of a declaration.
struct Scope {
    coords: Vec<String>,
    names: Vec<String>,
}

/// A random, well-formed but hostile declaration.
pub fn declaration(r: &mut TestRng) -> Case {
    let n = r.random_range(1..=3);
    let coords: Vec<String> = ["x", "y", "z"][..n].iter().map(|s| s.to_string()).collect();
    let inputs: Vec<String> = ["u", "w"][..r.random_range(0..=2)]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let mut names: Vec<String> = PARAMS.iter().map(|s| s.to_string()).collect();
    names.extend(coords.iter().cloned());
    names.push("t".into());
    let mut attr = format!("coordinates({}),", coords.join(", "));
    if !inputs.is_empty() || r.random_bool(0.1) {
        attr.push_str(&format!("inputs({}),", inputs.join(", ")));
    }
    if r.random_bool(0.1) {
        attr.push_str(&format!("node_budget = {},", r.random_range(0..5000)));
    }
    let mut scope = Scope { coords, names };
    for i in 0..r.random_range(0..3) {
        let e = expr_upto(r, &scope, 5);
        attr.push_str(&format!("let s{i} = {e},"));
        scope.names.push(format!("s{i}"));
    }
    // A kinetic energy that usually is quadratic in the velocities.
    let mut kinetic = String::from("0.5 * m * (");
    for (i, c) in scope.coords.iter().enumerate() {
        if i > 0 {
            kinetic.push_str(" + ");
        }
        kinetic.push_str(&format!("dt({c}).powi(2)"));
    }
    kinetic.push(')');
    if r.random_bool(0.5) {
        let e = expr_upto(r, &scope, 5);
        kinetic = format!("{kinetic} * ({e}).powi(2)");
    }
    if r.random_bool(0.05) {
        kinetic = expr_upto(r, &scope, 5);
    }
    attr.push_str(&format!("kinetic = {kinetic},"));
    if r.random_bool(0.8) {
        let e = expr_upto(r, &scope, 5);
        attr.push_str(&format!("potential = {e},"));
    }
    scope.names.extend(inputs.iter().cloned());
    match r.random_range(0..4) {
        0 => {
            let v = scope.coords[0].clone();
            let e = expr_upto(r, &scope, 4);
            attr.push_str(&format!("power = ({e}) * dt({v}),"));
        }
        1 => {
            let k = if r.random_bool(0.8) {
                scope.coords.len()
            } else {
                r.random_range(1..5)
            };
            let es: Vec<String> = (0..k).map(|_| expr_upto(r, &scope, 4)).collect();
            attr.push_str(&format!("forces = [{}],", es.join(", ")));
        }
        _ => {}
    }
    if r.random_bool(0.2) {
        let v = scope.coords[0].clone();
        let e = expr_upto(r, &scope, 3);
        attr.push_str(&format!("dissipation = ({e}) * dt({v}).powi(2),"));
    }
    Case {
        attr: attr.parse().expect("generated attribute tokens"),
        item: item(r),
    }
}

const NUMBERS: &[&str] = &[
    "0.0",
    "0",
    "1.0",
    "2",
    "0.5",
    "-0.0",
    "1e308",
    "1e-320",
    "4.9e-324",
    "1.7976931348623157e308",
    "1e309",
    "(-1.0).sqrt()",
    "(0.0).ln()",
    "ln(0.0)",
    "(1.0 / 0.0)",
    "(0.0 / 0.0)",
    "(1e308 * 10.0)",
    "(-1.0).ln()",
    "(2.0).acos()",
    "(1e308).exp()",
    "(0.0).powf(-1.0)",
    "(0.0).powi(-1)",
    "(0.0).recip()",
    "core::f64::consts::PI",
    "PI",
];

/// A random expression of random depth below `max`.
fn expr_upto(r: &mut TestRng, s: &Scope, max: u32) -> String {
    let depth = r.random_range(1..max);
    expr(r, s, depth)
}

/// A random expression over the declaration language.
fn expr(r: &mut TestRng, s: &Scope, depth: u32) -> String {
    if depth == 0 || r.random_bool(0.2) {
        return match r.random_range(0..4) {
            0 => pick(r, NUMBERS).to_string(),
            1 => format!("{}", r.random::<f64>() * 4.0),
            _ => s.names[r.random_range(0..s.names.len())].clone(),
        };
    }
    let d = depth - 1;
    match r.random_range(0..22) {
        0 => format!("({} + {})", expr(r, s, d), expr(r, s, d)),
        1 => format!("({} - {})", expr(r, s, d), expr(r, s, d)),
        2 => format!("({} * {})", expr(r, s, d), expr(r, s, d)),
        3 => format!("({} / {})", expr(r, s, d), expr(r, s, d)),
        4 => format!("(-{})", expr(r, s, d)),
        5 => {
            let f = pick(
                r,
                &[
                    "sin", "cos", "tan", "asin", "acos", "atan", "sinh", "cosh", "tanh", "exp",
                    "ln", "sqrt", "log10", "log2", "cbrt", "recip", "abs", "norm",
                ],
            );
            format!("({}).{f}()", expr(r, s, d))
        }
        6 => {
            let k = pick(
                r,
                &[
                    "0",
                    "1",
                    "2",
                    "-1",
                    "-3",
                    "64",
                    "65",
                    "-65",
                    "1000",
                    "2147483647",
                    "-2147483648",
                    "9223372036854775807",
                    "-9223372036854775808",
                    "99999999999999999999",
                ],
            );
            format!("({}).powi({k})", expr(r, s, d))
        }
        7 => format!("({}).powf({})", expr(r, s, d), expr(r, s, d)),
        8 => format!("dt({})", expr(r, s, d)),
        9 => format!("({}).atan2({})", expr(r, s, d), expr(r, s, d)),
        10 => format!("({}).hypot({})", expr(r, s, d), expr(r, s, d)),
        11 => format!(
            "{}({})",
            pick(r, &["sin", "cos", "exp", "sqrt"]),
            expr(r, s, d)
        ),
        12 => {
            let v = vector(r, s, d);
            let w = vector(r, s, d);
            format!("{v}.dot({w})")
        }
        13 => format!("{}.norm_squared()", vector(r, s, d)),
        14 => format!("{}.norm()", vector(r, s, d)),
        15 => format!(
            "({}.cross({}))[{}]",
            vector(r, s, d),
            vector(r, s, d),
            r.random_range(0..4)
        ),
        16 => format!("{}[{}]", vector(r, s, d), r.random_range(0..4)),
        17 => format!(
            "{{ let b{depth} = {}; b{depth} * {} }}",
            expr(r, s, d),
            expr(r, s, d)
        ),
        18 => format!(
            "(({} + {} ) * ({} - {}))",
            vector(r, s, d),
            vector(r, s, d),
            expr(r, s, d),
            expr(r, s, d)
        ),
        19 => {
            // Deep but narrow.
            let k = if r.random_bool(0.05) {
                r.random_range(1..200)
            } else {
                r.random_range(1..20)
            };
            let e = expr(r, s, d.min(1));
            let op = pick(r, &["(", "-(", "sin(", "{"]);
            let close = if op == "{" { "}" } else { ")" };
            format!("{}{e}{}", op.repeat(k), close.repeat(k))
        }
        20 => format!("dt(dt({}))", expr(r, s, d)),
        _ => format!(
            "({} * {}).powi({})",
            expr(r, s, d),
            expr(r, s, d),
            r.random_range(2..70)
        ),
    }
}

fn vector(r: &mut TestRng, s: &Scope, depth: u32) -> String {
    let k = if r.random_bool(0.7) {
        3
    } else {
        r.random_range(0..5)
    };
    let es: Vec<String> = (0..k).map(|_| expr(r, s, depth.min(2))).collect();
    format!("[{}]", es.join(", "))
}
