//! Symbolic differentiation, forward mode over the DAG with memoization.
//!
//! A [`Tangent`] assigns a derivative to each symbol (a seed). The derivative
//! of an expression along a tangent is the directional derivative
//! Σₛ ∂e/∂s · seed(s): a partial derivative ∂/∂x is the tangent `{x: 1}`; the
//! total time derivative is `{t: 1, qᵢ: q̇ᵢ}`. Results are memoized by
//! `(node, tangent)`, so shared subterms are differentiated once.

use std::collections::HashMap;

use rustc_hash::FxHashMap;

use crate::expr::{Func, Graph, Id, Node, Sym};

/// A registered tangent direction.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Tangent(u32);

/// Differentiation state: the tangents and the memo of derivatives.
///
/// Only derivatives that may be nonzero are computed and memoized: a node
/// whose kinds (or, along coordinates and velocities only, whose
/// [coordinate span](Graph::coordinate_span)) exclude every seed is zero
/// without a visit, and the terms of a large sum that may depend on one
/// coordinate are found by an index rather than a scan, so ∂/∂q̇ⱼ of a
/// sum of N separate polynomial terms costs O(1), not O(N). The nodes made
/// are exactly those a visit of every node of a matching kind would make
/// (see [`Graph::coordinate_span`]): the graph, so the emitted code, is the
/// same.
#[derive(Debug, Default, Clone)]
pub struct Differentiator {
    seeds: Vec<Vec<(Sym, Id)>>,
    /// Per tangent: the kind bits of its seeds, and the span of their
    /// indices when every seed is a coordinate or a velocity.
    reach: Vec<(u8, Option<(u32, u32)>)>,
    by_seeds: HashMap<Vec<(Sym, Id)>, Tangent>,
    memo: FxHashMap<(Id, Tangent), Id>,
    /// Large sums' terms by coordinate index, built on first use.
    sums: FxHashMap<Id, SumIndex>,
}

/// Sums with at least this many terms are indexed by coordinate.
const INDEXED_SUM: usize = 64;

/// Terms whose span is at most this wide are filed under each index of it;
/// wider ones are always candidates.
const NARROW_TERM: u32 = 4;

/// The terms (positions) of one sum by the coordinate indices they may
/// depend on. Empty when no term is narrow (a dense system's sums, whose
/// terms hold functions of the coordinates): those are scanned.
#[derive(Debug, Default, Clone)]
struct SumIndex {
    by_index: FxHashMap<u32, Vec<u32>>,
    wide: Vec<u32>,
}

impl Differentiator {
    /// A fresh differentiator.
    pub fn new() -> Self {
        Self::default()
    }

    /// Registers (or finds) the tangent with these seeds. Seeds whose symbol
    /// is absent have derivative zero.
    pub fn tangent(&mut self, mut seeds: Vec<(Sym, Id)>) -> Tangent {
        seeds.sort();
        if let Some(&t) = self.by_seeds.get(&seeds) {
            return t;
        }
        let t = Tangent(self.seeds.len() as u32);
        let mask = seeds.iter().fold(0, |m, (s, _)| m | kind_bit(*s));
        let span = seeds.iter().try_fold(NO_SPAN, |(lo, hi), (s, _)| match s {
            Sym::Coord(i) | Sym::Vel(i) => Some((lo.min(*i), hi.max(*i))),
            _ => None,
        });
        self.reach.push((mask, span));
        self.seeds.push(seeds.clone());
        self.by_seeds.insert(seeds, t);
        t
    }

    /// The time derivative with the velocities held fixed, D_{t,q}: the
    /// tangent {t: 1, qᵢ: q̇ᵢ} over `n` coordinates (q̈ = 0).
    pub fn along_motion(&mut self, g: &mut Graph, n: usize) -> Tangent {
        let one = g.constant(1.0);
        let mut seeds = vec![(Sym::Time, one)];
        for i in 0..n {
            let v = g.sym(Sym::Vel(i as u32));
            seeds.push((Sym::Coord(i as u32), v));
        }
        self.tangent(seeds)
    }

