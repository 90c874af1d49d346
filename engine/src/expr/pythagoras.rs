//! The Pythagorean identity in sums: `k·A·cos²u + k·A·sin²u` becomes `k·A`.
//!
//! [`Graph::sum`] calls [`Graph::pythagoras`] on every sum it builds, so the
//! search must cost next to nothing on sums without such a pair (almost all of
//! them) and stay near-linear on the long sums of a many-link chain. Every
//! product keeps two hashes of its factor list ([`MulInfo`]), from which the
//! partner `A·sin²u` of a term `A·cos²u` is one probe away; a sum's products
//! are grouped by the hash that cannot tell the two apart ([`PairSearch`]),
//! and after a replacement only the groups it touched are searched again.
//! Pairs are replaced in the order a rescan of the whole sum would find them,
//! so the result does not depend on the hashes.

use std::collections::BTreeMap;
use std::collections::btree_map::Entry;

use rustc_hash::FxHashMap;

use super::{Func, Graph, Id, Node};

/// Terms `k·A·cos²u` and `k·A·sin²u` of one sum.
struct PythagoreanPair {
    cos_term: Id,
    sin_term: Id,
    /// The factors of `A`.
    rest: Vec<(Id, i32)>,
    k: f64,
}

/// Hashes of a product's factor list, kept for every `Mul` node so that the
/// search for `k·A·cos²u + k·A·sin²u` costs no more than a probe per term.
///
/// Both are sums over the factors (wrapping), so changing one factor's
/// exponent moves them by a known amount:
///
/// - `lin` is `Σ e·R(f)`: equal factor lists have equal `lin`, and the partner
///   `A·sin²u` of `A·cos²u` has `lin − 2·R(cos u) + 2·R(sin u)`;
/// - `norm` counts `cos u` and `sin u` as one factor of `u` (their total
///   exponent, and whether the exponent of `cos u` is odd), so both terms of
///   a pair have the same `norm`: terms of different `norm` never pair.
///
/// Hashes only filter; every match is checked on the factors themselves.
#[derive(Debug, Clone, Copy)]
pub(super) struct MulInfo {
    lin: u64,
    norm: u64,
    /// Some factor is `cos u` with exponent ≥ 2.
    cos_sq: bool,
}

