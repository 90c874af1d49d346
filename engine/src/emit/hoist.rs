//! The values of the parameters alone, taken out of a program so that they
//! are computed once (a run's `prepared_values`) instead of at every
//! evaluation, with the same results to the bit.
//!
//! A local is *parameter-only* when everything it reads is a number, a
//! parameter or another parameter-only local. The hoisted values are the
//! parameter-only locals that something else reads: a let that is not
//! parameter-only, or an output. In the rest of the program (`main`) each
//! is read as a new symbol, `Sym::Param(params + k)` for the k-th value,
//! and the lets that only they needed are gone.
//!
//! Why the results are the same bits: the renderer inlines a local read
//! once into its reader, and in one place that regroups the arithmetic: a
//! product (or a sum with a common factor, `k * (..)`) read as the term of
//! a sum with a coefficient other than ±1 is written `k * a * b`, which is
//! `(k a) b`, where a local `x = a b` would give `k (a b)`. Such a
//! parameter-only local stays in `main` (its factors are hoisted instead);
//! every other inlined position is an operand of its own (a factor, a
//! function's argument, a term of coefficient ±1, an output) and reads a
//! value exactly as a variable would. `main` is rendered with the inline
//! decisions of the whole program ([`Renderer::inline_decisions`]), so the
//! lets it keeps read as before; the hoisted program computes each value by
//! the lets that computed it.
//!
//! [`Renderer::inline_decisions`]: super::Renderer::inline_decisions

use super::cse::common_magnitude;
use super::{Op, Operand, Program};
use crate::expr::Sym;

/// A program split into its parameter-only values and the rest.
#[derive(Debug, Clone, PartialEq)]
pub struct Hoisted {
    /// Computes the hoisted values: output k is value k.
    pub pre: Program,
    /// The program with value k read as `Sym::Param(params + k)`; the
    /// same outputs.
    pub main: Program,
    /// The number of real parameters: `Sym::Param(i)` with `i >= params` in
    /// [`Hoisted::main`] is value `i - params`.
    pub params: u32,
}

impl Hoisted {
    /// The hoisted value that `Sym::Param(i)` of [`Hoisted::main`] reads, if
    /// it is one.
    pub fn value(&self, s: Sym) -> Option<usize> {
        match s {
            Sym::Param(i) if i >= self.params => Some((i - self.params) as usize),
            _ => None,
        }
    }

    /// The number of hoisted values.
    pub fn len(&self) -> usize {
        self.pre.outputs.len()
    }

    /// Whether nothing is hoisted.
    pub fn is_empty(&self) -> bool {
        self.pre.outputs.is_empty()
    }

    /// [`Hoisted::main`] with the outputs `dropped` (indices) replaced by
    /// `0.0`: for outputs that only hoisted work reads, so the function
    /// that reads the values does not bind what it never uses.
    pub fn main_without(&self, dropped: &[usize]) -> Program {
        let mut outputs = self.main.outputs.clone();
        for &o in dropped {
            outputs[o] = Operand::Num(0.0);
        }
        recount(
            self.main.lets.clone(),
            outputs,
            self.main.locals,
            &self.main.symbols,
        )
    }
}

