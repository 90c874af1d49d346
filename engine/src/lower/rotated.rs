//! Rotated vectors kept structured: a vector built from rotations is known
//! beside its entries as Σₖ Rₖ vₖ, each Rₖ a chain of rotation factors (the
//! `rot_*` calls and constant rotations it is a product of) with its body
//! angular velocity. Dot products, norms and time derivatives of such
//! vectors are then formed in the frames they were written in instead of
//! from their space-axis entries:
//!
//! - `(R u)·(R w) = u·w`, and `(P A u)·(P B w) = (A u)·(B w)` for chains
//!   with a common prefix P (RᵀR = I, so `|R v|² = |v|²`);
//! - `d/dt (R v) = R (ω_b × v + v̇)`, ω_b the body angular velocity of R,
//!   so `ṗ` of `p = p₀ + R r` is `ṗ₀ + R (ω_b × r)`;
//! - a rotation applied to a rotated vector extends its chains, with
//!   ω_b(R S) = Sᵀ ω_b(R) + ω_b(S).
//!
//! The structure is a side table keyed by a vector's entries (nodes are
//! hash-consed, so equal entries are the same value whichever way they were
//! built); it is only ever looked up, never iterated, so expansion stays
//! deterministic. Vectors that no rotation took part in never get an entry,
//! so systems without rotations lower exactly as before.

use std::collections::HashMap;

use super::Lowerer;
use super::matrix::Matrix;
use crate::expr::Id;

/// The most terms a side of a dot product may have to be expanded pair by
/// pair; past it the dot is formed entry by entry (measured on the 3D
/// examples and the URDF robots, see BENCHMARKS.md).
const PAIRWISE_TERMS: usize = 2;

/// One rotation factor, its entries row-major.
pub(super) type Factor = [Id; 9];

/// The transpose of a factor.
pub(super) fn transpose_factor(f: &Factor) -> Factor {
    [f[0], f[3], f[6], f[1], f[4], f[7], f[2], f[5], f[8]]
}

/// The chain of R₁R₂ from those of R₁ and R₂, with adjacent F Fᵀ dropped.
pub(super) fn concat(a: &[Factor], b: &[Factor]) -> Vec<Factor> {
    let mut out = a.to_vec();
    for f in b {
        if out.last().is_some_and(|l| transpose_factor(l) == *f) {
            out.pop();
        } else {
            out.push(*f);
        }
    }
    out
}

/// One term R v of a rotated vector.
#[derive(Debug, Clone, PartialEq)]
struct Term {
    /// R as the product of these factors, left to right; empty for I.
    chain: Vec<Factor>,
    /// ω_b of R (`None` for I, whose ω is zero).
    body: Option<[Id; 3]>,
    /// v, in R's axes.
    local: Vec<Id>,
}

/// A vector as Σₖ Rₖ vₖ.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Rotated {
    terms: Vec<Term>,
}

/// The most rotation factors the side table holds, summed over the chains
/// of every term it records: 2·10⁶ (72 MB of factors). A body k links down
/// a serial chain has a position of k terms whose chains are 1 … k long,
/// so the table grows as N³: a 2,000-link URDF chain reached 5.7 GB before
/// the node budget stopped it. Past this bound vectors are no longer
/// recorded (they lower entry by entry, as vectors no rotation took part
/// in), so the table's memory is bounded and the node budget bounds the
/// rest; every system of the examples and tests stays far below it.
pub const MAX_ROTATED_FACTORS: usize = 2_000_000;

/// The side table: structures of the vectors lowered so far, by entries.
#[derive(Debug, Default)]
pub struct RotatedVectors {
    known: HashMap<Vec<Id>, Rotated>,
    /// Σ of the chain lengths of the terms in `known`.
    factors: usize,
}