/// `splitmix64`'s finalizer: a bijection that scatters ids over 64 bits.
fn scatter(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// `R(f)` of [`MulInfo::lin`] (and of non-trigonometric factors in `norm`).
fn factor_hash(f: Id) -> u64 {
    scatter(u64::from(f.0))
}

/// The hash of the argument `u` of `sin u` and `cos u` in [`MulInfo::norm`].
fn trig_hash(u: Id) -> u64 {
    scatter(u64::from(u.0) ^ 0x5bd1_e995_0000_0000)
}

/// The hash of an odd exponent of `cos u` in [`MulInfo::norm`].
fn parity_hash(u: Id) -> u64 {
    scatter(u64::from(u.0) ^ 0xc2b2_ae35_0000_0000)
}

/// An exponent as a wrapping multiplier.
fn wide(e: i32) -> u64 {
    i64::from(e) as u64
}

/// `factors` (sorted by id) with `d` added to the exponent of `f`, factors
/// of exponent zero dropped.
fn with_exponent_added(factors: &[(Id, i32)], f: Id, d: i32) -> Vec<(Id, i32)> {
    let mut out = Vec::with_capacity(factors.len() + 1);
    let mut placed = false;
    for &(g, e) in factors {
        if !placed && g >= f {
            placed = true;
            if g == f {
                if e + d != 0 {
                    out.push((g, e + d));
                }
                continue;
            }
            out.push((f, d));
        }
        out.push((g, e));
    }
    if !placed {
        out.push((f, d));
    }
    out
}

/// The state of [`Graph::pythagoras`] over one sum: its products grouped by
/// `norm` and indexed by `lin`, and the first pair of every group, so that a
/// replacement only searches the groups it changed again.
struct PairSearch {
    /// `norm` → the products of the sum with it, ascending.
    groups: FxHashMap<u64, Vec<Id>>,
    /// `lin` → the products of the sum with it.
    by_lin: FxHashMap<u64, Vec<Id>>,
    /// The first pair of each group, by (cos term, position of `cos u`).
    firsts: BTreeMap<(Id, usize), u64>,
    /// `norm` → that group's first pair and its key in `firsts`.
    first_of: FxHashMap<u64, ((Id, usize), PythagoreanPair)>,
}

impl PairSearch {
    fn new(g: &Graph, acc: &BTreeMap<Id, f64>) -> PairSearch {
        let mut search = PairSearch {
            groups: FxHashMap::default(),
            by_lin: FxHashMap::default(),
            firsts: BTreeMap::new(),
            first_of: FxHashMap::default(),
        };
        for &t in acc.keys() {
            if let Some(info) = g.mul_info(t) {
                search.groups.entry(info.norm).or_default().push(t);
                search.by_lin.entry(info.lin).or_default().push(t);
            }
        }
        // Sorted, so that nothing depends on the order of a hash map.
        let mut norms: Vec<u64> = search
            .groups
            .iter()
            .filter(|(_, members)| members.len() >= 2)
            .map(|(&n, _)| n)
            .collect();
        norms.sort_unstable();
        for norm in norms {
            search.research(g, acc, norm);
        }
        search
    }

    /// Finds the first pair of group `norm` again.
    fn research(&mut self, g: &Graph, acc: &BTreeMap<Id, f64>, norm: u64) {
        if let Some((key, _)) = self.first_of.remove(&norm) {
            self.firsts.remove(&key);
        }
        let Some(group) = self.groups.get(&norm) else {
            return;
        };
        if group.len() < 2 {
            return;
        }
        if let Some((pos, pair)) = g.first_pair_in(group, acc, &self.by_lin) {
            let key = (pair.cos_term, pos);
            self.firsts.insert(key, norm);
            self.first_of.insert(norm, (key, pair));
        }
    }

    /// Takes the first pair of the whole sum.
    fn pop_first(&mut self) -> Option<PythagoreanPair> {
        let (_, norm) = self.firsts.pop_first()?;
        self.first_of.remove(&norm).map(|(_, pair)| pair)
    }

    /// After the coefficients of `changed` terms (with whether each was in
    /// the sum before) changed: regroups them and searches their groups again.
    fn update(&mut self, g: &Graph, acc: &BTreeMap<Id, f64>, changed: &[(Id, bool)]) {
        let mut dirty: Vec<u64> = Vec::new();
        for &(t, before) in changed {
            let Some(info) = g.mul_info(t) else {
                continue;
            };
            let after = acc.contains_key(&t);
            if before && !after {
                remove_id(&mut self.groups, info.norm, t);
                remove_id(&mut self.by_lin, info.lin, t);
            } else if !before && after {
                let group = self.groups.entry(info.norm).or_default();
                if let Err(i) = group.binary_search(&t) {
                    group.insert(i, t);
                }
                let same = self.by_lin.entry(info.lin).or_default();
                if !same.contains(&t) {
                    same.push(t);
                }
            }
            dirty.push(info.norm);
        }
        dirty.sort_unstable();
        dirty.dedup();
        for norm in dirty {
            self.research(g, acc, norm);
        }
    }
}

/// Removes `t` from the list under `key`, and the list once empty.
fn remove_id(map: &mut FxHashMap<u64, Vec<Id>>, key: u64, t: Id) {
    if let Some(list) = map.get_mut(&key) {
        list.retain(|&x| x != t);
        if list.is_empty() {
            map.remove(&key);
        }
    }
}

/// The [`MulInfo`] of every `Mul` node of a graph, by node id.
#[derive(Debug, Clone, Default)]
pub(super) struct MulInfos {
    /// For each node, its index into `infos`, or [`MulInfos::NOT_MUL`].
    index: Vec<u32>,
    /// The [`MulInfo`] of each `Mul` node, in creation order.
    infos: Vec<MulInfo>,
}

impl MulInfos {
    /// Index into `infos` of a node that is no product.
    const NOT_MUL: u32 = u32::MAX;

    /// Records the next node: `Some` for a product, with its hashes.
    pub(super) fn push(&mut self, info: Option<MulInfo>) {
        let i = match info {
            Some(info) => {
                self.infos.push(info);
                u32::try_from(self.infos.len() - 1).expect("fewer products than nodes")
            }
            None => Self::NOT_MUL,
        };
        self.index.push(i);
    }

    fn get(&self, id: Id) -> Option<MulInfo> {
        match self.index[id.0 as usize] {
            Self::NOT_MUL => None,
            i => Some(self.infos[i as usize]),
        }
    }
}

impl Graph {
    /// The hashes of a factor list, for [`Graph::intern`].
    pub(super) fn mul_info_of(&self, factors: &[(Id, i32)]) -> MulInfo {
        let mut info = MulInfo {
            lin: 0,
            norm: 0,
            cos_sq: false,
        };
        for &(f, e) in factors {
            let rf = factor_hash(f).wrapping_mul(wide(e));
            info.lin = info.lin.wrapping_add(rf);
            let n = match *self.node(f) {
                Node::Func(Func::Cos, u) => {
                    info.cos_sq |= e >= 2;
                    let odd = if e & 1 == 1 { parity_hash(u) } else { 0 };
                    trig_hash(u).wrapping_mul(wide(e)).wrapping_add(odd)
                }
                Node::Func(Func::Sin, u) => trig_hash(u).wrapping_mul(wide(e)),
                _ => rf,
            };
            info.norm = info.norm.wrapping_add(n);
        }
        info
    }

    /// The [`MulInfo`] of a `Mul` node.
    fn mul_info(&self, id: Id) -> Option<MulInfo> {
        self.mul_infos.get(id)
    }

    /// Replaces pairs `k·A·cos²u + k·A·sin²u` by `k·A`, until none is left.
    /// Returns the constant that such replacements produced (`k` where `A = 1`).
    ///
    /// Pairs are replaced one at a time, always the first in term order (then
    /// in the order of the `cos` factors of that term), as a rescan of the
    /// whole sum after every replacement would find them; only the terms that
    /// could pair are looked at.
    pub(super) fn pythagoras(&mut self, acc: &mut BTreeMap<Id, f64>) -> f64 {
        // Both terms of a pair have the same `norm`, and one has a factor
        // cos²u: most sums have no such two terms, and are done here.
        let mut norms: Vec<u64> = acc
            .keys()
            .filter_map(|&t| self.mul_info(t))
            .filter(|i| i.cos_sq)
            .map(|i| i.norm)
            .collect();
        if norms.is_empty() {
            return 0.0;
        }
        norms.sort_unstable();
        norms.dedup();
        let mut members = vec![0u32; norms.len()];
        let mut live = false;
        for &t in acc.keys() {
            if let Some(info) = self.mul_info(t)
                && let Ok(i) = norms.binary_search(&info.norm)
            {
                members[i] += 1;
                if members[i] >= 2 {
                    live = true;
                    break;
                }
            }
        }
        if !live {
            return 0.0;
        }
        let mut search = PairSearch::new(self, acc);
        let mut constant = 0.0;
        while let Some(PythagoreanPair {
            cos_term,
            sin_term,
            rest,
            k,
        }) = search.pop_first()
        {
            let r = self.product(&rest);
            // The terms whose coefficient changes, with their presence before.
            let mut changed: Vec<(Id, bool)> = vec![(cos_term, true), (sin_term, true)];
            acc.remove(&cos_term);
            acc.remove(&sin_term);
            let mut add = |acc: &mut BTreeMap<Id, f64>, t: Id, kt: f64| {
                let entry = acc.entry(t);
                changed.push((t, matches!(entry, Entry::Occupied(_))));
                *entry.or_insert(0.0) += kt;
            };
            match self.node(r).clone() {
                Node::Const(c) => constant += k * c.get(),
                Node::Add(c, terms) => {
                    constant += k * c.get();
                    for &(t, kt) in terms.iter() {
                        add(acc, t, k * kt.get());
                    }
                }
                _ => add(acc, r, k),
            }
            // Only the changed terms can have become zero.
            for &(t, _) in &changed {
                if acc.get(&t) == Some(&0.0) {
                    acc.remove(&t);
                }
            }
            search.update(self, acc, &changed);
        }
        constant
    }

    /// The first pair `k·A·cos²u + k·A·sin²u` whose cos term is in `group`
    /// (ascending ids, all terms of `acc` of one `norm`), with the position of
    /// its `cos u` factor. Only looks nodes up, never creates them.
    fn first_pair_in(
        &self,
        group: &[Id],
        acc: &BTreeMap<Id, f64>,
        by_lin: &FxHashMap<u64, Vec<Id>>,
    ) -> Option<(usize, PythagoreanPair)> {
        for &term in group {
            let Some(info) = self.mul_info(term).filter(|i| i.cos_sq) else {
                continue;
            };
            let Node::Mul(factors) = self.node(term) else {
                continue;
            };
            let k = acc[&term];
            for (pos, &(f, e)) in factors.iter().enumerate() {
                let Node::Func(Func::Cos, u) = *self.node(f) else {
                    continue;
                };
                if e < 2 {
                    continue;
                }
                let Some(sin_u) = self.lookup(&Node::Func(Func::Sin, u)) else {
                    continue;
                };
                let lin = info
                    .lin
                    .wrapping_sub(factor_hash(f).wrapping_mul(2))
                    .wrapping_add(factor_hash(sin_u).wrapping_mul(2));
                let Some(candidates) = by_lin.get(&lin) else {
                    continue;
                };
                for &s in candidates {
                    if acc.get(&s) != Some(&k) {
                        continue;
                    }
                    let Node::Mul(sibling) = self.node(s) else {
                        continue;
                    };
                    let rest = with_exponent_added(factors, f, -2);
                    if sibling[..] == with_exponent_added(&rest, sin_u, 2)[..] {
                        return Some((
                            pos,
                            PythagoreanPair {
                                cos_term: term,
                                sin_term: s,
                                rest,
                                k,
                            },
                        ));
                    }
                }
            }
        }
        None
    }
}
