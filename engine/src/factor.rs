//! Factoring common factors out of sums before emission.
//!
//! Derivatives come out expanded, as sums of products such as
//! `½·l·f₁ − ½·l·m·g·sin θ₁`; the canonical forms keep them that way so like
//! terms merge. For evaluation the factored form `l·(½·f₁ − ½·m·g·sin θ₁)` is
//! cheaper, so this pass rewrites every sum whose terms all share a
//! non-numeric factor: `Σ kᵢ·C·Rᵢ → C·Σ kᵢ·Rᵢ`, bottom-up, once per node. The
//! rewrite is exact algebra; values change only by rounding.

use std::collections::{BTreeMap, HashMap};

use crate::expr::{Graph, Id, Node};

/// Rewrites `roots` with common factors pulled out of sums. Memoized over
/// the DAG; iterative, so deep expressions cannot overflow the stack.
pub fn factor(g: &mut Graph, roots: &[Id]) -> Vec<Id> {
    let mut memo: HashMap<Id, Id> = HashMap::new();
    for &root in roots {
        let mut stack = vec![(root, false)];
        while let Some((id, expanded)) = stack.pop() {
            if memo.contains_key(&id) {
                continue;
            }
            if !expanded {
                stack.push((id, true));
                g.for_each_child(id, |c| stack.push((c, false)));
                continue;
            }
            let r = rebuild(g, id, &memo);
            memo.insert(id, r);
        }
    }
    roots.iter().map(|r| memo[r]).collect()
}

fn rebuild(g: &mut Graph, id: Id, memo: &HashMap<Id, Id>) -> Id {
    let m = |x: &Id| memo[x];
    match g.node(id).clone() {
        Node::Const(_) | Node::Sym(_) => id,
        Node::Add(c, terms) => {
            let terms: Vec<(Id, f64)> = terms.iter().map(|(t, k)| (m(t), k.get())).collect();
            if c.get() == 0.0
                && let Some(f) = factor_terms(g, &terms)
            {
                return f;
            }
            let cst = g.constant(c.get());
            let mut items = terms;
            items.push((cst, 1.0));
            g.sum(&items)
        }
        Node::Mul(factors) => {
            // A factor whose terms are all negative is negated, the sign moved
            // out: `a·(−b − c)` becomes `−a·(b + c)`.
            let mut sign = 1.0;
            let mut items: Vec<(Id, i32)> = Vec::with_capacity(factors.len());
            for (f, e) in factors.iter() {
                let f = m(f);
                let all_negative = match g.node(f) {
                    Node::Add(c, t) => c.get() <= 0.0 && t.iter().all(|(_, k)| k.get() < 0.0),
                    _ => false,
                };
                if all_negative {
                    items.push((g.neg(f), *e));
                    if e % 2 != 0 {
                        sign = -sign;
                    }
                } else {
                    items.push((f, *e));
                }
            }
            let p = g.product(&items);
            if sign < 0.0 { g.neg(p) } else { p }
        }
        Node::Pow(a, b) => {
            let (a, b) = (m(&a), m(&b));
            g.pow(a, b)
        }
        Node::Func(f, a) => {
            let a = m(&a);
            g.func(f, a)
        }
        Node::Atan2(y, x) => {
            let (y, x) = (m(&y), m(&x));
            g.atan2(y, x)
        }
    }
}

/// The factors of a term with their exponents.
fn factors_of(g: &Graph, t: Id) -> BTreeMap<Id, i32> {
    match g.node(t) {
        Node::Mul(f) => f.iter().copied().collect(),
        _ => BTreeMap::from([(t, 1)]),
    }
}

/// `C·Σ kᵢ·Rᵢ` if every term shares the (positive-power) factors `C`.
fn factor_terms(g: &mut Graph, terms: &[(Id, f64)]) -> Option<Id> {
    if terms.len() < 2 {
        return None;
    }
    let maps: Vec<BTreeMap<Id, i32>> = terms.iter().map(|(t, _)| factors_of(g, *t)).collect();
    let mut common: BTreeMap<Id, i32> = maps[0]
        .iter()
        .filter(|(_, e)| **e > 0)
        .map(|(f, e)| (*f, *e))
        .collect();
    for m in &maps[1..] {
        common.retain(|f, e| match m.get(f) {
            Some(&x) if x > 0 => {
                *e = (*e).min(x);
                true
            }
            _ => false,
        });
    }
    if common.is_empty() {
        return None;
    }
    let mut rest = Vec::with_capacity(terms.len());
    for (m, &(_, k)) in maps.iter().zip(terms) {
        let items: Vec<(Id, i32)> = m
            .iter()
            .map(|(f, e)| (*f, e - common.get(f).copied().unwrap_or(0)))
            .collect();
        rest.push((g.product(&items), k));
    }
    // A magnitude shared by every coefficient goes outside too, as the
    // coefficient of the product: `½·l·(f − m g sin θ)`, so `½·l` is one
    // subexpression wherever it occurs.
    let m = rest[0].1.abs();
    let scale = if rest.iter().all(|(_, k)| k.abs() == m) {
        m
    } else {
        1.0
    };
    if scale != 1.0 {
        rest.iter_mut().for_each(|(_, k)| *k /= scale);
    }
    let inner = g.sum(&rest);
    // The inner sum may itself share factors now (e.g. after Pythagoras).
    let inner = match g.node(inner).clone() {
        Node::Add(c, t) if c.get() == 0.0 => {
            let t: Vec<(Id, f64)> = t.iter().map(|(x, k)| (*x, k.get())).collect();
            factor_terms(g, &t).unwrap_or(inner)
        }
        _ => inner,
    };
    let negative = match g.node(inner) {
        Node::Add(c, t) => c.get() <= 0.0 && t.iter().all(|(_, k)| k.get() < 0.0),
        _ => false,
    };
    let inner = if negative { g.neg(inner) } else { inner };
    let mut items: Vec<(Id, i32)> = common.into_iter().collect();
    items.push((inner, 1));
    let p = g.product(&items);
    let sign = if negative { -1.0 } else { 1.0 };
    Some(g.scale(p, sign * scale))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::expr::{Func, Sym};

    #[test]
    fn pulls_out_common_factors() {
        let mut g = Graph::new();
        let l = g.sym(Sym::Param(0));
        let f = g.sym(Sym::Input(0));
        let th = g.sym(Sym::Coord(0));
        let s = g.func(Func::Sin, th);
        let lf = g.mul(l, f);
        let ls = g.mul(l, s);
        let e = g.sum(&[(lf, 0.5), (ls, -0.5)]);
        let r = factor(&mut g, &[e])[0];
        // ½·l·(f − sin θ)
        let inner = g.sub(f, s);
        let li = g.mul(l, inner);
        assert_eq!(r, g.scale(li, 0.5));
        let env = |x: Sym| match x {
            Sym::Param(_) => 1.3,
            Sym::Input(_) => -0.7,
            _ => 0.4,
        };
        assert!((g.eval(e, &env) - g.eval(r, &env)).abs() < 1e-15);
    }

    #[test]
    fn leaves_sums_without_common_factors() {
        let mut g = Graph::new();
        let x = g.sym(Sym::Coord(0));
        let y = g.sym(Sym::Coord(1));
        let e = g.add(x, y);
        assert_eq!(factor(&mut g, &[e])[0], e);
    }
}
