//! The brick-rod declaration through the engine, without rustc.

use lagrangian_engine::Derived;
use lagrangian_engine::print::Style;
use lagrangian_engine_fixtures::brick_rod as declaration;

fn brick_rod() -> Derived {
    let (attr, item) = declaration::brick_rod();
    match Derived::new(attr, item) {
        Ok(d) => d,
        Err(f) => panic!("{}", f.error),
    }
}

#[test]
fn generated_tokens_parse_as_a_rust_file() {
    let tokens = brick_rod().generate();
    let file: syn::File = syn::parse2(tokens).expect("generated code parses");
    assert!(prettyplease::unparse(&file).contains("pub fn forcing"));
}

#[test]
fn expansion_is_deterministic() {
    // Fresh graphs and fresh hash maps (each with its own random seed) must
    // give the same bytes.
    let a = brick_rod().generate().to_string();
    for _ in 0..3 {
        assert_eq!(brick_rod().generate().to_string(), a);
    }
}

#[test]
fn structural_zeros_and_no_trivial_products() {
    let d = brick_rod();
    let g = &d.graph;
    let m = &d.equations.mass;
    assert_eq!(
        g.as_const(m[(1, 2)]),
        Some(0.0),
        "M[1][2] is a literal zero"
    );
    assert_eq!(m[(1, 2)], m[(2, 1)]);
    let src = d.generate().to_string();
    for bad in ["0.0 *", "* 0.0", "1.0 *", "* 1.0"] {
        assert!(!src.contains(bad), "`{bad}` survives into the output");
    }
    // Each angle's sine and cosine come from one sin_cos in the combined
    // function; no separate sin/cos calls of theta1 or theta2 remain there.
    let both = d
        .programs()
        .into_iter()
        .find(|(n, _)| *n == "mass_matrix_and_forcing")
        .unwrap()
        .1;
    let sin_cos = both
        .lets
        .iter()
        .filter(|l| matches!(l.op, lagrangian_engine::emit::Op::SinCos(_)))
        .count();
    let single = both
        .lets
        .iter()
        .filter(|l| {
            matches!(
                l.op,
                lagrangian_engine::emit::Op::Func(
                    lagrangian_engine::expr::Func::Sin | lagrangian_engine::expr::Func::Cos,
                    _
                )
            )
        })
        .count();
    assert_eq!((sin_cos, single), (2, 0));
}

#[test]
fn the_derivation_reads_like_the_hand_written_equations() {
    let text = brick_rod().equations_text(Style::Text);
    for line in [
        "M[0][0] = mb + 2*mr",
        "M[0][1] = 1/2*l*mr*cos(theta1)",
        "M[1][1] = mr*(1/4*r^2 + 1/3*l^2)",
        "M[1][2] = 0",
        "Q[1] = 1/2*l*f1",
        "f[1] = 1/2*l*(f1 - mr*g*sin(theta1))",
    ] {
        assert!(
            text.lines().any(|l| l == line),
            "missing `{line}` in\n{text}"
        );
    }
}
