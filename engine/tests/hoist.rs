//! `Program::hoist_parameters`: which values of the parameters alone are
//! taken out of a program (computed once by `prepared_values`) and which
//! stay, on small programs written out by hand. The bit-for-bit agreement of
//! the generated prepared and plain right-hand sides is `tests/prepared.rs`'s.

use lagrangian_engine::emit::{Let, Op, Operand, Program, Renderer};
use lagrangian_engine::expr::Sym;

const P0: Operand = Operand::Sym(Sym::Param(0));
const P1: Operand = Operand::Sym(Sym::Param(1));
const Q0: Operand = Operand::Sym(Sym::Coord(0));
const Q1: Operand = Operand::Sym(Sym::Coord(1));
const PARAMS: u32 = 2;

fn local(l: usize) -> Operand {
    Operand::Local(l)
}

/// A program of `ops` (local k defined by the k-th) and `outputs`, with its
/// uses and symbols counted.
fn program(ops: Vec<Op>, outputs: Vec<Operand>) -> Program {
    let locals = ops.len();
    let mut uses = vec![0; locals];
    let mut symbols: Vec<Sym> = Vec::new();
    let mut count = |o: &Operand| match o {
        Operand::Local(l) => uses[*l] += 1,
        Operand::Sym(s) => {
            if !symbols.contains(s) {
                symbols.push(*s);
            }
        }
        Operand::Num(_) => {}
    };
    let operands = |op: &Op| -> Vec<Operand> {
        match op {
            Op::Sum(_, t) => t.iter().map(|(o, _)| *o).collect(),
            Op::Product(f) => f.iter().map(|(o, _)| *o).collect(),
            Op::Pow(a, b) | Op::Atan2(a, b) => vec![*a, *b],
            Op::Func(_, a) | Op::SinCos(a) => vec![*a],
        }
    };
    for op in &ops {
        operands(op).iter().for_each(&mut count);
    }
    outputs.iter().for_each(&mut count);
    Program {
        lets: ops
            .into_iter()
            .enumerate()
            .map(|(k, op)| Let {
                targets: vec![k],
                op,
            })
            .collect(),
        locals,
        outputs,
        uses,
        symbols,
    }
}

fn env(s: Sym) -> f64 {
    match s {
        Sym::Param(0) => 0.1,
        Sym::Param(1) => 3.0,
        Sym::Coord(0) => 0.7,
        Sym::Coord(1) => -1.3,
        other => panic!("no value for {other:?}"),
    }
}

/// `main` evaluated with the values `pre` computes gives the program's
/// outputs to the bit.
fn agrees(p: &Program, h: &lagrangian_engine::emit::Hoisted) {
    let values = h.pre.eval(&env);
    let main = h.main.eval(&|s| match h.value(s) {
        Some(k) => values[k],
        None => env(s),
    });
    let plain = p.eval(&env);
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&main), bits(&plain));
}

fn hoist(p: &Program) -> lagrangian_engine::emit::Hoisted {
    p.hoist_parameters(PARAMS, &Renderer::inline_decisions(p), 64)
}

/// `p0 p1`, read twice: one value, and `main` reads it as a symbol.
#[test]
fn a_product_of_parameters_read_twice_is_one_value() {
    let p = program(
        vec![
            Op::Product(vec![(P0, 1), (P1, 1)]),
            Op::Sum(0.0, vec![(local(0), 3.0), (Q0, 1.0)]),
            Op::Sum(0.0, vec![(local(0), 2.0), (Q1, 1.0)]),
        ],
        vec![local(1), local(2)],
    );
    let h = hoist(&p);
    assert_eq!(h.len(), 1);
    assert_eq!(h.pre.outputs, vec![local(0)]);
    // Both sums read value 0; the product is gone from `main`.
    assert_eq!(h.main.lets.len(), 2);
    assert!(h.main.symbols.contains(&Sym::Param(PARAMS)));
    assert!(!h.main.symbols.contains(&Sym::Param(0)));
    agrees(&p, &h);
}

/// `3 p0 p1 + q0`: the product is read once, inlined as a term of
/// coefficient 3, which the renderer writes `3.0 * p0 * p1`, (3 p0) p1;
/// hoisted it would be 3 (p0 p1), another rounding. It stays.
#[test]
fn a_product_inlined_as_a_scaled_term_stays() {
    let p = program(
        vec![
            Op::Product(vec![(P0, 1), (P1, 1)]),
            Op::Sum(0.0, vec![(local(0), 3.0), (Q0, 1.0)]),
        ],
        vec![local(1)],
    );
    let h = hoist(&p);
    assert!(h.is_empty());
    assert_eq!(h.main, p);
    let renderer = Renderer {
        symbol: &|s| match s {
            Sym::Param(i) => format!("p{i}").parse().unwrap(),
            Sym::Coord(i) => format!("q{i}").parse().unwrap(),
            _ => unreachable!(),
        },
        prefix: "tmp",
    };
    let (_, outs) = renderer.render(&p);
    assert_eq!(outs[0].to_string(), "3.0 * p0 * p1 + q0");
}

/// The same product as a factor (`(p0 p1) q0`) or as a term of
/// coefficient 1 reads as a variable would: hoisted.
#[test]
fn a_product_read_as_a_factor_or_a_plain_term_is_hoisted() {
    for reader in [
        Op::Product(vec![(local(0), 1), (Q0, 1)]),
        Op::Sum(0.0, vec![(local(0), 1.0), (Q0, 1.0)]),
        Op::Sum(0.0, vec![(local(0), -1.0), (Q0, 2.0)]),
    ] {
        let p = program(
            vec![Op::Product(vec![(P0, 1), (P1, 1)]), reader],
            vec![local(1)],
        );
        let h = hoist(&p);
        assert_eq!(h.len(), 1, "{:?}", p.lets[1].op);
        agrees(&p, &h);
    }
}

/// A chain of parameter-only lets is computed whole by `pre`; only its
/// last value, which the coordinate-dependent let reads, is stored; a
/// parameter-only output is a value too, and so is a sine of a parameter.
#[test]
fn only_the_values_something_else_reads_are_stored() {
    let p = program(
        vec![
            Op::Sum(0.0, vec![(P0, 0.25), (P1, 1.0)]), // 0: p0/4 + p1
            Op::Product(vec![(local(0), 2), (P1, 1)]), // 1: (..)² p1
            Op::Func(lagrangian_engine::expr::Func::Sin, P1), // 2: sin p1
            Op::Product(vec![(local(1), 1), (Q0, 1), (local(2), 1)]), // 3
            Op::Sum(1.0, vec![(P0, 2.0)]),             // 4: 2 p0 + 1
        ],
        vec![local(3), local(4)],
    );
    let h = hoist(&p);
    assert_eq!(h.pre.outputs, vec![local(1), local(2), local(4)]);
    assert_eq!(h.main.lets.len(), 1);
    agrees(&p, &h);
    // Past the capacity nothing is hoisted.
    let none = p.hoist_parameters(PARAMS, &Renderer::inline_decisions(&p), 2);
    assert!(none.is_empty());
    assert_eq!(none.main, p);
}
