//! Common-subexpression elimination: one `let` per distinct node.
//!
//! The graph is hash-consed, so equal subexpressions are one node already: a
//! [`Program`] is the nodes reachable from the outputs in id order (children
//! first), each computed once into a local, and a `sin` and a `cos` of the
//! same argument fused into one `sin_cos`. [`Program::restrict`] cuts out the
//! part that computes some of the outputs, with the same operations.

use rustc_hash::FxHashMap as HashMap;

use crate::expr::{Func, Graph, Id, Node, Sym};

/// A value an operation reads.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Operand {
    /// A number.
    Num(f64),
    /// A symbol (time, parameter, coordinate, velocity or input).
    Sym(Sym),
    /// The result of an earlier `let`.
    Local(usize),
}

/// An operation of a `let`.
#[derive(Debug, Clone, PartialEq)]
pub enum Op {
    /// `constant + Σ k·x`.
    Sum(f64, Vec<(Operand, f64)>),
    /// `Π x^e`, integer exponents.
    Product(Vec<(Operand, i32)>),
    /// `a.powf(b)`.
    Pow(Operand, Operand),
    /// `f(a)`.
    Func(Func, Operand),
    /// `y.atan2(x)`.
    Atan2(Operand, Operand),
    /// `(sin a, cos a)`, defining two locals.
    SinCos(Operand),
}

/// One `let`: its operation and the locals it defines (two for `SinCos`).
#[derive(Debug, Clone, PartialEq)]
pub struct Let {
    /// Locals defined.
    pub targets: Vec<usize>,
    /// The operation.
    pub op: Op,
}

/// A straight-line program computing some outputs.
#[derive(Debug, Clone, PartialEq)]
pub struct Program {
    /// The `let`s, in order.
    pub lets: Vec<Let>,
    /// Number of locals.
    pub locals: usize,
    /// Output values.
    pub outputs: Vec<Operand>,
    /// How often each local is read (by lets and outputs).
    pub uses: Vec<usize>,
    /// Symbols read.
    pub symbols: Vec<Sym>,
}

impl Program {
    /// Builds the program for `roots`, one `let` per distinct reachable node.
    pub fn new(g: &Graph, roots: &[Id]) -> Program {
        let reachable = g.reachable(roots);
        let mut local_of: HashMap<Id, usize> = HashMap::default();
        let mut sin_cos: HashMap<Id, (Option<Id>, Option<Id>)> = HashMap::default();
        for &id in &reachable {
            if let Node::Func(f @ (Func::Sin | Func::Cos), a) = *g.node(id) {
                let e = sin_cos.entry(a).or_default();
                if f == Func::Sin {
                    e.0 = Some(id);
                } else {
                    e.1 = Some(id);
                }
            }
        }
        let mut symbols = Vec::new();
        let mut lets = Vec::new();
        let mut locals = 0usize;
        for &id in &reachable {
            match g.node(id) {
                Node::Const(_) => continue,
                Node::Sym(s) => {
                    symbols.push(*s);
                    continue;
                }
                _ => {}
            }
            if local_of.contains_key(&id) {
                continue; // the second half of a sin_cos pair
            }
            let operand = |x: Id| operand(g, &local_of, x);
            let op = match g.node(id) {
                Node::Const(_) | Node::Sym(_) => unreachable!("leaves handled above"),
                Node::Add(c, terms) => Op::Sum(
                    c.get(),
                    terms.iter().map(|&(t, k)| (operand(t), k.get())).collect(),
                ),
                Node::Mul(factors) => {
                    Op::Product(factors.iter().map(|&(f, e)| (operand(f), e)).collect())
                }
                Node::Pow(a, b) => Op::Pow(operand(*a), operand(*b)),
                Node::Atan2(y, x) => Op::Atan2(operand(*y), operand(*x)),
                Node::Func(f, a) => {
                    if let (Func::Sin | Func::Cos, Some((Some(s), Some(c)))) =
                        (f, sin_cos.get(a).copied())
                    {
                        let op = Op::SinCos(operand(*a));
                        local_of.insert(s, locals);
                        local_of.insert(c, locals + 1);
                        lets.push(Let {
                            targets: vec![locals, locals + 1],
                            op,
                        });
                        locals += 2;
                        continue;
                    }
                    Op::Func(*f, operand(*a))
                }
            };
            local_of.insert(id, locals);
            lets.push(Let {
                targets: vec![locals],
                op,
            });
            locals += 1;
        }
        let outputs: Vec<Operand> = roots.iter().map(|&r| operand(g, &local_of, r)).collect();
        let mut uses = vec![0usize; locals];
        let mut count = |o: &Operand| {
            if let Operand::Local(l) = o {
                uses[*l] += 1;
            }
        };
        for l in &lets {
            l.op.for_each_operand(&mut count);
        }
        outputs.iter().for_each(&mut count);
        Program {
            lets,
            locals,
            outputs,
            uses,
            symbols,
        }
    }

