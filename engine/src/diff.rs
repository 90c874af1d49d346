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
#[derive(Debug, Default, Clone)]
pub struct Differentiator {
    seeds: Vec<Vec<(Sym, Id)>>,
    by_seeds: HashMap<Vec<(Sym, Id)>, Tangent>,
    memo: FxHashMap<(Id, Tangent), Id>,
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
        self.seeds.push(seeds.clone());
        self.by_seeds.insert(seeds, t);
        t
    }

    /// The partial derivative ∂e/∂s.
    pub fn partial(&mut self, g: &mut Graph, e: Id, s: Sym) -> Id {
        let one = g.constant(1.0);
        let t = self.tangent(vec![(s, one)]);
        self.derive(g, e, t)
    }

    /// The derivative of `e` along tangent `t`.
    pub fn derive(&mut self, g: &mut Graph, e: Id, t: Tangent) -> Id {
        // Iterative post-order so a deep expression cannot overflow the stack.
        let mut stack = vec![(e, false)];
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
                if !self.depends(g, id, t) {
                    let zero = g.constant(0.0);
                    self.memo.insert((id, t), zero);
                    continue;
                }
                stack.push((id, true));
                g.for_each_child(id, |c| stack.push((c, false)));
                continue;
            }
            let d = self.derive_node(g, id, t);
            self.memo.insert((id, t), d);
        }
        self.memo[&(e, t)]
    }

    fn d(&self, id: Id, t: Tangent) -> Id {
        self.memo[&(id, t)]
    }

    /// One chain-rule step; all children are already differentiated.
    fn derive_node(&mut self, g: &mut Graph, id: Id, t: Tangent) -> Id {
        if !self.depends(g, id, t) {
            return g.constant(0.0);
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
            Node::Add(_, terms) => {
                let items: Vec<(Id, f64)> = terms
                    .iter()
                    .map(|&(x, k)| (self.d(x, t), k.get()))
                    .collect();
                g.sum(&items)
            }
            Node::Mul(factors) => {
                // Σᵢ eᵢ fᵢ^(eᵢ−1) fᵢ' Πⱼ≠ᵢ fⱼ^eⱼ
                let mut items = Vec::with_capacity(factors.len());
                for i in 0..factors.len() {
                    let (fi, ei) = factors[i];
                    let dfi = self.d(fi, t);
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
                let db = self.d(b, t);
                let de = self.d(e, t);
                // d(b^e) = b^e (e' ln b + e b'/b)
                let ln_b = g.func(Func::Ln, b);
                let a = g.mul(de, ln_b);
                let eb = g.product(&[(e, 1), (db, 1), (b, -1)]);
                let inner = g.add(a, eb);
                g.mul(id, inner)
            }
            Node::Func(f, a) => {
                let da = self.d(a, t);
                let outer = self.outer_derivative(g, f, a, id);
                g.mul(outer, da)
            }
            Node::Atan2(y, x) => {
                let dy = self.d(y, t);
                let dx = self.d(x, t);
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

    /// Cheap test: can `id` depend on any seeded symbol? Uses the kind bits.
    fn depends(&self, g: &Graph, id: Id, t: Tangent) -> bool {
        let kinds = g.kinds(id).0;
        self.seeds[t.0 as usize].iter().any(|(s, _)| {
            let bit = match s {
                Sym::Time => crate::expr::Kinds::TIME,
                Sym::Param(_) => crate::expr::Kinds::PARAM,
                Sym::Coord(_) => crate::expr::Kinds::COORD,
                Sym::Vel(_) => crate::expr::Kinds::VEL,
                Sym::Input(_) => crate::expr::Kinds::INPUT,
            };
            kinds & bit != 0
        })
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
