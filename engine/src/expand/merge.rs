//! Two programs as one: the `let`s of the first, then those of the second
//! that the first does not already compute. Each output is computed by
//! exactly the operations of the program it came from, so it has the same
//! value to the bit, and what both compute (a `sin_cos` of a coordinate,
//! a product of parameters) is computed once. `accelerations_and_forces`
//! is the solve's program merged with that of `generalized_forces`.

use rustc_hash::FxHashMap as HashMap;

use crate::emit::{Let, Op, Operand, Program};
use crate::expr::Func;

/// `a` then what `b` adds: the outputs of `a`, then those of `b`.
pub(super) fn merge(a: &Program, b: &Program) -> Program {
    let mut lets = a.lets.clone();
    let mut locals = a.locals;
    // What each operation of the merged program defines, by its text with
    // merged operands (f64's `Debug` is exact); the halves of a `sin_cos`
    // are also found as the `sin` and the `cos` they stand for.
    let mut defined: HashMap<String, Vec<usize>> = HashMap::default();
    let mut halves: HashMap<(Func, String), usize> = HashMap::default();
    let register = |l: &Let,
                    defined: &mut HashMap<String, Vec<usize>>,
                    halves: &mut HashMap<(Func, String), usize>| {
        defined.insert(format!("{:?}", l.op), l.targets.clone());
        match &l.op {
            Op::SinCos(x) => {
                halves.insert((Func::Sin, format!("{x:?}")), l.targets[0]);
                halves.insert((Func::Cos, format!("{x:?}")), l.targets[1]);
            }
            Op::Func(f @ (Func::Sin | Func::Cos), x) => {
                halves.insert((*f, format!("{x:?}")), l.targets[0]);
            }
            _ => {}
        }
    };
    for l in &lets {
        register(l, &mut defined, &mut halves);
    }
    let mut map = vec![usize::MAX; b.locals];
    for l in &b.lets {
        let op = remap(&l.op, &map);
        let found: Vec<Option<usize>> = match &op {
            Op::SinCos(x) => [Func::Sin, Func::Cos]
                .iter()
                .map(|&f| halves.get(&(f, format!("{x:?}"))).copied())
                .collect(),
            Op::Func(f @ (Func::Sin | Func::Cos), x) => {
                vec![halves.get(&(*f, format!("{x:?}"))).copied()]
            }
            _ => match defined.get(&format!("{op:?}")) {
                Some(targets) => targets.iter().map(|&t| Some(t)).collect(),
                None => vec![None; l.targets.len()],
            },
        };
        if found.iter().all(Option::is_some) {
            for (&t, f) in l.targets.iter().zip(&found) {
                map[t] = f.expect("found");
            }
            continue;
        }
        // New, or a `sin_cos` of which the first program has one half: the
        // missing half alone (glibc's `sin` and `cos` agree with `sincos`).
        let (op, targets): (Op, Vec<usize>) = match (&op, found.as_slice()) {
            (Op::SinCos(x), [Some(s), None]) => {
                map[l.targets[0]] = *s;
                (Op::Func(Func::Cos, *x), vec![l.targets[1]])
            }
            (Op::SinCos(x), [None, Some(c)]) => {
                map[l.targets[1]] = *c;
                (Op::Func(Func::Sin, *x), vec![l.targets[0]])
            }
            _ => (op, l.targets.clone()),
        };
        let new: Vec<usize> = targets
            .iter()
            .map(|&t| {
                map[t] = locals;
                locals += 1;
                map[t]
            })
            .collect();
        let l = Let { targets: new, op };
        register(&l, &mut defined, &mut halves);
        lets.push(l);
    }
    let mut outputs = a.outputs.clone();
    outputs.extend(b.outputs.iter().map(|o| operand(o, &map)));
    let mut uses = vec![0usize; locals];
    let mut count = |o: &Operand| {
        if let Operand::Local(l) = o {
            uses[*l] += 1;
        }
    };
    for l in &lets {
        operands(&l.op).for_each(&mut count);
    }
    outputs.iter().for_each(&mut count);
    let mut symbols = a.symbols.clone();
    for s in &b.symbols {
        if !symbols.contains(s) {
            symbols.push(*s);
        }
    }
    Program {
        lets,
        locals,
        outputs,
        uses,
        symbols,
    }
}

/// `o` with the locals of the second program renamed to the merged ones.
fn operand(o: &Operand, map: &[usize]) -> Operand {
    match *o {
        Operand::Local(l) => Operand::Local(map[l]),
        other => other,
    }
}

/// `op` with its operands renamed.
fn remap(op: &Op, map: &[usize]) -> Op {
    let o = |x: &Operand| operand(x, map);
    match op {
        Op::Sum(c, terms) => Op::Sum(*c, terms.iter().map(|(t, k)| (o(t), *k)).collect()),
        Op::Product(fs) => Op::Product(fs.iter().map(|(f, e)| (o(f), *e)).collect()),
        Op::Pow(a, b) => Op::Pow(o(a), o(b)),
        Op::Func(f, a) => Op::Func(*f, o(a)),
        Op::Atan2(y, x) => Op::Atan2(o(y), o(x)),
        Op::SinCos(a) => Op::SinCos(o(a)),
    }
}

/// The operands `op` reads.
fn operands(op: &Op) -> Box<dyn Iterator<Item = &Operand> + '_> {
    match op {
        Op::Sum(_, terms) => Box::new(terms.iter().map(|(t, _)| t)),
        Op::Product(fs) => Box::new(fs.iter().map(|(f, _)| f)),
        Op::Pow(a, b) | Op::Atan2(a, b) => Box::new([a, b].into_iter()),
        Op::Func(_, a) | Op::SinCos(a) => Box::new(std::iter::once(a)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::expr::{Graph, Sym};

    /// The merged program gives the outputs of both, to the bit, and
    /// computes a `sin_cos` shared by both once.
    #[test]
    fn merged_outputs_are_both_programs_outputs_bit_for_bit() {
        let mut g = Graph::new();
        let x = g.sym(Sym::Coord(0));
        let y = g.sym(Sym::Coord(1));
        let u = g.sym(Sym::Input(0));
        let (sx, cx) = (g.func(Func::Sin, x), g.func(Func::Cos, x));
        let cy = g.func(Func::Cos, y);
        let p1 = g.mul(sx, cx);
        let a1 = g.add(p1, cy);
        let a2 = g.mul(u, cx);
        let b1 = g.mul(u, sx);
        let b2 = g.add(b1, cy);
        let sy = g.func(Func::Sin, y);
        let b3 = g.mul(sy, cx);
        let a = Program::optimized(&g, &[a1, a2]);
        let b = Program::optimized(&g, &[b2, b3, cy]);
        let m = merge(&a, &b);
        let calls = |p: &Program| {
            p.lets
                .iter()
                .filter(|l| matches!(l.op, Op::SinCos(_) | Op::Func(..)))
                .count()
        };
        // sin_cos x (shared), cos y (shared), then sin y alone.
        assert_eq!(calls(&a), 2);
        assert_eq!(calls(&m), 3);
        for (xv, yv, uv) in [(0.3, -1.2, 2.5), (1e3, 7.0, -0.1), (-2.0, 0.5, 1e-9)] {
            let env = |s: Sym| match s {
                Sym::Coord(0) => xv,
                Sym::Coord(1) => yv,
                _ => uv,
            };
            let mut expected = a.eval(&env);
            expected.extend(b.eval(&env));
            let got = m.eval(&env);
            assert_eq!(
                got.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                expected.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
            );
        }
    }
}