    /// [`Program::new`], then partial sums shared between sums
    /// ([`Program::share_pairs`]): what the macro emits. Values can
    /// differ from the graph's in rounding, since additions are regrouped.
    pub fn optimized(g: &Graph, roots: &[Id]) -> Program {
        let mut p = Program::new(g, roots);
        p.share_pairs();
        p
    }

    /// The part of the program that computes the outputs `keep` (indices
    /// into [`Program::outputs`], in the order given): the same `let`s in the
    /// same order, less those no kept output needs. A `sin_cos` of which one
    /// half is needed becomes that `sin` or `cos`. Each kept output is
    /// computed by exactly the operations that compute it here, so its value
    /// is the same to the bit (given a libm whose `sin` and `cos` agree with
    /// its `sincos`, as glibc's do).
    pub fn restrict(&self, keep: &[usize]) -> Program {
        let outputs: Vec<Operand> = keep.iter().map(|&k| self.outputs[k]).collect();
        let mut needed = vec![false; self.locals];
        let mark = |o: &Operand, needed: &mut Vec<bool>| {
            if let Operand::Local(l) = o {
                needed[*l] = true;
            }
        };
        outputs.iter().for_each(|o| mark(o, &mut needed));
        // Lets come after what they read, so one backward sweep suffices.
        for l in self.lets.iter().rev() {
            if l.targets.iter().any(|&t| needed[t]) {
                l.op.for_each_operand(&mut |o| mark(o, &mut needed));
            }
        }
        let mut lets = Vec::new();
        for l in &self.lets {
            let used: Vec<usize> = l.targets.iter().copied().filter(|&t| needed[t]).collect();
            match (&l.op, used.as_slice()) {
                (_, []) => {}
                (Op::SinCos(a), [one]) => {
                    let f = if *one == l.targets[0] {
                        Func::Sin
                    } else {
                        Func::Cos
                    };
                    lets.push(Let {
                        targets: vec![*one],
                        op: Op::Func(f, *a),
                    });
                }
                _ => lets.push(l.clone()),
            }
        }
        let mut uses = vec![0usize; self.locals];
        let mut read = vec![false; self.symbols.len()];
        // A lookup, not a scan per operand: a system of N coordinates reads
        // 2N symbols from O(N) operands.
        let mut position: HashMap<Sym, usize> = HashMap::default();
        for (i, s) in self.symbols.iter().enumerate() {
            position.entry(*s).or_insert(i);
        }
        let mut count = |o: &Operand| match o {
            Operand::Local(l) => uses[*l] += 1,
            Operand::Sym(s) => {
                if let Some(&i) = position.get(s) {
                    read[i] = true;
                }
            }
            Operand::Num(_) => {}
        };
        for l in &lets {
            l.op.for_each_operand(&mut count);
        }
        outputs.iter().for_each(&mut count);
        let symbols = self
            .symbols
            .iter()
            .zip(&read)
            .filter(|(_, r)| **r)
            .map(|(s, _)| *s)
            .collect();
        Program {
            lets,
            locals: self.locals,
            outputs,
            uses,
            symbols,
        }
    }

