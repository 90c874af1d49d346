//! Paar's greedy algorithm for common subexpressions of linear forms:
//! pairs of terms (or factors) shared by several sums (or products) become
//! locals of their own, the most frequent pair first.
//!
//! On a chain, the position of link k is the sum of the first k rods, so the
//! sums of a program repeat each other's prefixes; sharing pairs turns them
//! into running sums, O(N) additions instead of O(N²). Pairs are counted once,
//! then kept up to date as holders are rewritten ([`PairIndex`]), so the whole
//! rewrite costs about one pass over the pairs of the program.

use rustc_hash::FxHashMap as HashMap;

use super::{Let, Op, Operand, Program};
use crate::expr::Sym;

impl Program {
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
