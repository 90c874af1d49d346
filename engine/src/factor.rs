//! Factoring common factors out of sums before emission.
//!
//! Derivatives come out expanded, as sums of products such as
//! `½·l·f₁ − ½·l·m·g·sin θ₁`; the canonical forms keep them that way so like
//! terms merge. For evaluation the factored form `l·(½·f₁ − ½·m·g·sin θ₁)` is
//! cheaper, so this pass rewrites every sum whose terms all share a
//! non-numeric factor: `Σ kᵢ·C·Rᵢ → C·Σ kᵢ·Rᵢ`, bottom-up, once per node;
//! where no factor is shared by all terms, the one shared by the most is
//! pulled out of those, and so on (`l₀·(sin θ₀·(…) + cos θ₀·(…))`). The
//! rewrite is exact algebra; values change only by rounding.
//!
//! [`distribute_once`] goes the other way, one level, so that terms which
//! cancel only once multiplied out do cancel before factoring.

use std::collections::BTreeMap;

use rustc_hash::FxHashMap as HashMap;

use crate::expr::{Graph, Id, Node};

/// Rewrites `roots` with common factors pulled out of sums. Memoized over
/// the DAG; iterative, so deep expressions cannot overflow the stack.
pub fn factor(g: &mut Graph, roots: &[Id]) -> Vec<Id> {
    let mut memo: HashMap<Id, Id> = HashMap::default();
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
            // Rebuilt terms may be sums themselves (a negated product is
            // `−1·p`): merged first, so their factors are seen.
            let cst = g.constant(c.get());
            let mut items: Vec<(Id, f64)> = terms.iter().map(|(t, k)| (m(t), k.get())).collect();
            items.push((cst, 1.0));
            let merged = g.sum(&items);
            match g.node(merged).clone() {
                Node::Add(c, t) => {
                    let t: Vec<(Id, f64)> = t.iter().map(|(x, k)| (*x, k.get())).collect();
                    let grouped = group(g, &t);
                    let cst = g.constant(c.get());
                    g.sum(&[(grouped, 1.0), (cst, 1.0)])
                }
                _ => merged,
            }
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

/// Distributes the terms of the sum `id` one level: a term `k·C·S`, where
/// `S` is the only sum among its factors (to the first power), becomes the
/// terms `k·C·sᵢ` of `S`; the new terms are not distributed further. Like
/// terms then merge, so contributions that cancel only once multiplied out
/// (the `θ̇ᵢθ̇ⱼ` terms that ∂L/∂q and d/dt ∂L/∂q̇ share, whose sums carry
/// different factors) do cancel. [`factor`] regroups what is left.
pub fn distribute_once(g: &mut Graph, id: Id) -> Id {
    let Node::Add(c, terms) = g.node(id).clone() else {
        return id;
    };
    let mut items: Vec<(Id, f64)> = Vec::with_capacity(terms.len() * 2 + 1);
    items.push((g.constant(c.get()), 1.0));
    for &(t, k) in terms.iter() {
        let k = k.get();
        let Node::Mul(factors) = g.node(t).clone() else {
            items.push((t, k));
            continue;
        };
        let mut sums = factors
            .iter()
            .filter(|(f, _)| matches!(g.node(*f), Node::Add(..)));
        let (Some(&(s, 1)), None) = (sums.next(), sums.next()) else {
            items.push((t, k));
            continue;
        };
        let Node::Add(sc, sterms) = g.node(s).clone() else {
            unreachable!("filtered to sums")
        };
        let rest: Vec<(Id, i32)> = factors.iter().copied().filter(|(f, _)| *f != s).collect();
        let cofactor = g.product(&rest);
        if sc.get() != 0.0 {
            items.push((cofactor, k * sc.get()));
        }
        for &(st, ks) in sterms.iter() {
            let p = g.mul(cofactor, st);
            items.push((p, k * ks.get()));
        }
    }
    g.sum(&items)
}

/// Sums with more terms than this are only factored as a whole: counting
/// and splitting is quadratic in the number of terms.
const MAX_GROUPED_TERMS: usize = 512;

/// `Σ kᵢ·tᵢ`, with factors shared by some of the terms pulled out of them:
/// greedily, the factor common to the most terms first (ties to the lowest
/// id, so the result is deterministic), then the rest likewise. The sum is
/// canonicalized first, so Pythagoras and like terms apply before grouping.
fn group(g: &mut Graph, terms: &[(Id, f64)]) -> Id {
    let merged = g.sum(terms);
    let Node::Add(c, t) = g.node(merged).clone() else {
        return merged;
    };
    let terms: Vec<(Id, f64)> = t.iter().map(|(x, k)| (*x, k.get())).collect();
    let body = if let Some(f) = factor_terms(g, &terms) {
        f
    } else if terms.len() > 2 && terms.len() <= MAX_GROUPED_TERMS {
        let maps: Vec<BTreeMap<Id, i32>> = terms.iter().map(|(t, _)| factors_of(g, *t)).collect();
        let mut count: BTreeMap<Id, usize> = BTreeMap::new();
        for m in &maps {
            for (f, e) in m {
                if *e > 0 {
                    *count.entry(*f).or_insert(0) += 1;
                }
            }
        }
        // The most frequent factor; among equals the lowest id.
        let best = count
            .iter()
            .filter(|(_, n)| **n >= 2)
            .max_by(|a, b| a.1.cmp(b.1).then(b.0.cmp(a.0)))
            .map(|(f, _)| *f);
        match best {
            None => return merged,
            Some(best) => {
                let (with, without): (Vec<_>, Vec<_>) = terms
                    .iter()
                    .zip(&maps)
                    .partition(|(_, m)| m.get(&best).is_some_and(|e| *e > 0));
                let with: Vec<(Id, f64)> = with.into_iter().map(|(t, _)| *t).collect();
                let without: Vec<(Id, f64)> = without.into_iter().map(|(t, _)| *t).collect();
                let a = factor_terms(g, &with).expect("the terms share `best`");
                let b = group(g, &without);
                g.sum(&[(a, 1.0), (b, 1.0)])
            }
        }
    } else {
        return merged;
    };
    let cst = g.constant(c.get());
    g.sum(&[(body, 1.0), (cst, 1.0)])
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
    // The inner sum may itself share factors now (e.g. after Pythagoras).
    let inner = group(g, &rest);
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
