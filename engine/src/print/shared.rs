//! Which subexpressions print under a name (`c₁ = …`), chosen once for all
//! the expressions of a system so that text, LaTeX and the per-entry texts
//! agree on what `c₃` means.
//!
//! An expression whose tree has at most [`LONG_ROOT_NODES`] nodes prints
//! inline in full, as derived. In the longer ones, a subexpression gets a
//! name when they use it more than once and its tree (a name counting as
//! one node) has at least [`SHARE_MIN_NODES`] nodes, or when written out it
//! would nest deeper than [`MAX_INLINE_DEPTH`]. Nodes are decided children
//! first, so a repeated subexpression is written out once, and the printed
//! text grows with the DAG's edges, not with its tree, whatever the size.
//! Names are numbered in the order a reader meets them (the expressions in
//! order, each depth-first), so every definition uses only names with
//! smaller numbers.

use std::ops::Range;

use rustc_hash::{FxHashMap, FxHashSet};

use super::Names;
use super::latex::{base_letter, latex_name};
use crate::expr::{Graph, Id, Node};

/// Smallest subexpression, in nodes of its tree written out (a name
/// counting as one), worth a name when it is used more than once:
/// `l1*theta1_dot^2*sin(theta1) + l2*theta2_dot^2*sin(theta2)` is 11, a
/// product `l[3]*theta_dot[3]*cos(theta[3])` 5. Counting nodes, not
/// characters, gives `theta[3]` and `theta[13]` the same treatment.
pub const SHARE_MIN_NODES: usize = 8;

/// Largest expression, in nodes of its tree written out, printed inline in
/// full without names. The brick-rod's longest, T, has 45, and every
/// declaration of the workspace's models, examples and tests stays within
/// it (they print as derived); the 3-link pendulum's `f[0]` is past it.
pub const LONG_ROOT_NODES: usize = 60;

/// Deepest nesting printed inline; a deeper subexpression gets a name, which
/// also bounds the printer's recursion.
pub const MAX_INLINE_DEPTH: u32 = 40;

/// Letters tried, in order, for the names; the first that no symbol of the
/// system is written with is taken.
const LETTERS: [char; 8] = ['c', 'k', 'w', 'z', 'h', 'a', 'b', 'd'];

/// The named subexpressions of a set of expressions.
#[derive(Debug, Clone)]
pub struct Shared {
    /// Number (0-based) of each named node.
    number: FxHashMap<Id, usize>,
    /// The named nodes by number.
    defs: Vec<Id>,
    /// The numbers each root introduces: the names it is the first to use.
    introduced: Vec<Range<usize>>,
    /// The roots short enough to print inline in full.
    short: FxHashSet<Id>,
    /// The letter of the names: `c` in `c₁`, `c_{1}`.
    letter: Letter,
}

/// How the names are spelled.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Letter {
    /// `c₁` and `c_{1}`.
    Plain(char),
    /// `c₁` and `\mathsf{c}_{1}`: every plain letter is some symbol's, and
    /// no symbol is written in sans-serif.
    SansSerif,
}

impl Shared {
    /// No names: every expression printed inline in full.
    pub fn none() -> Shared {
        Shared {
            number: FxHashMap::default(),
            defs: Vec::new(),
            introduced: Vec::new(),
            short: FxHashSet::default(),
            letter: Letter::Plain('c'),
        }
    }

    /// Chooses the names for printing `roots` in this order (a root listed
    /// twice counts as two uses).
    pub fn choose(g: &Graph, names: &Names, roots: &[Id]) -> Shared {
        // The size of every root written out in full, children first (ids
        // ascend in topological order).
        let all = g.reachable(roots);
        let mut pos = vec![u32::MAX; all.last().map_or(0, |id| id.0 as usize + 1)];
        for (p, id) in all.iter().enumerate() {
            pos[id.0 as usize] = p as u32;
        }
        let at = |id: Id| pos[id.0 as usize] as usize;
        let mut full = vec![0usize; all.len()];
        for (p, &id) in all.iter().enumerate() {
            let mut n = 1usize;
            g.for_each_child(id, |c| n = n.saturating_add(full[at(c)]));
            full[p] = n;
        }
        let long: Vec<Id> = roots
            .iter()
            .copied()
            .filter(|&r| full[at(r)] > LONG_ROOT_NODES)
            .collect();
        if std::env::var_os("PRINT_DEBUG").is_some() {
            eprintln!(
                "roots {:?}",
                roots.iter().map(|&r| full[at(r)]).collect::<Vec<_>>()
            );
        }
        // Uses of each node where the long roots print it.
        let reach = g.reachable(&long);
        let mut pos = vec![u32::MAX; reach.last().map_or(0, |id| id.0 as usize + 1)];
        for (p, id) in reach.iter().enumerate() {
            pos[id.0 as usize] = p as u32;
        }
        let at = |id: Id| pos[id.0 as usize] as usize;
        let mut uses = vec![0u32; reach.len()];
        for &id in &reach {
            g.for_each_child(id, |c| uses[at(c)] += 1);
        }
        for &r in &long {
            uses[at(r)] += 1;
        }
        let mut named = vec![false; reach.len()];
        let mut size = vec![0usize; reach.len()];
        let mut depth = vec![0u32; reach.len()];
        for (p, &id) in reach.iter().enumerate() {
            let leaf = matches!(g.node(id), Node::Const(_) | Node::Sym(_));
            let (mut n, mut d) = (1usize, 0);
            g.for_each_child(id, |c| {
                let q = at(c);
                let (cn, cd) = if named[q] {
                    (1, 1)
                } else {
                    (size[q], depth[q])
                };
                n = n.saturating_add(cn);
                d = d.max(cd);
            });
            size[p] = n;
            depth[p] = d + 1;
            named[p] =
                !leaf && ((uses[p] >= 2 && n >= SHARE_MIN_NODES) || depth[p] > MAX_INLINE_DEPTH);
        }
        // Number the names depth-first from each long root, children first.
        let mut number = FxHashMap::default();
        let mut defs = Vec::new();
        let mut introduced = Vec::with_capacity(roots.len());
        let mut visited = vec![false; reach.len()];
        let mut stack = Vec::new();
        for &r in roots {
            let start = defs.len();
            if full[pos_in(&all, r)] > LONG_ROOT_NODES {
                stack.push((r, false));
            }
            while let Some((id, done)) = stack.pop() {
                let p = at(id);
                if done {
                    if named[p] {
                        number.insert(id, defs.len());
                        defs.push(id);
                    }
                    continue;
                }
                if std::mem::replace(&mut visited[p], true) {
                    continue;
                }
                stack.push((id, true));
                let first = stack.len();
                for_each_printed_child(g, id, |c| stack.push((c, false)));
                stack[first..].reverse();
            }
            introduced.push(start..defs.len());
        }
        let short = roots
            .iter()
            .copied()
            .filter(|&r| full[pos_in(&all, r)] <= LONG_ROOT_NODES)
            .collect();
        Shared {
            number,
            defs,
            introduced,
            short,
            letter: letter_for(names),
        }
    }

