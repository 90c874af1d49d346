//! Straight-line programs: common-subexpression elimination and Rust emission.
//!
//! A [`Program`] holds one `let` for every distinct non-leaf node reachable
//! from its outputs, in id order (children first), so every subexpression is
//! computed once; a `sin` and a `cos` of the same argument become one
//! `sin_cos`. The program can be interpreted (for tests) or rendered as Rust
//! tokens; rendering inlines locals used exactly once, which changes the text
//! but not the operations.

use rustc_hash::FxHashMap as HashMap;

use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::{format_ident, quote};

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

    /// Shares partial sums and products: while some pair of terms `a ± b`
    /// (coefficients of equal magnitude) occurs in two or more sums, or some
    /// pair of factors `aⁱ·bʲ` (positive powers) in two or more products,
    /// the most frequent pair becomes a local of its own and each holder
    /// reads it instead (Paar's greedy algorithm for common subexpressions of
    /// linear forms). Prefix and suffix sums, such as the velocities of the
    /// links of a chain, become running sums: O(N) additions, not O(N²).
    /// The rewrite is exact up to the order of the additions and
    /// multiplications.
    pub fn share_pairs(&mut self) {
        let mut lets: Vec<Let> = std::mem::take(&mut self.lets);
        let original = lets.len();
        let mut pairs = PairIndex::default();
        for (i, l) in lets.iter().enumerate() {
            pairs.count(i, l);
        }
        pairs.fill_heap();
        let mut changed = false;
        while let Some(key) = pairs.most_frequent() {
            changed = true;
            let (x, y, tag) = key;
            let holders: Vec<usize> = pairs.holders(&key);
            // A sum or product that is exactly the pair is the shared local
            // already.
            let existing = holders
                .iter()
                .copied()
                .find(|&i| whole_pair(&lets[i].op) == Some(key));
            let local = match existing {
                Some(i) => lets[i].targets[0],
                None => {
                    self.locals += 1;
                    self.locals - 1
                }
            };
            for i in holders {
                if Some(i) == existing || !holds(&lets[i].op, key) {
                    continue;
                }
                let n = arity(&lets[i].op);
                // Only the pairs with x or y change, unless the operation
                // goes from all its pairs counted to being one pair.
                let incremental = counts_all_pairs(n) && counts_all_pairs(n - 1);
                if incremental {
                    let at = match &lets[i].op {
                        Op::Sum(_, t) => [find(t, x), find(t, y)],
                        Op::Product(f) => [find(f, x), find(f, y)],
                        _ => unreachable!("only sums and products hold pairs"),
                    };
                    let at = [at[0].expect("held"), at[1].expect("held")];
                    pairs.remove_involving(&lets[i].op, at);
                } else {
                    pairs.remove(&lets[i]);
                }
                match &mut lets[i].op {
                    Op::Sum(_, terms) => {
                        let ix = find(terms, x).expect("held");
                        let kx = terms[ix].1;
                        terms[ix] = (Operand::Local(local), kx);
                        let iy = find(terms, y).expect("held");
                        terms.remove(iy);
                    }
                    Op::Product(factors) => {
                        let ix = find(factors, x).expect("held");
                        factors[ix] = (Operand::Local(local), 1);
                        let iy = find(factors, y).expect("held");
                        factors.remove(iy);
                    }
                    _ => unreachable!("only sums and products hold pairs"),
                }
                if incremental {
                    let at = match &lets[i].op {
                        Op::Sum(_, t) => find(t, OperandKey::Local(local)),
                        Op::Product(f) => find(f, OperandKey::Local(local)),
                        _ => unreachable!("only sums and products hold pairs"),
                    };
                    pairs.add_involving(i, &lets[i].op, at.expect("just written"));
                } else {
                    pairs.add(i, &lets[i]);
                }
            }
            if existing.is_none() {
                let op = match tag {
                    Tag::Plus => Op::Sum(0.0, vec![(x.operand(), 1.0), (y.operand(), 1.0)]),
                    Tag::Minus => Op::Sum(0.0, vec![(x.operand(), 1.0), (y.operand(), -1.0)]),
                    Tag::Powers(ex, ey) => Op::Product(vec![(x.operand(), ex), (y.operand(), ey)]),
                };
                let l = Let {
                    targets: vec![local],
                    op,
                };
                pairs.add(lets.len(), &l);
                lets.push(l);
            }
        }
        let new_lets = lets.split_off(original);
        if !changed {
            self.lets = lets;
            return;
        }
        // Every local defined before it is read: the program's order, each
        // new partial sum placed just before its first reader.
        lets.extend(new_lets);
        let mut defined_by = vec![usize::MAX; self.locals];
        for (i, l) in lets.iter().enumerate() {
            for &t in &l.targets {
                defined_by[t] = i;
            }
        }
        let original = lets.len();
        let mut placed = vec![false; lets.len()];
        let mut order: Vec<usize> = Vec::with_capacity(lets.len());
        for root in 0..original {
            let mut stack = vec![(root, false)];
            while let Some((i, ready)) = stack.pop() {
                if placed[i] {
                    continue;
                }
                if ready {
                    placed[i] = true;
                    order.push(i);
                    continue;
                }
                stack.push((i, true));
                lets[i].op.for_each_operand(&mut |o| {
                    if let Operand::Local(x) = o
                        && !placed[defined_by[*x]]
                    {
                        stack.push((defined_by[*x], false));
                    }
                });
            }
        }
        let mut slots: Vec<Option<Let>> = lets.into_iter().map(Some).collect();
        self.lets = order
            .into_iter()
            .map(|i| slots[i].take().expect("each let placed once"))
            .collect();
        let mut uses = vec![0usize; self.locals];
        let mut count = |o: &Operand| {
            if let Operand::Local(l) = o {
                uses[*l] += 1;
            }
        };
        for l in &self.lets {
            l.op.for_each_operand(&mut count);
        }
        self.outputs.iter().for_each(&mut count);
        self.uses = uses;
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
        let mut count = |o: &Operand| match o {
            Operand::Local(l) => uses[*l] += 1,
            Operand::Sym(s) => {
                if let Some(i) = self.symbols.iter().position(|x| x == s) {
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

/// How the two operands of a pair combine.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
enum Tag {
    /// `x + y` (terms with equal coefficients).
    Plus,
    /// `x − y` (opposite coefficients).
    Minus,
    /// `xⁱ·yʲ`.
    Powers(i32, i32),
}

/// A pair of operands, keys ordered.
type PairKey = (OperandKey, OperandKey, Tag);

/// Longest sum or product whose pairs are counted (quadratic in its length).
const MAX_PAIRED_TERMS: usize = 64;

/// Position of the operand `x` in a sum's terms or a product's factors.
fn find<T>(items: &[(Operand, T)], x: OperandKey) -> Option<usize> {
    items.iter().position(|(o, _)| OperandKey::of(o) == x)
}

/// The pair of two sum terms, if their coefficients have equal magnitude.
fn sum_pair(a: &(Operand, f64), b: &(Operand, f64)) -> Option<PairKey> {
    if a.1.abs() != b.1.abs() {
        return None;
    }
    let (x, y) = ordered(&a.0, &b.0);
    Some((x, y, if a.1 == b.1 { Tag::Plus } else { Tag::Minus }))
}

/// The pair of two product factors, if both powers are positive.
fn product_pair(a: &(Operand, i32), b: &(Operand, i32)) -> Option<PairKey> {
    if a.1 <= 0 || b.1 <= 0 {
        return None;
    }
    let (a, b) = if OperandKey::of(&a.0) <= OperandKey::of(&b.0) {
        (a, b)
    } else {
        (b, a)
    };
    Some((
        OperandKey::of(&a.0),
        OperandKey::of(&b.0),
        Tag::Powers(a.1, b.1),
    ))
}

/// The pair an operation is, exactly: `x ± y` with `x`'s coefficient 1, or
/// `xⁱ·yʲ`.
fn whole_pair(op: &Op) -> Option<PairKey> {
    match op {
        Op::Sum(c, t) if *c == 0.0 && t.len() == 2 => {
            let k = sum_pair(&t[0], &t[1])?;
            let kx = t[find(t, k.0)?].1;
            (kx == 1.0).then_some(k)
        }
        Op::Product(f) if f.len() == 2 => product_pair(&f[0], &f[1]),
        _ => None,
    }
}

/// True if the operation holds the pair `key` among its operands.
fn holds(op: &Op, key: PairKey) -> bool {
    match op {
        Op::Sum(_, t) => match (find(t, key.0), find(t, key.1)) {
            (Some(a), Some(b)) => sum_pair(&t[a], &t[b]) == Some(key),
            _ => false,
        },
        Op::Product(f) => match (find(f, key.0), find(f, key.1)) {
            (Some(a), Some(b)) => product_pair(&f[a], &f[b]) == Some(key),
            _ => false,
        },
        _ => false,
    }
}

/// The pairs of operands of a program's sums and products, counted, with the
/// operations holding each, and a heap to find the most frequent. Pairs are
/// numbered as first seen (deterministic); heap entries pack a count and a
/// number into one `u64`; entries whose count went down are corrected when
/// they come up.
#[derive(Default)]
struct PairIndex {
    ids: HashMap<PairKey, u32>,
    keys: Vec<PairKey>,
    counts: Vec<u32>,
    holders: Vec<Vec<u32>>,
    heap: std::collections::BinaryHeap<u64>,
}

/// The pair of operands `a` and `b` of an operation, if they can be shared.
fn pair_at(op: &Op, a: usize, b: usize) -> Option<PairKey> {
    match op {
        Op::Sum(_, t) => sum_pair(&t[a], &t[b]),
        Op::Product(f) => product_pair(&f[a], &f[b]),
        _ => None,
    }
}

/// How many operands a sum or product has (0 for other operations).
fn arity(op: &Op) -> usize {
    match op {
        Op::Sum(_, t) => t.len(),
        Op::Product(f) => f.len(),
        _ => 0,
    }
}

/// True if the pairs of an operation with `n` operands are all counted
/// (rather than the operation being one pair, or too long to count).
fn counts_all_pairs(n: usize) -> bool {
    (3..=MAX_PAIRED_TERMS).contains(&n)
}

impl PairIndex {
    /// Calls `f` on each pair of the sum or product `l` that can be shared:
    /// those of three or more operands, and two-operand ones that are a pair
    /// themselves.
    fn each_pair(op: &Op, mut f: impl FnMut(PairKey)) {
        if let Some(k) = whole_pair(op) {
            f(k);
            return;
        }
        let n = arity(op);
        if !counts_all_pairs(n) {
            return;
        }
        for a in 0..n {
            for b in a + 1..n {
                if let Some(k) = pair_at(op, a, b) {
                    f(k);
                }
            }
        }
    }

    fn id(&mut self, k: PairKey) -> u32 {
        if let Some(&id) = self.ids.get(&k) {
            return id;
        }
        let id = self.keys.len() as u32;
        self.ids.insert(k, id);
        self.keys.push(k);
        self.counts.push(0);
        self.holders.push(Vec::new());
        id
    }

    fn entry(&self, id: u32) -> u64 {
        (u64::from(self.counts[id as usize]) << 32) | u64::from(u32::MAX - id)
    }

    fn increment(&mut self, i: usize, k: PairKey, queue: bool) {
        let id = self.id(k);
        self.counts[id as usize] += 1;
        self.holders[id as usize].push(i as u32);
        if queue && self.counts[id as usize] >= 2 {
            self.heap.push(self.entry(id));
        }
    }

    /// The heap keeps the older, larger count; `most_frequent` corrects it
    /// when it comes up. A pair just taken is no longer counted.
    fn decrement(&mut self, k: PairKey) {
        if let Some(&id) = self.ids.get(&k) {
            let n = &mut self.counts[id as usize];
            *n = n.saturating_sub(1);
        }
    }

    /// Counts the pairs of `l`, without queueing them (see `fill_heap`).
    fn count(&mut self, i: usize, l: &Let) {
        Self::each_pair(&l.op, |k| self.increment(i, k, false));
    }

    /// Queues every pair counted twice or more.
    fn fill_heap(&mut self) {
        let entries: Vec<u64> = (0..self.keys.len() as u32)
            .filter(|&id| self.counts[id as usize] >= 2)
            .map(|id| self.entry(id))
            .collect();
        self.heap = entries.into();
    }

    fn add(&mut self, i: usize, l: &Let) {
        Self::each_pair(&l.op, |k| self.increment(i, k, true));
    }

    fn remove(&mut self, l: &Let) {
        Self::each_pair(&l.op, |k| self.decrement(k));
    }

    /// Uncounts the pairs of `op` (all of whose pairs are counted) that
    /// involve the operands at `at`.
    fn remove_involving(&mut self, op: &Op, at: [usize; 2]) {
        for b in 0..arity(op) {
            for a in at {
                if b != at[0] && b != at[1] || (a == at[0] && b == at[1]) {
                    let (x, y) = if a < b { (a, b) } else { (b, a) };
                    if let Some(k) = pair_at(op, x, y) {
                        self.decrement(k);
                    }
                }
            }
        }
    }

    /// Counts the pairs of `op` (all of whose pairs are counted) that involve
    /// the operand at `at`.
    fn add_involving(&mut self, i: usize, op: &Op, at: usize) {
        for b in 0..arity(op) {
            if b != at
                && let Some(k) = pair_at(op, at.min(b), at.max(b))
            {
                self.increment(i, k, true);
            }
        }
    }

    /// The pair held by the most operations (at least two of them); ties go
    /// to the pair seen first, so the result is deterministic.
    fn most_frequent(&mut self) -> Option<PairKey> {
        while let Some(e) = self.heap.pop() {
            let id = u32::MAX - (e as u32);
            let queued = (e >> 32) as u32;
            let now = self.counts[id as usize];
            if now < queued {
                // Counted down since it was queued: queued again as it is.
                if now >= 2 {
                    self.heap.push(self.entry(id));
                }
                continue;
            }
            if now == queued && now >= 2 {
                // Taken: its holders are rewritten, so it counts no more.
                self.counts[id as usize] = 0;
                return Some(self.keys[id as usize]);
            }
        }
        None
    }

    /// The operations that held `k` at some point, each once, in order.
    fn holders(&mut self, k: &PairKey) -> Vec<usize> {
        let Some(&id) = self.ids.get(k) else {
            return Vec::new();
        };
        let mut h: Vec<usize> = std::mem::take(&mut self.holders[id as usize])
            .into_iter()
            .map(|i| i as usize)
            .collect();
        h.sort_unstable();
        h.dedup();
        h
    }
}

/// An operand as a hashable, totally ordered key.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
enum OperandKey {
    Num(u64),
    Sym(Sym),
    Local(usize),
}

impl OperandKey {
    fn of(o: &Operand) -> OperandKey {
        match *o {
            Operand::Num(x) => OperandKey::Num(x.to_bits()),
            Operand::Sym(s) => OperandKey::Sym(s),
            Operand::Local(l) => OperandKey::Local(l),
        }
    }

    fn operand(self) -> Operand {
        match self {
            OperandKey::Num(b) => Operand::Num(f64::from_bits(b)),
            OperandKey::Sym(s) => Operand::Sym(s),
            OperandKey::Local(l) => Operand::Local(l),
        }
    }
}

fn ordered(a: &Operand, b: &Operand) -> (OperandKey, OperandKey) {
    let (a, b) = (OperandKey::of(a), OperandKey::of(b));
    if a <= b { (a, b) } else { (b, a) }
}

fn operand(g: &Graph, local_of: &HashMap<Id, usize>, id: Id) -> Operand {
    match g.node(id) {
        Node::Const(c) => Operand::Num(c.get()),
        Node::Sym(s) => Operand::Sym(*s),
        _ => Operand::Local(local_of[&id]),
    }
}

impl Op {
    fn for_each_operand(&self, f: &mut impl FnMut(&Operand)) {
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
}

/// Renders a number as a Rust `f64` expression.
pub fn number(x: f64) -> TokenStream {
    if x.is_nan() {
        quote!(::core::f64::NAN)
    } else if x == f64::INFINITY {
        quote!(::core::f64::INFINITY)
    } else if x == f64::NEG_INFINITY {
        quote!(::core::f64::NEG_INFINITY)
    } else if x < 0.0 {
        let lit = Literal::f64_unsuffixed(-x);
        quote!((-#lit))
    } else {
        let lit = Literal::f64_unsuffixed(x);
        quote!(#lit)
    }
}

/// The magnitude shared by every coefficient of a sum without constant, to
/// be factored out when rendering; 1 when there is none.
fn common_magnitude(c: f64, terms: &[(Operand, f64)]) -> f64 {
    let m = terms.first().map_or(1.0, |(_, k)| k.abs());
    if c == 0.0 && terms.len() >= 2 && terms.iter().all(|(_, k)| k.abs() == m) {
        m
    } else {
        1.0
    }
}

/// Longest chain of `+`/`-` or `*` rendered flat; longer ones are split into
/// parenthesized chunks (in a balanced tree), because syn, prettyplease and
/// rustc recurse once per operator of a chain.
const MAX_CHAIN: usize = 16;

/// `a * b * c`.
fn join_product(factors: Vec<TokenStream>) -> TokenStream {
    join_sum(factors.into_iter().map(|f| (false, f)).collect(), quote!(*))
}

/// `a + b - c ...` from signed terms (`op` is `+`, or `*` with no negative
/// terms), chunked after [`MAX_CHAIN`] operands.
fn join_sum(mut terms: Vec<(bool, TokenStream)>, op: TokenStream) -> TokenStream {
    while terms.len() > MAX_CHAIN {
        terms = terms
            .chunks(MAX_CHAIN)
            .map(|c| {
                let inner = join_sum(c.to_vec(), op.clone());
                (false, quote!((#inner)))
            })
            .collect();
    }
    let mut out = TokenStream::new();
    for (i, (negative, t)) in terms.into_iter().enumerate() {
        out.extend(match (i, negative) {
            (0, false) => t,
            (0, true) => quote!(-#t),
            (_, false) => quote!(#op #t),
            (_, true) => quote!(- #t),
        });
    }
    out
}

/// Rendering of programs to Rust tokens.
pub struct Renderer<'a> {
    /// The identifier each symbol is bound to.
    pub symbol: &'a dyn Fn(Sym) -> TokenStream,
    /// Prefix of temporaries; temporaries get mixed-site hygiene.
    pub prefix: &'a str,
}

/// Precedence of a rendered expression, to decide on parentheses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Prec {
    Sum,
    Product,
    Atom,
}

/// Deepest nesting of inlined locals in one rendered expression.
const MAX_INLINE_DEPTH: usize = 32;

impl Renderer<'_> {
    fn local_ident(&self, l: usize) -> Ident {
        let mut id = format_ident!("{}{}", self.prefix, l);
        id.set_span(Span::mixed_site());
        id
    }

    /// Renders the program: the `let` statements and the output expressions.
    /// Locals read exactly once are inlined where they are read.
    pub fn render(&self, p: &Program) -> (TokenStream, Vec<TokenStream>) {
        self.render_with_bindings(p, None)
    }

    /// Like [`Renderer::render`], with the statements that bind each symbol
    /// (`bind(s)`) placed where they cost least: the function calls
    /// (`sin_cos`, `cos`, `powf`, ...) and what they need come first, and
    /// every other value, parameters included, is computed after them. Each
    /// f64 live across a call is a spill to the stack (all vector registers
    /// are caller-saved), so this is what a careful hand-written version does.
    pub fn render_with_bindings(
        &self,
        p: &Program,
        bind: Option<&dyn Fn(Sym) -> TokenStream>,
    ) -> (TokenStream, Vec<TokenStream>) {
        let is_call = |op: &Op| {
            matches!(
                op,
                Op::Func(..) | Op::SinCos(_) | Op::Pow(..) | Op::Atan2(..)
            )
        };
        let mut inline: Vec<bool> = (0..p.locals).map(|l| p.uses[l] == 1).collect();
        // Calls (`sin_cos` included) stay `let`s, so they happen up front, not
        // inside an expression.
        let mut defined_by = vec![0usize; p.locals];
        for (i, l) in p.lets.iter().enumerate() {
            for &t in &l.targets {
                defined_by[t] = i;
                if is_call(&l.op) {
                    inline[t] = false;
                }
            }
        }
        // Early: the calls and everything they depend on.
        let mut early = vec![false; p.lets.len()];
        for i in (0..p.lets.len()).rev() {
            if is_call(&p.lets[i].op) {
                early[i] = true;
            }
            if early[i] {
                p.lets[i].op.for_each_operand(&mut |o| {
                    if let Operand::Local(x) = o {
                        early[defined_by[*x]] = true;
                    }
                });
            }
        }
        let mut early_syms: Vec<Sym> = Vec::new();
        for (i, l) in p.lets.iter().enumerate() {
            if early[i] {
                l.op.for_each_operand(&mut |o| {
                    if let Operand::Sym(s) = o {
                        early_syms.push(*s);
                    }
                });
            }
        }
        let mut stmts = TokenStream::new();
        let mut bound: Vec<Sym> = Vec::new();
        let mut bind_syms = |stmts: &mut TokenStream, pick: &dyn Fn(Sym) -> bool| {
            if let Some(bind) = bind {
                for &s in &p.symbols {
                    if pick(s) && !bound.contains(&s) {
                        bound.push(s);
                        stmts.extend(bind(s));
                    }
                }
            }
        };
        // Only what the calls need comes before them; every other symbol
        // (velocities, inputs, parameters) is read after the last call.
        bind_syms(&mut stmts, &|s| early_syms.contains(&s));
        let order: Vec<usize> = (0..p.lets.len())
            .filter(|&i| early[i])
            .chain((0..p.lets.len()).filter(|&i| !early[i]))
            .collect();
        let mut params_bound = false;
        // How deep each inlined expression nests; past `MAX_INLINE_DEPTH` a
        // local gets its own `let`, so no generated expression nests deeper
        // than the parsers (syn, prettyplease, rustc) comfortably recurse.
        let mut depth = vec![0usize; p.locals];
        let mut exprs: Vec<Option<(TokenStream, Prec)>> = vec![None; p.locals];
        for i in order {
            let l = &p.lets[i];
            if !early[i] && !params_bound {
                params_bound = true;
                bind_syms(&mut stmts, &|_| true);
            }
            if let Op::SinCos(a) = &l.op {
                let a = self.atom(&inline, &mut exprs, a);
                let s = self.local_ident(l.targets[0]);
                let c = self.local_ident(l.targets[1]);
                stmts.extend(quote!(let (#s, #c) = #a.sin_cos();));
                continue;
            }
            let mut d = 0;
            l.op.for_each_operand(&mut |o| {
                if let Operand::Local(x) = o
                    && inline[*x]
                {
                    d = d.max(depth[*x]);
                }
            });
            let t = l.targets[0];
            if d + 1 > MAX_INLINE_DEPTH {
                inline[t] = false;
            }
            depth[t] = d + 1;
            let (e, prec) = self.op(&inline, &mut exprs, &l.op);
            if inline[t] {
                exprs[t] = Some((e, prec));
            } else {
                let name = self.local_ident(t);
                stmts.extend(quote!(let #name: f64 = #e;));
            }
        }
        if !params_bound {
            bind_syms(&mut stmts, &|_| true);
        }
        let outputs = p
            .outputs
            .iter()
            .map(|o| self.expr(&inline, &mut exprs, o, Prec::Sum))
            .collect();
        (stmts, outputs)
    }

    /// An operand rendered so it can take a method call or a factor position.
    fn atom(
        &self,
        inline: &[bool],
        exprs: &mut [Option<(TokenStream, Prec)>],
        o: &Operand,
    ) -> TokenStream {
        self.expr(inline, exprs, o, Prec::Atom)
    }

    /// Renders an operand, parenthesized if its precedence is below `min`.
    fn expr(
        &self,
        inline: &[bool],
        exprs: &mut [Option<(TokenStream, Prec)>],
        o: &Operand,
        min: Prec,
    ) -> TokenStream {
        let (e, prec) = match *o {
            Operand::Num(x) => {
                let prec = if x < 0.0 { Prec::Sum } else { Prec::Atom };
                (number(x), prec)
            }
            Operand::Sym(s) => ((self.symbol)(s), Prec::Atom),
            Operand::Local(l) if inline[l] => exprs[l].take().expect("inlined local used once"),
            Operand::Local(l) => {
                let id = self.local_ident(l);
                (quote!(#id), Prec::Atom)
            }
        };
        if prec < min { quote!((#e)) } else { e }
    }

    fn op(
        &self,
        inline: &[bool],
        exprs: &mut [Option<(TokenStream, Prec)>],
        op: &Op,
    ) -> (TokenStream, Prec) {
        match op {
            Op::Sum(c, terms) => {
                // `k·a − k·b` renders as `k * (a - b)`: one multiplication.
                let common = common_magnitude(*c, terms);
                let mut parts = Vec::with_capacity(terms.len() + 1);
                for (t, k) in terms {
                    let negative = *k < 0.0;
                    let mag = k.abs() / common;
                    // `k * a * b`, left to right, so `k * a` is the same
                    // expression wherever it occurs and the compiler shares it.
                    let body = if mag == 1.0 {
                        self.expr(inline, exprs, t, Prec::Product)
                    } else {
                        let lit = number(mag);
                        let x = self.expr(inline, exprs, t, Prec::Product);
                        quote!(#lit * #x)
                    };
                    parts.push((negative, body));
                }
                if *c != 0.0 {
                    parts.push((*c < 0.0, number(c.abs())));
                }
                let out = join_sum(parts, quote!(+));
                if common != 1.0 {
                    let lit = number(common);
                    return (quote!(#lit * (#out)), Prec::Product);
                }
                (out, Prec::Sum)
            }
            Op::Product(fs) => {
                let mut num: Vec<TokenStream> = Vec::new();
                let mut den: Vec<TokenStream> = Vec::new();
                for (f, e) in fs {
                    let x = self.expr(inline, exprs, f, Prec::Atom);
                    let n = e.unsigned_abs();
                    let side = if *e > 0 { &mut num } else { &mut den };
                    match n {
                        1 => side.push(x),
                        2 | 3 => side.extend(std::iter::repeat_n(x, n as usize)),
                        _ => {
                            let lit = Literal::i32_unsuffixed(n as i32);
                            side.push(quote!(#x.powi(#lit)));
                        }
                    }
                }
                let num = if num.is_empty() {
                    quote!(1.0)
                } else {
                    join_product(num)
                };
                let e = match den.len() {
                    0 => num,
                    1 => {
                        let d = &den[0];
                        quote!(#num / #d)
                    }
                    _ => {
                        let d = join_product(den);
                        quote!(#num / (#d))
                    }
                };
                (e, Prec::Product)
            }
            Op::Pow(a, b) => {
                let a = self.atom(inline, exprs, a);
                let b = self.expr(inline, exprs, b, Prec::Sum);
                (quote!(#a.powf(#b)), Prec::Atom)
            }
            Op::Func(f, a) => {
                let a = self.atom(inline, exprs, a);
                let m = format_ident!("{}", f.name());
                (quote!(#a.#m()), Prec::Atom)
            }
            Op::Atan2(y, x) => {
                let y = self.atom(inline, exprs, y);
                let x = self.expr(inline, exprs, x, Prec::Sum);
                (quote!(#y.atan2(#x)), Prec::Atom)
            }
            Op::SinCos(_) => unreachable!("rendered by the caller"),
        }
    }
}
