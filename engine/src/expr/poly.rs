//! Polynomials in one symbol, for exact integrals: the coefficients of an
//! expression as a polynomial in `s`, and its integral over `[a, b]`.
//!
//! The expression is read as it stands in the graph (sums, products with
//! integer exponents); everything that does not depend on `s` is a
//! coefficient, whatever it is (`sin θ`, `1/l`, a velocity). A function of
//! `s`, a negative or fractional power of an expression in `s` make it not a
//! polynomial, and the caller asks for a quadrature rule instead.

use rustc_hash::FxHashMap;

use super::{Graph, Id, Node, Sym};

/// Why an expression is not a polynomial in the symbol.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NotPolynomial {
    /// It takes a function (`sin`, `exp`, `sqrt`, `atan2`, ...) of the symbol.
    Function,
    /// It divides by an expression in the symbol, or raises one to a power
    /// that is not a non-negative integer.
    Power,
    /// Its degree exceeds the bound given.
    Degree(usize),
    /// It raises an expression in the symbol to a whole power above the
    /// largest exponent a product keeps (64): `s.powi(100000)`, held as a
    /// general power.
    Exponent(u64),
}

impl Graph {
    /// The coefficients `c₀, c₁, …` of `root` as a polynomial in `var`, each
    /// free of `var`, with `root = Σ cⱼ varʲ`; at most `max_degree + 1` of
    /// them. Trailing zero coefficients are dropped (a constant has one).
    ///
    /// Iterative: the nodes that depend on `var` are visited children first
    /// (ids are topological), so no graph depth can overflow the stack.
    pub fn polynomial_in(
        &mut self,
        root: Id,
        var: Sym,
        max_degree: usize,
    ) -> Result<Vec<Id>, NotPolynomial> {
        let bit = Sym::kind_bit(var);
        // The nodes below `root` that may depend on `var`: those whose kinds
        // carry its bit (other integration variables share the bit, so a
        // node is confirmed dependent only once a child is).
        let mut seen: FxHashMap<Id, ()> = FxHashMap::default();
        let mut stack = vec![root];
        let mut order = Vec::new();
        while let Some(id) = stack.pop() {
            if !self.kinds(id).has(bit) || seen.insert(id, ()).is_some() {
                continue;
            }
            order.push(id);
            self.for_each_child(id, |c| stack.push(c));
        }
        order.sort_unstable();
        let mut polys: FxHashMap<Id, Vec<Id>> = FxHashMap::default();
        for id in order {
            if let Some(p) = self.poly_of_node(id, var, &polys, max_degree)? {
                polys.insert(id, p);
            }
        }
        Ok(match polys.remove(&root) {
            Some(p) => p,
            None => vec![root],
        })
    }

    /// The polynomial of one node from those of its children, or `None` if
    /// it does not depend on `var` after all.
    fn poly_of_node(
        &mut self,
        id: Id,
        var: Sym,
        polys: &FxHashMap<Id, Vec<Id>>,
        max_degree: usize,
    ) -> Result<Option<Vec<Id>>, NotPolynomial> {
        let node = self.node(id).clone();
        let depends = |c: &Id| polys.contains_key(c);
        Ok(Some(match node {
            Node::Const(_) => return Ok(None),
            Node::Sym(s) if s == var => {
                let zero = self.constant(0.0);
                let one = self.constant(1.0);
                vec![zero, one]
            }
            Node::Sym(_) => return Ok(None),
            Node::Add(c, terms) => {
                if !terms.iter().any(|(t, _)| depends(t)) {
                    return Ok(None);
                }
                let mut by_degree: Vec<Vec<(Id, f64)>> = vec![Vec::new()];
                let c = self.constant(c.get());
                by_degree[0].push((c, 1.0));
                for &(t, k) in terms.iter() {
                    match polys.get(&t) {
                        Some(p) => {
                            if by_degree.len() < p.len() {
                                by_degree.resize(p.len(), Vec::new());
                            }
                            for (j, &cj) in p.iter().enumerate() {
                                by_degree[j].push((cj, k.get()));
                            }
                        }
                        None => by_degree[0].push((t, k.get())),
                    }
                }
                by_degree.iter().map(|items| self.sum(items)).collect()
            }
            Node::Mul(factors) => {
                if !factors.iter().any(|(f, _)| depends(f)) {
                    return Ok(None);
                }
                let mut free: Vec<(Id, i32)> = Vec::new();
                let mut acc: Vec<Id> = vec![self.constant(1.0)];
                for &(f, e) in factors.iter() {
                    let Some(p) = polys.get(&f) else {
                        free.push((f, e));
                        continue;
                    };
                    if e < 0 {
                        return Err(NotPolynomial::Power);
                    }
                    for _ in 0..e {
                        acc = self.poly_mul(&acc, p, max_degree)?;
                    }
                }
                let k = self.product(&free);
                acc.iter().map(|&c| self.mul_expanded(c, k)).collect()
            }
            Node::Pow(a, b) | Node::Atan2(a, b) => {
                if !depends(&a) && !depends(&b) {
                    return Ok(None);
                }
                return Err(match node {
                    Node::Pow(_, e) => match self.as_const(e) {
                        Some(k) if k >= 0.0 && k.fract() == 0.0 => {
                            NotPolynomial::Exponent(k as u64)
                        }
                        _ => NotPolynomial::Power,
                    },
                    _ => NotPolynomial::Function,
                });
            }
            Node::Func(_, a) => {
                if !depends(&a) {
                    return Ok(None);
                }
                return Err(NotPolynomial::Function);
            }
        }))
        .map(|p| p.map(|p| self.trimmed(p)))
    }