impl Lowerer<'_> {
    /// The structure of `v`, or `v` as the one term I v.
    fn structure_or_plain(&self, v: &[Id]) -> Rotated {
        self.rotated
            .known
            .get(v)
            .cloned()
            .unwrap_or_else(|| Rotated {
                terms: vec![Term {
                    chain: Vec::new(),
                    body: None,
                    local: v.to_vec(),
                }],
            })
    }

    fn is_rotated(&self, v: &[Id]) -> bool {
        self.rotated.known.contains_key(v)
    }

    /// Records that `entries` is `s`.
    fn note(&mut self, entries: &[Id], s: Rotated) {
        if s.terms.iter().any(|t| !t.chain.is_empty()) {
            let factors: usize = s.terms.iter().map(|t| t.chain.len()).sum();
            if self.rotated.factors + factors > MAX_ROTATED_FACTORS {
                return;
            }
            if let Some(old) = self.rotated.known.insert(entries.to_vec(), s) {
                self.rotated.factors -= old.terms.iter().map(|t| t.chain.len()).sum::<usize>();
            }
            self.rotated.factors += factors;
        }
    }

    /// `s` without its terms R 0.
    fn nonzero(&self, mut s: Rotated) -> Rotated {
        s.terms
            .retain(|t| !t.local.iter().all(|&x| self.g.is_zero(x)));
        s
    }

    fn zero_const(&mut self) -> Id {
        self.g.constant(0.0)
    }

    /// `F v` of one factor.
    fn apply_factor(&mut self, f: &Factor, v: &[Id]) -> Vec<Id> {
        (0..3)
            .map(|i| {
                let terms: Vec<(Id, f64)> = (0..3)
                    .map(|k| (self.g.mul(f[i * 3 + k], v[k]), 1.0))
                    .collect();
                self.g.sum(&terms)
            })
            .collect()
    }

    /// `R v` for R the product of `chain`, factor by factor from the right.
    pub(super) fn apply_chain(&mut self, chain: &[Factor], v: &[Id]) -> Vec<Id> {
        let mut v = v.to_vec();
        for f in chain.iter().rev() {
            v = self.apply_factor(f, &v);
        }
        v
    }

    /// `Rᵀ v` for R the product of `chain`.
    pub(super) fn apply_chain_t(&mut self, chain: &[Factor], v: &[Id]) -> Vec<Id> {
        let mut v = v.to_vec();
        for f in chain {
            let t = transpose_factor(f);
            v = self.apply_factor(&t, &v);
        }
        v
    }

    /// `a × b` of two 3-vectors of ids.
    pub(super) fn cross3(&mut self, a: &[Id], b: &[Id]) -> Vec<Id> {
        [(1, 2), (2, 0), (0, 1)]
            .iter()
            .map(|&(i, j)| {
                let x = self.g.mul(a[i], b[j]);
                let y = self.g.mul(a[j], b[i]);
                self.g.sub(x, y)
            })
            .collect()
    }

    fn add_vec(&mut self, a: &[Id], b: &[Id], k: f64) -> Vec<Id> {
        a.iter()
            .zip(b)
            .map(|(&x, &y)| self.g.sum(&[(x, 1.0), (y, k)]))
            .collect()
    }

    /// Σ of two structures, `a + k b`, terms of equal chains merged.
    fn combine(&mut self, a: Rotated, b: Rotated, k: f64) -> Rotated {
        let mut terms = a.terms;
        for t in b.terms {
            let local: Vec<Id> = if k == 1.0 {
                t.local.clone()
            } else {
                t.local.iter().map(|&x| self.g.scale(x, k)).collect()
            };
            if let Some(s) = terms.iter_mut().position(|s| s.chain == t.chain) {
                let sum = self.add_vec(&terms[s].local.clone(), &local, 1.0);
                terms[s].local = sum;
            } else {
                terms.push(Term { local, ..t });
            }
        }
        Rotated { terms }
    }

    /// The structure of `l op r` for vectors and scalars, if a rotated
    /// vector is an operand; `op` is one of `+ - * /`.
    pub(super) fn rotated_binary(
        &mut self,
        op: &str,
        l: &super::Value,
        r: &super::Value,
    ) -> Option<Rotated> {
        use super::Value::{Scalar, Vector};
        match (op, l, r) {
            ("+" | "-", Vector(a), Vector(b)) if a.len() == b.len() => {
                if !self.is_rotated(a) && !self.is_rotated(b) {
                    return None;
                }
                let (sa, sb) = (self.structure_or_plain(a), self.structure_or_plain(b));
                Some(self.combine(sa, sb, if op == "+" { 1.0 } else { -1.0 }))
            }
            ("*", Scalar(k), Vector(v)) | ("*", Vector(v), Scalar(k)) => {
                let mut s = self.rotated.known.get(v)?.clone();
                for t in &mut s.terms {
                    t.local = t.local.iter().map(|&x| self.g.mul(*k, x)).collect();
                }
                Some(s)
            }
            ("/", Vector(v), Scalar(k)) if !self.g.is_zero(*k) => {
                let mut s = self.rotated.known.get(v)?.clone();
                for t in &mut s.terms {
                    t.local = t.local.iter().map(|&x| self.g.div(x, *k)).collect();
                }
                Some(s)
            }
            _ => None,
        }
    }

    /// Records the structure of a binary result (see [`Self::rotated_binary`]).
    pub(super) fn note_rotated(&mut self, s: Option<Rotated>, v: &super::Value) {
        if let (Some(s), super::Value::Vector(e)) = (s, v) {
            self.note(e, s);
        }
    }

    /// Records `-v` for `v` given.
    pub(super) fn note_rotated_neg(&mut self, v: &[Id], neg: &[Id]) {
        if let Some(s) = self.rotated.known.get(v) {
            let mut s = s.clone();
            for t in &mut s.terms {
                t.local = t.local.iter().map(|&x| self.g.neg(x)).collect();
            }
            self.note(neg, s);
        }
    }

    /// `R v` for a matrix R with a chain (a rotation) and a 3-vector v: its
    /// entries (factor by factor), recorded with their structure.
    pub(super) fn rotate(&mut self, a: &Matrix, v: &[Id]) -> Option<Vec<Id>> {
        let f = a.frame.as_ref()?;
        if v.len() != 3 || f.chain.is_empty() {
            return None;
        }
        let s = self.structure_or_plain(v);
        let mut terms: Vec<Term> = Vec::with_capacity(s.terms.len());
        for t in s.terms {
            // ω_b(R S) = Sᵀ ω_b(R) + ω_b(S).
            let st_w = self.apply_chain_t(&t.chain, &f.body);
            let body = match t.body {
                Some(w) => self.add_vec(&st_w, &w, 1.0),
                None => st_w,
            };
            let chain = concat(&f.chain, &t.chain);
            terms.push(Term {
                chain,
                body: Some([body[0], body[1], body[2]]),
                local: t.local,
            });
        }
        let s = Rotated { terms };
        // Entries from R's own (as before for a plain v), so the entries
        // of positions stay those of the entrywise lowering.
        let entries = if self.is_rotated(v) {
            self.entries_of(&s)
        } else {
            self.mat_vec_pub(a, v)
        };
        self.note(&entries, s);
        Some(entries)
    }

    /// The space-axis entries of Σₖ Rₖ vₖ.
    fn entries_of(&mut self, s: &Rotated) -> Vec<Id> {
        let mut acc: Option<Vec<Id>> = None;
        for t in &s.terms {
            let e = self.apply_chain(&t.chain, &t.local);
            acc = Some(match acc {
                None => e,
                Some(a) => self.add_vec(&a, &e, 1.0),
            });
        }
        acc.expect("a rotated vector has a term")
    }

    /// `dt(v)` of a rotated vector: Σₖ Rₖ (ω_b,ₖ × vₖ + v̇ₖ), recorded; `None`
    /// if `v` has no structure. `dt_local` differentiates a local vector
    /// (with the errors of `dt`).
    pub(super) fn dt_rotated<F>(
        &mut self,
        v: &[Id],
        mut dt_local: F,
    ) -> Option<syn::Result<Vec<Id>>>
    where
        F: FnMut(&mut Self, &[Id]) -> syn::Result<Vec<Id>>,
    {
        let s = self.rotated.known.get(v)?.clone();
        let mut terms = Vec::with_capacity(s.terms.len());
        for t in s.terms {
            let d = match dt_local(self, &t.local) {
                Ok(d) => d,
                Err(e) => return Some(Err(e)),
            };
            let local = match &t.body {
                Some(w) => {
                    let wx = self.cross3(w, &t.local);
                    self.add_vec(&wx, &d, 1.0)
                }
                None => d,
            };
            terms.push(Term { local, ..t });
        }
        let s = Rotated { terms };
        // The entries: dt of the entries, as for any vector.
        let entries = match dt_local(self, v) {
            Ok(d) => d,
            Err(e) => return Some(Err(e)),
        };
        self.note(&entries, s);
        Some(Ok(entries))
    }

    /// `Σₖ Rₖ f(vₖ)` of a rotated vector, recorded, its entries `f(v)`, for
    /// an `f` that commutes with the rotations (a derivative by a velocity,
    /// which no rotation depends on); `None` if `v` has no structure.
    pub(super) fn map_rotated<F>(&mut self, v: &[Id], mut f: F) -> Option<Vec<Id>>
    where
        F: FnMut(&mut Self, &[Id]) -> Vec<Id>,
    {
        let s = self.rotated.known.get(v)?.clone();
        let terms = s
            .terms
            .into_iter()
            .map(|t| Term {
                local: f(self, &t.local),
                ..t
            })
            .collect();
        let entries = f(self, v);
        self.note(&entries, Rotated { terms });
        Some(entries)
    }

    /// `a·b` when either is a rotated vector with at most
    /// [`PAIRWISE_TERMS`] terms a side: Σ over pairs of terms of (A u)·(B w),
    /// the chains' common prefix dropped (RᵀR = I) and, when one chain is a
    /// prefix of the other, the shorter side taken into the longer's axes.
    /// `None` (the dot entry by entry) otherwise.
    pub(super) fn dot_rotated(&mut self, a: &[Id], b: &[Id]) -> Option<Id> {
        if a.len() != b.len() || (!self.is_rotated(a) && !self.is_rotated(b)) {
            return None;
        }
        let (sa, sb) = (self.structure_or_plain(a), self.structure_or_plain(b));
        let (sa, sb) = (self.nonzero(sa), self.nonzero(sb));
        if sa.terms.is_empty() || sb.terms.is_empty() {
            return Some(self.zero_const());
        }
        if sa.terms.len().max(sb.terms.len()) > PAIRWISE_TERMS {
            // A body far down a serial chain: entry by entry (measured:
            // fewer operations on the URDF arms than pairs or a common
            // frame).
            return None;
        }
        let mut sum: Vec<(Id, f64)> = Vec::new();
        for ta in &sa.terms {
            for tb in &sb.terms {
                let p = ta
                    .chain
                    .iter()
                    .zip(&tb.chain)
                    .take_while(|(x, y)| x == y)
                    .count();
                let (ra, rb) = (&ta.chain[p..], &tb.chain[p..]);
                let (u, w) = if ra.is_empty() {
                    (self.apply_chain_t(rb, &ta.local), tb.local.clone())
                } else if rb.is_empty() {
                    (ta.local.clone(), self.apply_chain_t(ra, &tb.local))
                } else {
                    (
                        self.apply_chain(ra, &ta.local),
                        self.apply_chain(rb, &tb.local),
                    )
                };
                for (&x, &y) in u.iter().zip(&w) {
                    sum.push((self.g.mul(x, y), 1.0));
                }
            }
        }
        Some(self.g.sum(&sum))
    }
}