    /// True if `id` is one of the roots short enough to print inline in full,
    /// without names.
    pub fn is_short(&self, id: Id) -> bool {
        self.short.contains(&id)
    }

    /// Number of names.
    pub fn len(&self) -> usize {
        self.defs.len()
    }

    /// True if every expression prints inline.
    pub fn is_empty(&self) -> bool {
        self.defs.is_empty()
    }

    /// The node named by number `k` (0-based; printed `c_{k+1}`).
    pub fn def(&self, k: usize) -> Id {
        self.defs[k]
    }

    /// The number of a named node.
    pub fn number(&self, id: Id) -> Option<usize> {
        self.number.get(&id).copied()
    }

    /// The numbers of the names that root `r` (by its position in the roots
    /// given to [`Shared::choose`]) is the first to use, in dependency order.
    pub fn introduced_by(&self, r: usize) -> Range<usize> {
        self.introduced.get(r).cloned().unwrap_or(0..0)
    }

    /// The numbers of every name `root` uses, directly or through other
    /// names, ascending (which is dependency order). `root` itself prints
    /// written out, so its own name is not among them; a short root uses
    /// none.
    pub fn used_by(&self, g: &Graph, root: Id) -> Vec<usize> {
        if self.is_short(root) || self.is_empty() {
            return Vec::new();
        }
        let mut seen = FxHashSet::default();
        let mut used = Vec::new();
        let mut stack = Vec::new();
        g.for_each_child(root, |c| stack.push(c));
        while let Some(id) = stack.pop() {
            if !seen.insert(id) {
                continue;
            }
            if let Some(k) = self.number(id) {
                used.push(k);
            }
            g.for_each_child(id, |c| stack.push(c));
        }
        used.sort_unstable();
        used
    }

    /// The name numbered `k` as plain text: `c₁`.
    pub fn text_name(&self, k: usize) -> String {
        let letter = match self.letter {
            Letter::Plain(c) => c,
            Letter::SansSerif => 'c',
        };
        let mut s = String::from(letter);
        for d in (k + 1).to_string().chars() {
            let digit = d.to_digit(10).expect("a decimal digit");
            s.push(char::from_u32('₀' as u32 + digit).expect("a subscript digit"));
        }
        s
    }

    /// The name numbered `k` in LaTeX: `c_{1}`.
    pub fn latex_name(&self, k: usize) -> String {
        match self.letter {
            Letter::Plain(c) => format!("{c}_{{{}}}", k + 1),
            Letter::SansSerif => format!("\\mathsf{{c}}_{{{}}}", k + 1),
        }
    }
}

/// Position of `id` in the ascending `ids`.
fn pos_in(ids: &[Id], id: Id) -> usize {
    ids.binary_search(&id).expect("a reachable node")
}

/// Calls `f` on the children of `id` in the order the printer writes them:
/// terms in order, a product's numerator before its denominator.
fn for_each_printed_child(g: &Graph, id: Id, mut f: impl FnMut(Id)) {
    match g.node(id) {
        Node::Mul(factors) => {
            factors
                .iter()
                .filter(|(_, e)| *e > 0)
                .for_each(|(c, _)| f(*c));
            factors
                .iter()
                .filter(|(_, e)| *e < 0)
                .for_each(|(c, _)| f(*c));
        }
        _ => g.for_each_child(id, f),
    }
}

/// The first letter of [`LETTERS`] that no parameter, coordinate or input
/// is written with in LaTeX (`c` is taken by `c`, `c1`, `cx` or `c[N]`; `t`
/// is time's and not among them).
fn letter_for(names: &Names) -> Letter {
    let taken: Vec<char> = names
        .params
        .iter()
        .chain(names.coords)
        .chain(names.inputs)
        .filter_map(|n| base_letter(&latex_name(n)))
        .collect();
    LETTERS
        .iter()
        .find(|c| !taken.contains(c))
        .map_or(Letter::SansSerif, |&c| Letter::Plain(c))
}