    /// The product of two coefficient lists.
    fn poly_mul(
        &mut self,
        a: &[Id],
        b: &[Id],
        max_degree: usize,
    ) -> Result<Vec<Id>, NotPolynomial> {
        let degree = a.len() + b.len() - 2;
        if degree > max_degree {
            return Err(NotPolynomial::Degree(degree));
        }
        let mut by_degree: Vec<Vec<(Id, f64)>> = vec![Vec::new(); degree + 1];
        for (i, &x) in a.iter().enumerate() {
            if self.is_zero(x) {
                continue;
            }
            for (j, &y) in b.iter().enumerate() {
                if self.is_zero(y) {
                    continue;
                }
                let xy = self.mul_expanded(x, y);
                by_degree[i + j].push((xy, 1.0));
            }
        }
        let p = by_degree.iter().map(|items| self.sum(items)).collect();
        Ok(self.trimmed(p))
    }

    /// `x·y` with one level of each sum distributed over the other's terms:
    /// coefficients built from sums of products stay sums of products, so
    /// powers of a bound cancel against the mode shapes' (`l⁵·a/l⁶ = a/l`)
    /// and `A cos²θ + A sin²θ` meet in one sum, where it becomes `A`.
    fn mul_expanded(&mut self, x: Id, y: Id) -> Id {
        let (cx, tx) = self.terms_of(x);
        let (cy, ty) = self.terms_of(y);
        let mut items: Vec<(Id, f64)> = Vec::with_capacity((tx.len() + 1) * (ty.len() + 1));
        if cx != 0.0 {
            for &(t, k) in &ty {
                items.push((t, cx * k));
            }
        }
        if cy != 0.0 {
            for &(t, k) in &tx {
                items.push((t, cy * k));
            }
        }
        if cx != 0.0 && cy != 0.0 {
            let one = self.constant(cx * cy);
            items.push((one, 1.0));
        }
        for &(a, ka) in &tx {
            for &(b, kb) in &ty {
                let ab = self.mul(a, b);
                items.push((ab, ka * kb));
            }
        }
        self.sum(&items)
    }

    /// A sum as its constant and terms; anything else as one term.
    fn terms_of(&self, x: Id) -> (f64, Vec<(Id, f64)>) {
        match self.node(x) {
            Node::Const(c) => (c.get(), Vec::new()),
            Node::Add(c, terms) => (c.get(), terms.iter().map(|&(t, k)| (t, k.get())).collect()),
            _ => (0.0, vec![(x, 1.0)]),
        }
    }

    /// Drops trailing zero coefficients, keeping at least one.
    fn trimmed(&self, mut p: Vec<Id>) -> Vec<Id> {
        while p.len() > 1 && self.is_zero(*p.last().expect("nonempty")) {
            p.pop();
        }
        p
    }

