//! Crashes found while fuzzing the entry point, each kept as the input that
//! crashed it. All run in a 2 MiB thread, the stack the fuzzer uses.

use lagrangian_engine::expand_checked;
use proc_macro2::TokenStream;

/// Expands in a 2 MiB thread: the error messages, or `None` for code that
/// parses as a Rust file.
fn expand(attr: String) -> Option<Vec<String>> {
    std::thread::Builder::new()
        .stack_size(2 << 20)
        .spawn(move || {
            let attr: TokenStream = attr.parse().expect("attribute tokens");
            let item = "pub struct S { pub m: f64, pub k: f64 }".parse().unwrap();
            match expand_checked(attr, item) {
                Ok(tokens) => {
                    syn::parse2::<syn::File>(tokens).expect("generated code is a Rust file");
                    None
                }
                Err(f) => Some(f.error.into_iter().map(|e| e.to_string()).collect()),
            }
        })
        .unwrap()
        .join()
        .expect("no panic")
}

fn with_potential(v: &str) -> String {
    format!("coordinates(x), kinetic = 0.5 * m * dt(x).powi(2), potential = {v}")
}

/// Stack overflow in syn's parser (it recurses per group): 250 nested
/// parentheses overflowed a 2 MiB debug thread. Fixed by a non-recursive
/// nesting check on the tokens before syn sees them (`parse::check_depth`).
#[test]
fn parens_250_deep() {
    let e = format!("{}x{}", "(".repeat(250), ")".repeat(250));
    let errors = expand(with_potential(&e)).expect("an error");
    assert!(errors[0].contains("nested more than"), "{errors:#?}");
}

/// The same for blocks (syn survived 113 in a 2 MiB debug thread).
#[test]
fn blocks_120_deep() {
    let e = format!("{}x{}", "{".repeat(120), "}".repeat(120));
    let errors = expand(with_potential(&e)).expect("an error");
    assert!(errors[0].contains("nested more than"), "{errors:#?}");
}

/// Stack overflow in lowering: a method chain has no groups, so syn parses
/// it without recursion, but lowering recursed once per call. Fixed by the
/// depth limit in `Lowerer::value`.
#[test]
fn method_chain_4000_long() {
    let e = format!("x{}", ".sin()".repeat(4000));
    let errors = expand(with_potential(&e)).expect("an error");
    assert!(errors[0].contains("nested more than"), "{errors:#?}");
}

/// Stack overflow in lowering a long sum (one recursion per `+`): fixed by
/// lowering a chain's left spine in a loop, so a long sum is fine.
#[test]
fn sum_of_5000_terms() {
    let e = format!("x{}", " + x * x".repeat(5000));
    assert_eq!(expand(with_potential(&e)), None);
}

/// Stack overflow in prettyplease (formatting `GENERATED_RUST`), which
/// recurses once per operator of a `+` or `*` chain: the forcing of a
/// 3-coordinate system whose energies multiply 150 sines was one product of
/// thousands of factors (8 MiB main thread, release); here a 6000-term sum
/// in a 2 MiB thread. Fixed in `emit`: chains longer than 16 are rendered as
/// parenthesized chunks, and inlining stops 32 deep.
#[test]
fn long_sum_in_generated_code() {
    let mut v = String::from("k * x");
    for i in 1..6000 {
        v.push_str(&format!(" + (x + {i}.0).sin()"));
    }
    assert_eq!(expand(with_potential(&v)), None);
}

/// 207 s in release (now well under a second): the energies of a
/// 3-coordinate system multiply 150 squared cosines whose sines appear too, so
/// every term of every derivative had a hundred `cos²u` factors with a
/// `sin u` node, and `Graph::pythagoras` rebuilt the term's factor map and its
/// `sin²u` sibling for each of them, in every sum, rescanning the whole sum
/// after each replacement. Fixed by hashing each product's factors once (a
/// pair's two terms share a hash that ignores which of `cos²u`, `sin²u` they
/// hold) and probing only terms that can pair. Asserts the outcome, not the
/// time: generated code or the node-budget error.
#[test]
fn product_of_150_squared_cosines() {
    let n = 150;
    let u = |i: usize| format!("(x + {}.0 * y + {i}.5)", i + 1);
    let cosines: Vec<String> = (0..n).map(|i| format!("{}.cos().powi(2)", u(i))).collect();
    let sines: Vec<String> = (0..n).map(|i| format!("{}.sin()", u(i))).collect();
    let attr = format!(
        "coordinates(x, y, z), kinetic = 0.5 * m * (dt(x).powi(2) + dt(y).powi(2) + dt(z).powi(2)), \
         potential = k * {} + {}",
        cosines.join(" * "),
        sines.join(" + ")
    );
    match expand(attr) {
        None => {}
        Some(errors) => assert!(
            errors
                .iter()
                .any(|e| e.contains("exceeded the node budget")),
            "{errors:#?}"
        ),
    }
}