    /// The partial derivative ∂e/∂s.
    pub fn partial(&mut self, g: &mut Graph, e: Id, s: Sym) -> Id {
        let one = g.constant(1.0);
        let t = self.tangent(vec![(s, one)]);
        self.derive(g, e, t)
    }

    /// The derivative of `e` along tangent `t`.
    pub fn derive(&mut self, g: &mut Graph, e: Id, t: Tangent) -> Id {
        let zero = g.constant(0.0);
        if !self.depends(g, e, t) {
            return zero;
        }
        // Iterative post-order so a deep expression cannot overflow the stack.
        let mut stack = vec![(e, false)];
        let mut children = Vec::new();
        while let Some((id, expanded)) = stack.pop() {
            if g.over_budget() {
                // The derivation has failed (every caller reports the
                // budget): stop here rather than finish a runaway
                // derivative. Nothing is memoized from this point on.
                return g.constant(0.0);
            }
            if self.memo.contains_key(&(id, t)) {
                continue;
            }
            if !expanded {
                // Only children that may depend on the seeds are visited
                // (the others' derivative is zero, see `d`).
                stack.push((id, true));
                children.clear();
                self.dependent_children(g, id, t, &mut children);
                stack.extend(children.iter().map(|&c| (c, false)));
                continue;
            }
            let d = self.derive_node(g, id, t);
            self.memo.insert((id, t), d);
        }
        self.memo[&(e, t)]
    }

    /// The derivative of a child: memoized, or zero when it cannot depend
    /// on the seeds (such children are never visited).
    fn d(&self, g: &Graph, id: Id, t: Tangent) -> Id {
        if self.depends(g, id, t) {
            self.memo[&(id, t)]
        } else {
            self.zero(g)
        }
    }

    /// The constant 0, which exists once anything was differentiated.
    fn zero(&self, g: &Graph) -> Id {
        g.lookup_constant(0.0)
            .expect("the constant 0 is made before any derivative")
    }

    /// The children of `id` that may depend on the seeds of `t`, in the
    /// order of `Graph::for_each_child` (each once per occurrence).
    fn dependent_children(&mut self, g: &Graph, id: Id, t: Tangent, out: &mut Vec<Id>) {
        if let Some(terms) = self.indexed_terms(g, id, t) {
            let Node::Add(_, all) = g.node(id) else {
                unreachable!("only sums are indexed")
            };
            out.extend(terms.into_iter().map(|k| all[k as usize].0));
            return;
        }
        g.for_each_child(id, |c| {
            if self.depends(g, c, t) {
                out.push(c);
            }
        });
    }

    /// For a sum of at least [`INDEXED_SUM`] terms and a tangent along a few
    /// coordinates or velocities: the positions of the terms that may depend
    /// on them, ascending, found through the sum's index; `None` otherwise.
    fn indexed_terms(&mut self, g: &Graph, id: Id, t: Tangent) -> Option<Vec<u32>> {
        let (_, Some((lo, hi))) = self.reach[t.0 as usize] else {
            return None;
        };
        let Node::Add(_, terms) = g.node(id) else {
            return None;
        };
        if terms.len() < INDEXED_SUM || hi - lo > NARROW_TERM {
            return None;
        }
        let index = self.sums.entry(id).or_insert_with(|| {
            let mut index = SumIndex::default();
            for (k, &(term, _)) in terms.iter().enumerate() {
                let Some((a, b)) = g.coordinate_span(term) else {
                    continue;
                };
                if b - a > NARROW_TERM {
                    index.wide.push(k as u32);
                } else {
                    for i in a..=b {
                        index.by_index.entry(i).or_default().push(k as u32);
                    }
                }
            }
            if index.by_index.is_empty() {
                // Nothing to gain over a scan: keep no copy of the terms.
                index.wide = Vec::new();
            }
            index
        });
        if index.by_index.is_empty() {
            return None;
        }
        let mut found: Vec<u32> = index.wide.clone();
        for i in lo..=hi {
            if let Some(ks) = index.by_index.get(&i) {
                found.extend(ks);
            }
        }
        found.sort_unstable();
        found.dedup();
        found.retain(|&k| self.depends(g, terms[k as usize].0, t));
        Some(found)
    }