    /// `∫ₐᵇ Σ cⱼ sʲ ds = Σ cⱼ (bʲ⁺¹ − aʲ⁺¹)/(j + 1)`, exactly (the
    /// coefficients `1/(j + 1)` are the only numbers it introduces).
    pub fn integrate_polynomial(&mut self, coefficients: &[Id], a: Id, b: Id) -> Id {
        let mut items = Vec::with_capacity(2 * coefficients.len());
        for (j, &c) in coefficients.iter().enumerate() {
            if self.is_zero(c) {
                continue;
            }
            let k = 1.0 / (j as f64 + 1.0);
            let bj = self.powi(b, j as i64 + 1);
            let hi = self.mul_expanded(c, bj);
            items.push((hi, k));
            if !self.is_zero(a) {
                let aj = self.powi(a, j as i64 + 1);
                let lo = self.mul_expanded(c, aj);
                items.push((lo, -k));
            }
        }
        self.sum(&items)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env(x: Sym) -> f64 {
        match x {
            Sym::Var(_) => 0.7,
            Sym::Param(i) => 1.3 + f64::from(i),
            Sym::Coord(i) => 0.4 - f64::from(i),
            _ => 0.9,
        }
    }

    #[test]
    fn coefficients_of_a_product_of_sums() {
        // (a + b s)(c s² − 1) = −a − b s + a c s² + b c s³
        let mut g = Graph::new();
        let s = g.sym(Sym::Var(0));
        let (a, b, c) = (
            g.sym(Sym::Param(0)),
            g.sym(Sym::Param(1)),
            g.sym(Sym::Coord(0)),
        );
        let bs = g.mul(b, s);
        let left = g.add(a, bs);
        let s2 = g.powi(s, 2);
        let cs2 = g.mul(c, s2);
        let one = g.constant(1.0);
        let right = g.sub(cs2, one);
        let e = g.mul(left, right);
        let p = g.polynomial_in(e, Sym::Var(0), 64).unwrap();
        assert_eq!(p.len(), 4);
        let (va, vb, vc) = (env(Sym::Param(0)), env(Sym::Param(1)), env(Sym::Coord(0)));
        let want = [-va, -vb, va * vc, vb * vc];
        for (id, w) in p.iter().zip(want) {
            assert!((g.eval(*id, &env) - w).abs() < 1e-15);
            assert!(!g.kinds(*id).has(Sym::kind_bit(Sym::Var(0))));
        }
    }

    #[test]
    fn the_integral_of_monomials_is_exact() {
        // ∫₀ˡ (s/l)⁴ ds = l/5: the result is one term, l·(1/5).
        let mut g = Graph::new();
        let s = g.sym(Sym::Var(0));
        let l = g.sym(Sym::Param(0));
        let q = g.div(s, l);
        let e = g.powi(q, 4);
        let p = g.polynomial_in(e, Sym::Var(0), 64).unwrap();
        let zero = g.constant(0.0);
        let i = g.integrate_polynomial(&p, zero, l);
        let fifth = g.scale(l, 0.2);
        assert_eq!(i, fifth);
    }

    #[test]
    fn functions_and_divisions_of_the_variable_are_not_polynomials() {
        let mut g = Graph::new();
        let s = g.sym(Sym::Var(0));
        let sin = g.func(super::super::Func::Sin, s);
        assert_eq!(
            g.polynomial_in(sin, Sym::Var(0), 64),
            Err(NotPolynomial::Function)
        );
        let one = g.constant(1.0);
        let r = g.div(one, s);
        assert_eq!(
            g.polynomial_in(r, Sym::Var(0), 64),
            Err(NotPolynomial::Power)
        );
        let s9 = g.powi(s, 9);
        assert_eq!(
            g.polynomial_in(s9, Sym::Var(0), 8).map(|p| p.len()),
            Err(NotPolynomial::Degree(9))
        );
        // A function of something else is a coefficient.
        let th = g.sym(Sym::Coord(0));
        let c = g.func(super::super::Func::Cos, th);
        let e = g.mul(c, s);
        assert_eq!(g.polynomial_in(e, Sym::Var(0), 64).unwrap().len(), 2);
    }
}
