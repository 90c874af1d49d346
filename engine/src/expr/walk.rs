//! Walking the graph: substitution of symbols, numeric evaluation, the
//! nodes reachable from a set of roots, a node's children.

use rustc_hash::FxHashMap;

use super::{Graph, Id, Node, Sym};

impl Graph {
    /// Replaces symbols by expressions, everywhere below `root`.
    pub fn substitute(&mut self, root: Id, map: &dyn Fn(Sym) -> Option<Id>) -> Id {
        let mut memo: FxHashMap<Id, Id> = FxHashMap::default();
        self.substitute_rec(root, map, &mut memo)
    }

    fn substitute_rec(
        &mut self,
        id: Id,
        map: &dyn Fn(Sym) -> Option<Id>,
        memo: &mut FxHashMap<Id, Id>,
    ) -> Id {
        if let Some(&r) = memo.get(&id) {
            return r;
        }
        let r = match self.node(id).clone() {
            Node::Const(_) => id,
            Node::Sym(s) => map(s).unwrap_or(id),
            Node::Add(c, terms) => {
                let mut items: Vec<(Id, f64)> = Vec::with_capacity(terms.len() + 1);
                for &(t, k) in terms.iter() {
                    items.push((self.substitute_rec(t, map, memo), k.get()));
                }
                let c = self.constant(c.get());
                items.push((c, 1.0));
                self.sum(&items)
            }
            Node::Mul(factors) => {
                let items: Vec<(Id, i32)> = factors
                    .iter()
                    .map(|&(f, e)| (self.substitute_rec(f, map, memo), e))
                    .collect();
                self.product(&items)
            }
            Node::Pow(a, b) => {
                let a = self.substitute_rec(a, map, memo);
                let b = self.substitute_rec(b, map, memo);
                self.pow(a, b)
            }
            Node::Func(f, a) => {
                let a = self.substitute_rec(a, map, memo);
                self.func(f, a)
            }
            Node::Atan2(a, b) => {
                let a = self.substitute_rec(a, map, memo);
                let b = self.substitute_rec(b, map, memo);
                self.atan2(a, b)
            }
        };
        memo.insert(id, r);
        r
    }

    /// The first i where the values of `a[i]` and `b[i]` at `env` differ by
    /// more than `tolerance` times the largest magnitude of `a`'s values (at
    /// least 1), or either is not finite, with both values; `None` if they agree. For checking two
    /// derivations of the same equations against each other.
    pub fn first_disagreement(
        &self,
        a: &[Id],
        b: &[Id],
        env: &dyn Fn(Sym) -> f64,
        tolerance: f64,
    ) -> Option<(usize, f64, f64)> {
        let va = self.eval_all(a, env);
        let vb = self.eval_all(b, env);
        let pairs: Vec<(f64, f64)> = a
            .iter()
            .zip(b)
            .map(|(x, y)| (va[x.index()], vb[y.index()]))
            .collect();
        let scale = pairs.iter().map(|(x, _)| x.abs()).fold(1.0, f64::max);
        pairs.iter().enumerate().find_map(|(i, &(x, y))| {
            (!x.is_finite() || !y.is_finite() || (x - y).abs() > tolerance * scale)
                .then_some((i, x, y))
        })
    }

    /// Evaluates every node up to the largest root, in id order.
    pub fn eval_all(&self, roots: &[Id], env: &dyn Fn(Sym) -> f64) -> Vec<f64> {
        let last = roots.iter().map(|r| r.index()).max().map_or(0, |m| m + 1);
        let mut v = vec![0.0; last];
        for i in 0..last {
            v[i] = match &self.nodes[i] {
                Node::Const(c) => c.get(),
                Node::Sym(s) => env(*s),
                Node::Add(c, terms) => terms
                    .iter()
                    .fold(c.get(), |acc, (t, k)| acc + k.get() * v[t.index()]),
                Node::Mul(factors) => factors
                    .iter()
                    .fold(1.0, |acc, (f, e)| acc * v[f.index()].powi(*e)),
                Node::Pow(a, b) => v[a.index()].powf(v[b.index()]),
                Node::Func(f, a) => f.apply(v[a.index()]),
                Node::Atan2(a, b) => v[a.index()].atan2(v[b.index()]),
            };
        }
        v
    }

    /// Evaluates one expression.
    pub fn eval(&self, root: Id, env: &dyn Fn(Sym) -> f64) -> f64 {
        self.eval_all(&[root], env)[root.index()]
    }

    /// Ids of every node reachable from `roots`, ascending (children first).
    pub fn reachable(&self, roots: &[Id]) -> Vec<Id> {
        let mut seen = vec![false; self.nodes.len()];
        let mut stack: Vec<Id> = roots.to_vec();
        while let Some(id) = stack.pop() {
            if std::mem::replace(&mut seen[id.index()], true) {
                continue;
            }
            self.for_each_child(id, |c| stack.push(c));
        }
        seen.iter()
            .enumerate()
            .filter(|(_, s)| **s)
            .map(|(i, _)| Id(i as u32))
            .collect()
    }

    /// Calls `f` on each child of `id`.
    pub fn for_each_child(&self, id: Id, mut f: impl FnMut(Id)) {
        match self.node(id) {
            Node::Const(_) | Node::Sym(_) => {}
            Node::Add(_, terms) => terms.iter().for_each(|(t, _)| f(*t)),
            Node::Mul(factors) => factors.iter().for_each(|(t, _)| f(*t)),
            Node::Pow(a, b) | Node::Atan2(a, b) => {
                f(*a);
                f(*b);
            }
            Node::Func(_, a) => f(*a),
        }
    }
}

/// A fixed xorshift sequence of numbers in [0, 1): the states at which an
/// expansion checks one derivation against another, the same at every
/// expansion so the expansion stays reproducible.
pub struct CheckStates(u64);

impl CheckStates {
    /// The sequence from `seed` (not 0).
    pub fn new(seed: u64) -> Self {
        CheckStates(seed)
    }

    /// The next number in [0, 1).
    pub fn unit(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}