    /// One chain-rule step; all children are already differentiated.
    fn derive_node(&mut self, g: &mut Graph, id: Id, t: Tangent) -> Id {
        if !self.depends(g, id, t) {
            return g.constant(0.0);
        }
        if let Node::Add(_, terms) = g.node(id) {
            // The terms that may depend on the seeds, in order: the others'
            // derivatives are zero and would add nothing. Read in place: a
            // copy of the node would cost its N terms per derivative.
            let items: Vec<(Id, f64)> = match self.indexed_terms(g, id, t) {
                Some(ks) => ks
                    .into_iter()
                    .map(|k| {
                        let (x, c) = terms[k as usize];
                        (self.d(g, x, t), c.get())
                    })
                    .collect(),
                None => terms
                    .iter()
                    .filter(|(x, _)| self.depends(g, *x, t))
                    .map(|&(x, k)| (self.d(g, x, t), k.get()))
                    .collect(),
            };
            return g.sum(&items);
        }
        match g.node(id).clone() {
            Node::Const(_) => g.constant(0.0),
            Node::Sym(s) => {
                let seeds = &self.seeds[t.0 as usize];
                match seeds.binary_search_by(|(x, _)| x.cmp(&s)) {
                    Ok(i) => seeds[i].1,
                    Err(_) => g.constant(0.0),
                }
            }
            Node::Add(..) => unreachable!("sums are differentiated above"),
            Node::Mul(factors) => {
                // Σᵢ eᵢ fᵢ^(eᵢ−1) fᵢ' Πⱼ≠ᵢ fⱼ^eⱼ
                let mut items = Vec::with_capacity(factors.len());
                for i in 0..factors.len() {
                    let (fi, ei) = factors[i];
                    let dfi = self.d(g, fi, t);
                    if g.is_zero(dfi) {
                        continue;
                    }
                    let mut parts: Vec<(Id, i32)> = factors.to_vec();
                    parts[i].1 = ei - 1;
                    parts.push((dfi, 1));
                    let term = g.product(&parts);
                    items.push((term, f64::from(ei)));
                }
                g.sum(&items)
            }
            Node::Pow(b, e) => {
                let db = self.d(g, b, t);
                let de = self.d(g, e, t);
                // d(b^e) = b^e (e' ln b + e b'/b)
                let ln_b = g.func(Func::Ln, b);
                let a = g.mul(de, ln_b);
                let eb = g.product(&[(e, 1), (db, 1), (b, -1)]);
                let inner = g.add(a, eb);
                g.mul(id, inner)
            }
            Node::Func(f, a) => {
                let da = self.d(g, a, t);
                let outer = self.outer_derivative(g, f, a, id);
                g.mul(outer, da)
            }
            Node::Atan2(y, x) => {
                let dy = self.d(g, y, t);
                let dx = self.d(g, x, t);
                // (x y' − y x') / (x² + y²)
                let xdy = g.mul(x, dy);
                let ydx = g.mul(y, dx);
                let num = g.sub(xdy, ydx);
                let x2 = g.powi(x, 2);
                let y2 = g.powi(y, 2);
                let den = g.add(x2, y2);
                g.div(num, den)
            }
        }
    }