    /// Evaluates the program.
    pub fn eval(&self, env: &dyn Fn(Sym) -> f64) -> Vec<f64> {
        let mut v = vec![0.0; self.locals];
        let get = |v: &[f64], o: &Operand| match *o {
            Operand::Num(x) => x,
            Operand::Sym(s) => env(s),
            Operand::Local(l) => v[l],
        };
        for l in &self.lets {
            let x = match &l.op {
                Op::Sum(c, terms) => terms.iter().fold(*c, |a, (t, k)| a + k * get(&v, t)),
                Op::Product(fs) => fs.iter().fold(1.0, |a, (f, e)| a * get(&v, f).powi(*e)),
                Op::Pow(a, b) => get(&v, a).powf(get(&v, b)),
                Op::Func(f, a) => f.apply(get(&v, a)),
                Op::Atan2(y, x) => get(&v, y).atan2(get(&v, x)),
                Op::SinCos(a) => {
                    let (s, c) = get(&v, a).sin_cos();
                    v[l.targets[0]] = s;
                    v[l.targets[1]] = c;
                    continue;
                }
            };
            v[l.targets[0]] = x;
        }
        self.outputs.iter().map(|o| get(&v, o)).collect()
    }

    /// Floating-point operations the program performs, counting each `+`,
    /// `-`, `*`, `/` and each elementary function call as one (a `sin_cos`
    /// as one call, `x^e` as |e| − 1 multiplications).
    pub fn op_count(&self) -> usize {
        self.lets
            .iter()
            .map(|l| match &l.op {
                Op::Sum(c, terms) => {
                    let adds = terms.len() - 1 + usize::from(*c != 0.0);
                    let common = common_magnitude(*c, terms);
                    let muls = if common != 1.0 {
                        1
                    } else {
                        terms.iter().filter(|(_, k)| k.abs() != 1.0).count()
                    };
                    adds + muls
                }
                Op::Product(fs) => {
                    let total: usize = fs.iter().map(|(_, e)| e.unsigned_abs() as usize).sum();
                    total.saturating_sub(1) + usize::from(fs.iter().all(|(_, e)| *e < 0))
                }
                Op::Pow(..) | Op::Func(..) | Op::Atan2(..) | Op::SinCos(_) => 1,
            })
            .sum()
    }
}

/// The operand that reads node `id`: a number, a symbol or a local.
fn operand(g: &Graph, local_of: &HashMap<Id, usize>, id: Id) -> Operand {
    match g.node(id) {
        Node::Const(c) => Operand::Num(c.get()),
        Node::Sym(s) => Operand::Sym(*s),
        _ => Operand::Local(local_of[&id]),
    }
}

impl Op {
    /// Calls `f` on each operand the operation reads, in order.
    pub(super) fn for_each_operand(&self, f: &mut impl FnMut(&Operand)) {
        match self {
            Op::Sum(_, terms) => terms.iter().for_each(|(t, _)| f(t)),
            Op::Product(fs) => fs.iter().for_each(|(t, _)| f(t)),
            Op::Pow(a, b) | Op::Atan2(a, b) => {
                f(a);
                f(b);
            }
            Op::Func(_, a) | Op::SinCos(a) => f(a),
        }
    }

    /// Replaces each operand `o` the operation reads by `f(o)`.
    pub(super) fn map_operands(&mut self, f: &impl Fn(&Operand) -> Operand) {
        match self {
            Op::Sum(_, terms) => terms.iter_mut().for_each(|(t, _)| *t = f(t)),
            Op::Product(fs) => fs.iter_mut().for_each(|(t, _)| *t = f(t)),
            Op::Pow(a, b) | Op::Atan2(a, b) => {
                *a = f(a);
                *b = f(b);
            }
            Op::Func(_, a) | Op::SinCos(a) => *a = f(a),
        }
    }
}

/// The magnitude shared by every coefficient of a sum without constant, to
/// be factored out when rendering; 1 when there is none.
pub(super) fn common_magnitude(c: f64, terms: &[(Operand, f64)]) -> f64 {
    let m = terms.first().map_or(1.0, |(_, k)| k.abs());
    if c == 0.0 && terms.len() >= 2 && terms.iter().all(|(_, k)| k.abs() == m) {
        m
    } else {
        1.0
    }
}