impl Program {
    /// Splits off the parameter-only values (see the module doc), with
    /// `params` the number of parameters and `inline` the renderer's
    /// decisions for this program ([`super::Renderer::inline_decisions`]).
    /// At most `capacity` values are hoisted; past that, none (a partial
    /// split could change which lets the renderer inlines).
    pub fn hoist_parameters(&self, params: u32, inline: &[bool], capacity: usize) -> Hoisted {
        let n = self.locals;
        let mut defined_by = vec![usize::MAX; n];
        for (i, l) in self.lets.iter().enumerate() {
            for &t in &l.targets {
                defined_by[t] = i;
            }
        }
        let reads_params_only = |o: &Operand, param_only: &[bool]| match o {
            Operand::Num(_) => true,
            Operand::Sym(Sym::Param(_)) => true,
            Operand::Sym(_) => false,
            Operand::Local(x) => param_only[*x],
        };
        let mut param_only = vec![false; n];
        for l in &self.lets {
            let mut all = true;
            l.op.for_each_operand(&mut |o| all &= reads_params_only(o, &param_only));
            for &t in &l.targets {
                param_only[t] = all;
            }
        }
        // Parameter-only locals that stay in `main` (see the module doc):
        // read once, inlined, as a term of coefficient other than ±1 of a
        // sum that is not itself parameter-only.
        let mut kept = vec![false; n];
        for l in &self.lets {
            if l.targets.iter().all(|&t| param_only[t]) {
                continue;
            }
            if let Op::Sum(c, terms) = &l.op {
                let common = common_magnitude(*c, terms);
                for (t, k) in terms {
                    if let Operand::Local(x) = t
                        && param_only[*x]
                        && inline[*x]
                        && k.abs() / common != 1.0
                        && renders_as_product(&self.lets[defined_by[*x]].op)
                    {
                        kept[*x] = true;
                    }
                }
            }
        }
        // The values: parameter-only, not kept, read by a let of `main`
        // (not parameter-only, or kept) or by an output.
        let mut value_of = vec![usize::MAX; n];
        let mut values = Vec::new();
        let mut take = |x: usize, value_of: &mut Vec<usize>| {
            if value_of[x] == usize::MAX {
                value_of[x] = values.len();
                values.push(x);
            }
        };
        for l in &self.lets {
            let in_main = l.targets.iter().any(|&t| !param_only[t] || kept[t]);
            if in_main {
                l.op.for_each_operand(&mut |o| {
                    if let Operand::Local(x) = o
                        && param_only[*x]
                        && !kept[*x]
                    {
                        take(*x, &mut value_of);
                    }
                });
            }
        }
        for o in &self.outputs {
            if let Operand::Local(x) = o
                && param_only[*x]
                && !kept[*x]
            {
                take(*x, &mut value_of);
            }
        }
        if values.len() > capacity {
            return Hoisted {
                pre: recount(Vec::new(), Vec::new(), n, &self.symbols),
                main: self.clone(),
                params,
            };
        }
        values.sort_unstable();
        for (k, &x) in values.iter().enumerate() {
            value_of[x] = k;
        }
        let pre_outputs: Vec<Operand> = values.iter().map(|&x| Operand::Local(x)).collect();
        let pre = self.restricted_to(pre_outputs);
        let rewrite = |o: &Operand| match *o {
            Operand::Local(x) if value_of[x] != usize::MAX => {
                Operand::Sym(Sym::Param(params + value_of[x] as u32))
            }
            o => o,
        };
        let mut lets = Vec::new();
        for l in &self.lets {
            if l.targets.iter().all(|&t| param_only[t] && !kept[t]) {
                continue;
            }
            let mut l = l.clone();
            l.op.map_operands(&rewrite);
            lets.push(l);
        }
        let outputs: Vec<Operand> = self.outputs.iter().map(rewrite).collect();
        let mut symbols = self.symbols.clone();
        symbols.extend((0..values.len()).map(|k| Sym::Param(params + k as u32)));
        // A parameter-only let that is not kept and not a value is read by
        // nothing left: `recount` drops what is dead.
        let main = recount(lets, outputs, n, &symbols);
        Hoisted { pre, main, params }
    }

    /// The lets that compute `outputs` (operands of this program), in
    /// order, and those outputs.
    fn restricted_to(&self, outputs: Vec<Operand>) -> Program {
        recount(self.lets.clone(), outputs, self.locals, &self.symbols)
    }
}

/// Whether the renderer writes `op` at product precedence (see the module
/// doc): a product, or a sum whose coefficients share a magnitude other
/// than 1 (`k * (..)`).
fn renders_as_product(op: &Op) -> bool {
    match op {
        Op::Product(_) => true,
        Op::Sum(c, terms) => common_magnitude(*c, terms) != 1.0,
        _ => false,
    }
}

/// A program of `lets` (in order) less those nothing reads, its `outputs`,
/// with the uses counted and the symbols read listed in the order of
/// `order`: [`Program::restrict`] to all of its outputs.
fn recount(lets: Vec<super::Let>, outputs: Vec<Operand>, locals: usize, order: &[Sym]) -> Program {
    let all: Vec<usize> = (0..outputs.len()).collect();
    Program {
        lets,
        locals,
        outputs,
        uses: Vec::new(),
        symbols: order.to_vec(),
    }
    .restrict(&all)
}