    /// f'(a), given the node `fa` = f(a) itself.
    fn outer_derivative(&mut self, g: &mut Graph, f: Func, a: Id, fa: Id) -> Id {
        match f {
            Func::Sin => g.func(Func::Cos, a),
            Func::Cos => {
                let s = g.func(Func::Sin, a);
                g.neg(s)
            }
            Func::Tan => {
                // 1 + tan²
                let t2 = g.powi(fa, 2);
                let one = g.constant(1.0);
                g.add(one, t2)
            }
            Func::Asin | Func::Acos => {
                // ±1/sqrt(1 − a²)
                let a2 = g.powi(a, 2);
                let one = g.constant(1.0);
                let r = g.sub(one, a2);
                let s = g.func(Func::Sqrt, r);
                let inv = g.powi(s, -1);
                if f == Func::Asin { inv } else { g.neg(inv) }
            }
            Func::Atan => {
                let a2 = g.powi(a, 2);
                let one = g.constant(1.0);
                let r = g.add(one, a2);
                g.powi(r, -1)
            }
            Func::Sinh => g.func(Func::Cosh, a),
            Func::Cosh => g.func(Func::Sinh, a),
            Func::Tanh => {
                let t2 = g.powi(fa, 2);
                let one = g.constant(1.0);
                g.sub(one, t2)
            }
            Func::Exp => fa,
            Func::Ln => g.powi(a, -1),
            Func::Sqrt => {
                let inv = g.powi(fa, -1);
                g.scale(inv, 0.5)
            }
        }
    }

    /// Cheap test: can `id` depend on any seeded symbol? Uses the kind
    /// bits and, along coordinates and velocities only, the coordinate
    /// span: O(1) whatever the number of seeds.
    fn depends(&self, g: &Graph, id: Id, t: Tangent) -> bool {
        let (mask, span) = self.reach[t.0 as usize];
        if g.kinds(id).0 & mask == 0 {
            return false;
        }
        match (span, g.coordinate_span(id)) {
            (Some((lo, hi)), Some((a, b))) => a <= hi && lo <= b,
            (Some(_), None) => false,
            (None, _) => true,
        }
    }
}

/// The seeds' span before any seed: empty.
const NO_SPAN: (u32, u32) = (u32::MAX, 0);

fn kind_bit(s: Sym) -> u8 {
    match s {
        Sym::Time => crate::expr::Kinds::TIME,
        Sym::Param(_) => crate::expr::Kinds::PARAM,
        Sym::Coord(_) => crate::expr::Kinds::COORD,
        Sym::Vel(_) => crate::expr::Kinds::VEL,
        Sym::Input(_) => crate::expr::Kinds::INPUT,
        Sym::Var(_) => crate::expr::Kinds::VAR,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn basic_rules() {
        let mut g = Graph::new();
        let mut d = Differentiator::new();
        let x = g.sym(Sym::Coord(0));
        let x3 = g.powi(x, 3);
        let dx3 = d.partial(&mut g, x3, Sym::Coord(0));
        let x2 = g.powi(x, 2);
        assert_eq!(dx3, g.scale(x2, 3.0));
        let s = g.func(Func::Sin, x);
        let ds = d.partial(&mut g, s, Sym::Coord(0));
        assert_eq!(ds, g.func(Func::Cos, x));
        let y = g.sym(Sym::Coord(1));
        let dy = d.partial(&mut g, s, Sym::Coord(1));
        assert!(g.is_zero(dy));
        let _ = y;
    }

    #[test]
    fn time_derivative_uses_velocity_seeds() {
        let mut g = Graph::new();
        let mut d = Differentiator::new();
        let x = g.sym(Sym::Coord(0));
        let v = g.sym(Sym::Vel(0));
        let one = g.constant(1.0);
        let dt = d.tangent(vec![(Sym::Time, one), (Sym::Coord(0), v)]);
        let c = g.func(Func::Cos, x);
        let dc = d.derive(&mut g, c, dt);
        let s = g.func(Func::Sin, x);
        let sv = g.mul(s, v);
        assert_eq!(dc, g.neg(sv));
    }
}
