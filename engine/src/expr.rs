//! The hash-consed expression DAG.
//!
//! Nodes live in an arena in topological order (every child has a smaller
//! [`Id`] than its parent), and a memo table shares identical subterms, as in
//! egg's `RecExpr`. Constructors keep every node in a canonical form, so
//! simplification happens as expressions are built:
//!
//! - a sum is `c + Σ kᵢ·tᵢ` with numeric coefficients, like terms merged, zero
//!   terms dropped, terms sorted by id, no nested sums, and numeric factors
//!   distributed over it; `k·x` alone is a one-term sum;
//! - a product is `Π fᵢ^eᵢ` with integer exponents, no numeric factor (that lives
//!   in the enclosing sum), factors merged and sorted, `x·x⁻¹` cancelled;
//! - functions of constants are folded, `cos(−u) = cos u`, `sin(−u) = −sin u`;
//! - `k·A·cos²u + k·A·sin²u` becomes `k·A` (the search for such pairs is
//!   its own algorithm, in `expr/pythagoras.rs`).
//!
//! Ids are handed out in creation order, so the same input gives the same
//! graph and the same output on every build: nothing iterates a hash map.

mod poly;
mod pythagoras;
mod walk;

pub use walk::CheckStates;

use std::collections::BTreeMap;

use rustc_hash::FxHashMap;

pub use poly::NotPolynomial;
use pythagoras::MulInfos;

/// Index of a node in a [`Graph`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Id(pub u32);

impl Id {
    fn index(self) -> usize {
        self.0 as usize
    }
}

/// What a symbol stands for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Sym {
    /// Time `t`.
    Time,
    /// The `i`th parameter (a field of the struct).
    Param(u32),
    /// The `i`th generalized coordinate qᵢ.
    Coord(u32),
    /// The `i`th generalized velocity q̇ᵢ.
    Vel(u32),
    /// The `i`th input uᵢ.
    Input(u32),
    /// The variable of the `i`th enclosing `integral(..)` while its body is
    /// lowered; never in a derived expression (the integral removes it).
    Var(u32),
}

impl Sym {
    fn kind_bit(self) -> u8 {
        match self {
            Sym::Time => Kinds::TIME,
            Sym::Param(_) => Kinds::PARAM,
            Sym::Coord(_) => Kinds::COORD,
            Sym::Vel(_) => Kinds::VEL,
            Sym::Input(_) => Kinds::INPUT,
            Sym::Var(_) => Kinds::VAR,
        }
    }
}

/// Which kinds of symbol an expression depends on, as bit flags.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Kinds(pub u8);

impl Kinds {
    /// Depends on time.
    pub const TIME: u8 = 1;
    /// Depends on a parameter.
    pub const PARAM: u8 = 2;
    /// Depends on a coordinate.
    pub const COORD: u8 = 4;
    /// Depends on a velocity.
    pub const VEL: u8 = 8;
    /// Depends on an input.
    pub const INPUT: u8 = 16;
    /// Depends on an integration variable.
    pub const VAR: u8 = 32;

    /// True if any of the kinds in `bits` is present.
    pub fn has(self, bits: u8) -> bool {
        self.0 & bits != 0
    }
}

/// Elementary functions of one argument.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Func {
    /// sine
    Sin,
    /// cosine
    Cos,
    /// tangent
    Tan,
    /// arcsine
    Asin,
    /// arccosine
    Acos,
    /// arctangent
    Atan,
    /// hyperbolic sine
    Sinh,
    /// hyperbolic cosine
    Cosh,
    /// hyperbolic tangent
    Tanh,
    /// exponential
    Exp,
    /// natural logarithm
    Ln,
    /// square root
    Sqrt,
}

impl Func {
    /// The Rust method name (`f64::sin`, ...).
    pub fn name(self) -> &'static str {
        match self {
            Func::Sin => "sin",
            Func::Cos => "cos",
            Func::Tan => "tan",
            Func::Asin => "asin",
            Func::Acos => "acos",
            Func::Atan => "atan",
            Func::Sinh => "sinh",
            Func::Cosh => "cosh",
            Func::Tanh => "tanh",
            Func::Exp => "exp",
            Func::Ln => "ln",
            Func::Sqrt => "sqrt",
        }
    }

    /// Evaluates the function.
    pub fn apply(self, x: f64) -> f64 {
        match self {
            Func::Sin => x.sin(),
            Func::Cos => x.cos(),
            Func::Tan => x.tan(),
            Func::Asin => x.asin(),
            Func::Acos => x.acos(),
            Func::Atan => x.atan(),
            Func::Sinh => x.sinh(),
            Func::Cosh => x.cosh(),
            Func::Tanh => x.tanh(),
            Func::Exp => x.exp(),
            Func::Ln => x.ln(),
            Func::Sqrt => x.sqrt(),
        }
    }

    /// All functions, for tests and tables.
    pub const ALL: [Func; 12] = [
        Func::Sin,
        Func::Cos,
        Func::Tan,
        Func::Asin,
        Func::Acos,
        Func::Atan,
        Func::Sinh,
        Func::Cosh,
        Func::Tanh,
        Func::Exp,
        Func::Ln,
        Func::Sqrt,
    ];
}

/// An `f64` compared and hashed by its bits, with `-0.0` folded into `0.0`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Num(u64);

impl Num {
    /// Wraps a value.
    pub fn new(x: f64) -> Num {
        Num(if x == 0.0 { 0 } else { x.to_bits() })
    }
    /// The value.
    pub fn get(self) -> f64 {
        f64::from_bits(self.0)
    }
}

/// A node of the DAG, in canonical form (see the module docs).
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum Node {
    /// A numeric constant.
    Const(Num),
    /// A symbol.
    Sym(Sym),
    /// `constant + Σ coefficient·term`.
    Add(Num, Box<[(Id, Num)]>),
    /// `Π factor^exponent`.
    Mul(Box<[(Id, i32)]>),
    /// `base^exponent` for an exponent that is not a small integer.
    Pow(Id, Id),
    /// `f(argument)`.
    Func(Func, Id),
    /// `atan2(y, x)`.
    Atan2(Id, Id),
}

/// `x^e` for an exponent that may not fit `powi`'s `i32`.
fn powi_wide(x: f64, e: i64) -> f64 {
    match i32::try_from(e) {
        Ok(e) => x.powi(e),
        Err(_) => x.powf(e as f64),
    }
}

/// The coordinate span of an expression free of coordinates and velocities
/// (an empty interval: `lo > hi`).
const NO_INDEX: (u32, u32) = (u32::MAX, 0);

/// Largest integer exponent kept in a product; beyond it `powi` becomes `Pow`.
const MAX_INT_EXPONENT: i64 = 64;

/// The arena of nodes with its memo table.
#[derive(Debug, Clone)]
pub struct Graph {
    nodes: Vec<Node>,
    kinds: Vec<Kinds>,
    /// Per node, see [`Graph::coordinate_span`].
    spans: Vec<(u32, u32)>,
    memo: FxHashMap<Node, Id>,
    /// The hashes of every product, for [`Graph::pythagoras`].
    mul_infos: MulInfos,
    node_budget: usize,
    over_budget: bool,
}

impl Default for Graph {
    fn default() -> Self {
        Graph::new()
    }
}

impl Graph {
    /// Default node budget: far above what a 20-link system needs, low enough
    /// that runaway growth stops with an error instead of a hung build.
    pub const DEFAULT_NODE_BUDGET: usize = 2_000_000;

    /// An empty graph.
    pub fn new() -> Graph {
        Graph {
            nodes: Vec::new(),
            kinds: Vec::new(),
            spans: Vec::new(),
            memo: FxHashMap::default(),
            mul_infos: MulInfos::default(),
            node_budget: Self::DEFAULT_NODE_BUDGET,
            over_budget: false,
        }
    }

    /// Sets the node budget; see [`Graph::over_budget`].
    pub fn set_node_budget(&mut self, budget: usize) {
        self.node_budget = budget;
    }

    /// True once more nodes than the budget were created. Construction never
    /// fails (arithmetic stays infallible); callers check this between stages.
    pub fn over_budget(&self) -> bool {
        self.over_budget
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// True if the graph has no nodes.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// The node behind an id.
    pub fn node(&self, id: Id) -> &Node {
        &self.nodes[id.index()]
    }

    /// The kinds of symbol an expression depends on.
    pub fn kinds(&self, id: Id) -> Kinds {
        self.kinds[id.index()]
    }

    /// For an expression built from sums and products only (a polynomial
    /// in the symbols): the smallest and largest index i of the coordinates
    /// qᵢ and velocities q̇ᵢ it depends on; for one holding a function, a
    /// power or an `atan2` of them: every index, `(0, u32::MAX)`; `None` if
    /// it depends on no coordinate or velocity. Outside the span the
    /// derivative ∂/∂qⱼ or ∂/∂q̇ⱼ is zero, and differentiating the
    /// expression would make no node (a function's derivative makes its
    /// outer derivative even when the inner one is zero, which is why
    /// functions span every index: skipping them would change which nodes
    /// exist, so their ids, so the emitted code).
    pub fn coordinate_span(&self, id: Id) -> Option<(u32, u32)> {
        let s = self.spans[id.index()];
        (s != NO_INDEX).then_some(s)
    }

    /// The id of the constant `x`, if the graph has it.
    pub fn lookup_constant(&self, x: f64) -> Option<Id> {
        self.lookup(&Node::Const(Num::new(x)))
    }

    /// The value of a constant node.
    pub fn as_const(&self, id: Id) -> Option<f64> {
        match self.node(id) {
            Node::Const(c) => Some(c.get()),
            _ => None,
        }
    }

    /// True if the node is the constant zero.
    pub fn is_zero(&self, id: Id) -> bool {
        self.as_const(id) == Some(0.0)
    }

    /// Looks a node up without inserting it.
    fn lookup(&self, node: &Node) -> Option<Id> {
        self.memo.get(node).copied()
    }

    fn intern(&mut self, node: Node) -> Id {
        crate::work::count_interned();
        if let Some(&id) = self.memo.get(&node) {
            return id;
        }
        let kinds = match &node {
            Node::Const(_) => Kinds(0),
            Node::Sym(s) => Kinds(s.kind_bit()),
            Node::Add(_, terms) => Kinds(terms.iter().fold(0, |k, (t, _)| k | self.kinds(*t).0)),
            Node::Mul(factors) => Kinds(factors.iter().fold(0, |k, (f, _)| k | self.kinds(*f).0)),
            Node::Pow(a, b) | Node::Atan2(a, b) => Kinds(self.kinds(*a).0 | self.kinds(*b).0),
            Node::Func(_, a) => self.kinds(*a),
        };
        let span = match &node {
            Node::Const(_) => NO_INDEX,
            Node::Sym(Sym::Coord(i) | Sym::Vel(i)) => (*i, *i),
            Node::Sym(_) => NO_INDEX,
            _ => {
                let mut span = NO_INDEX;
                let spans = &self.spans;
                let mut widen = |c: Id| {
                    let (lo, hi) = spans[c.index()];
                    span = (span.0.min(lo), span.1.max(hi));
                };
                match &node {
                    Node::Add(_, terms) => terms.iter().for_each(|(t, _)| widen(*t)),
                    Node::Mul(factors) => factors.iter().for_each(|(f, _)| widen(*f)),
                    Node::Pow(a, b) | Node::Atan2(a, b) => {
                        widen(*a);
                        widen(*b);
                    }
                    Node::Func(_, a) => widen(*a),
                    Node::Const(_) | Node::Sym(_) => {}
                }
                match &node {
                    Node::Pow(..) | Node::Atan2(..) | Node::Func(..) if span != NO_INDEX => {
                        (0, u32::MAX)
                    }
                    _ => span,
                }
            }
        };
        let id = Id(u32::try_from(self.nodes.len()).expect("graph exceeds u32::MAX nodes"));
        if self.nodes.len() >= self.node_budget {
            self.over_budget = true;
        }
        let info = match &node {
            Node::Mul(factors) => Some(self.mul_info_of(factors)),
            _ => None,
        };
        self.mul_infos.push(info);
        self.nodes.push(node.clone());
        self.kinds.push(kinds);
        self.spans.push(span);
        self.memo.insert(node, id);
        id
    }

    /// A numeric constant.
    pub fn constant(&mut self, x: f64) -> Id {
        self.intern(Node::Const(Num::new(x)))
    }

    /// A symbol.
    pub fn sym(&mut self, s: Sym) -> Id {
        self.intern(Node::Sym(s))
    }

    /// `a + b`.
    pub fn add(&mut self, a: Id, b: Id) -> Id {
        self.sum(&[(a, 1.0), (b, 1.0)])
    }

    /// `a - b`.
    pub fn sub(&mut self, a: Id, b: Id) -> Id {
        self.sum(&[(a, 1.0), (b, -1.0)])
    }

    /// `-a`.
    pub fn neg(&mut self, a: Id) -> Id {
        self.sum(&[(a, -1.0)])
    }

    /// `k·a` for a number `k`.
    pub fn scale(&mut self, a: Id, k: f64) -> Id {
        self.sum(&[(a, k)])
    }

    /// `a · b`.
    pub fn mul(&mut self, a: Id, b: Id) -> Id {
        self.product(&[(a, 1), (b, 1)])
    }

    /// `a / b`.
    pub fn div(&mut self, a: Id, b: Id) -> Id {
        self.product(&[(a, 1), (b, -1)])
    }

    /// `a^n` for an integer `n`.
    pub fn powi(&mut self, a: Id, n: i64) -> Id {
        if n.abs() <= MAX_INT_EXPONENT {
            self.product(&[(a, n as i32)])
        } else {
            let e = self.constant(n as f64);
            self.pow(a, e)
        }
    }

    /// `a^e` for any exponent.
    pub fn pow(&mut self, a: Id, e: Id) -> Id {
        if let Some(p) = self.as_const(e) {
            if p.fract() == 0.0 && p.abs() <= MAX_INT_EXPONENT as f64 {
                return self.product(&[(a, p as i32)]);
            }
            if p == 0.5 {
                return self.func(Func::Sqrt, a);
            }
            if let Some(x) = self.as_const(a) {
                return self.constant(x.powf(p));
            }
        }
        if let (Some(x), Some(p)) = (self.as_const(a), self.as_const(e)) {
            return self.constant(x.powf(p));
        }
        self.intern(Node::Pow(a, e))
    }

    /// `atan2(y, x)`.
    pub fn atan2(&mut self, y: Id, x: Id) -> Id {
        if let (Some(a), Some(b)) = (self.as_const(y), self.as_const(x)) {
            return self.constant(a.atan2(b));
        }
        self.intern(Node::Atan2(y, x))
    }

    /// If `id` is `k·x` with `k < 0` in its leading term, returns `-id`.
    fn negated_if_leading_negative(&mut self, id: Id) -> Option<Id> {
        match self.node(id) {
            Node::Add(_, terms) if terms[0].1.get() < 0.0 => Some(self.neg(id)),
            _ => None,
        }
    }

    /// `f(a)`.
    pub fn func(&mut self, f: Func, a: Id) -> Id {
        if let Some(x) = self.as_const(a) {
            return self.constant(f.apply(x));
        }
        match f {
            Func::Cos | Func::Cosh => {
                if let Some(m) = self.negated_if_leading_negative(a) {
                    return self.intern(Node::Func(f, m));
                }
            }
            Func::Sin | Func::Tan | Func::Sinh | Func::Tanh | Func::Asin | Func::Atan => {
                if let Some(m) = self.negated_if_leading_negative(a) {
                    let inner = self.intern(Node::Func(f, m));
                    return self.neg(inner);
                }
            }
            Func::Exp => {
                if let Node::Func(Func::Ln, x) = *self.node(a) {
                    return x;
                }
            }
            Func::Acos | Func::Ln | Func::Sqrt => {}
        }
        self.intern(Node::Func(f, a))
    }

    /// `constant + Σ kᵢ·aᵢ`, canonicalized.
    pub fn sum(&mut self, items: &[(Id, f64)]) -> Id {
        let mut constant = 0.0;
        let mut acc: BTreeMap<Id, f64> = BTreeMap::new();
        for &(id, k) in items {
            if k == 0.0 {
                continue;
            }
            match self.node(id) {
                Node::Const(c) => constant += k * c.get(),
                Node::Add(c, terms) => {
                    constant += k * c.get();
                    for &(t, kt) in terms.iter() {
                        *acc.entry(t).or_insert(0.0) += k * kt.get();
                    }
                }
                _ => *acc.entry(id).or_insert(0.0) += k,
            }
        }
        acc.retain(|_, k| *k != 0.0);
        constant += self.pythagoras(&mut acc);
        self.build_sum(constant, acc)
    }

    fn build_sum(&mut self, constant: f64, acc: BTreeMap<Id, f64>) -> Id {
        if acc.is_empty() {
            return self.constant(constant);
        }
        if constant == 0.0 && acc.len() == 1 {
            let (&t, &k) = acc.iter().next().expect("one term");
            if k == 1.0 {
                return t;
            }
        }
        let terms: Box<[(Id, Num)]> = acc.into_iter().map(|(t, k)| (t, Num::new(k))).collect();
        self.intern(Node::Add(Num::new(constant), terms))
    }

    /// `Π aᵢ^eᵢ`, canonicalized; numeric factors go to the enclosing sum.
    pub fn product(&mut self, items: &[(Id, i32)]) -> Id {
        // Numeric factors are kept as powers of each distinct number, so that
        // `k·x / (k·x)` cancels exactly instead of leaving `k·k⁻¹ ≠ 1`.
        // Both lists are collected in visiting order, then stably sorted and
        // merged: exponents add up in the same order as they were met.
        let mut numbers: Vec<(Num, i64)> = Vec::new();
        let mut acc: Vec<(Id, i64)> = Vec::with_capacity(items.len() + 4);
        let mut stack: Vec<(Id, i64)> = items
            .iter()
            .rev()
            .map(|&(i, e)| (i, i64::from(e)))
            .collect();
        while let Some((id, e)) = stack.pop() {
            if e == 0 {
                continue;
            }
            match self.node(id) {
                Node::Const(c) => numbers.push((*c, e)),
                Node::Mul(factors) => {
                    for &(f, fe) in factors.iter().rev() {
                        stack.push((f, i64::from(fe).saturating_mul(e)));
                    }
                }
                Node::Add(c, terms) if c.get() == 0.0 && terms.len() == 1 => {
                    let (t, k) = terms[0];
                    numbers.push((k, e));
                    stack.push((t, e));
                }
                _ => acc.push((id, e)),
            }
        }
        numbers.sort_by_key(|&(k, _)| k);
        let mut coef = 1.0f64;
        for run in numbers.chunk_by(|a, b| a.0 == b.0) {
            let e = run.iter().fold(0i64, |sum, &(_, e)| sum + e);
            if e != 0 {
                coef *= powi_wide(run[0].0.get(), e);
            }
        }
        acc.sort_by_key(|&(id, _)| id);
        let mut merged: Vec<(Id, i64)> = Vec::with_capacity(acc.len());
        for &(id, e) in &acc {
            match merged.last_mut() {
                Some((last, x)) if *last == id => *x = x.saturating_add(e),
                _ => merged.push((id, e)),
            }
        }
        merged.retain(|&(_, e)| e != 0);
        let acc = merged;
        // Exponents beyond i32 (from nested powers) become general powers.
        let mut factors: Vec<(Id, i32)> = Vec::with_capacity(acc.len());
        for (f, e) in acc {
            match i32::try_from(e) {
                Ok(e) if i64::from(e).abs() <= i64::from(i32::MAX) / 2 => factors.push((f, e)),
                _ => {
                    let p = self.constant(e as f64);
                    let node = self.intern(Node::Pow(f, p));
                    factors.push((node, 1));
                }
            }
        }
        factors.sort();
        let base = if factors.is_empty() {
            return self.constant(coef);
        } else if factors.len() == 1 && factors[0].1 == 1 {
            factors[0].0
        } else {
            self.intern(Node::Mul(factors.into_boxed_slice()))
        };
        if coef == 1.0 {
            base
        } else {
            self.sum(&[(base, coef)])
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn xy(g: &mut Graph) -> (Id, Id) {
        (g.sym(Sym::Coord(0)), g.sym(Sym::Coord(1)))
    }

    #[test]
    fn like_terms_and_zeros_vanish() {
        let mut g = Graph::new();
        let (x, y) = xy(&mut g);
        let a = g.add(x, y);
        let b = g.sub(a, x);
        assert_eq!(b, y);
        let z = g.sub(b, y);
        assert!(g.is_zero(z));
        let zero = g.constant(0.0);
        let p = g.mul(zero, x);
        assert!(g.is_zero(p));
        let one = g.constant(1.0);
        assert_eq!(g.mul(one, x), x);
    }

    #[test]
    fn products_merge_and_cancel() {
        let mut g = Graph::new();
        let (x, y) = xy(&mut g);
        let xx = g.mul(x, x);
        assert_eq!(xx, g.powi(x, 2));
        let back = g.div(xx, x);
        assert_eq!(back, x);
        let two = g.constant(2.0);
        let tx = g.mul(two, x);
        let txy = g.mul(tx, y);
        let xy = g.mul(x, y);
        assert_eq!(txy, g.scale(xy, 2.0));
        // 2(x + y) distributes.
        let s = g.add(x, y);
        let ts = g.mul(two, s);
        let expect = g.sum(&[(x, 2.0), (y, 2.0)]);
        assert_eq!(ts, expect);
    }

    #[test]
    fn pythagorean_identity() {
        let mut g = Graph::new();
        let (x, y) = xy(&mut g);
        let s = g.func(Func::Sin, x);
        let c = g.func(Func::Cos, x);
        let s2 = g.powi(s, 2);
        let c2 = g.powi(c, 2);
        let ys2 = g.mul(y, s2);
        let yc2 = g.mul(y, c2);
        let sum = g.sum(&[(ys2, 3.0), (yc2, 3.0)]);
        assert_eq!(sum, g.scale(y, 3.0));
        let plain = g.add(s2, c2);
        assert_eq!(g.as_const(plain), Some(1.0));
        let with_const = g.sum(&[(s2, 0.5), (c2, 0.5), (y, 1.0)]);
        let half = g.constant(0.5);
        assert_eq!(with_const, g.add(y, half));
    }

    #[test]
    fn trig_parity() {
        let mut g = Graph::new();
        let (x, y) = xy(&mut g);
        let d1 = g.sub(x, y);
        let d2 = g.sub(y, x);
        let c1 = g.func(Func::Cos, d1);
        let c2 = g.func(Func::Cos, d2);
        assert_eq!(c1, c2);
        let s1 = g.func(Func::Sin, d1);
        let s2 = g.func(Func::Sin, d2);
        assert_eq!(g.add(s1, s2), g.constant(0.0));
    }

    #[test]
    fn constants_fold() {
        let mut g = Graph::new();
        let a = g.constant(2.0);
        let b = g.constant(3.0);
        let p = g.mul(a, b);
        assert_eq!(g.as_const(p), Some(6.0));
        let zero = g.constant(0.0);
        let s = g.func(Func::Sin, zero);
        assert_eq!(g.as_const(s), Some(0.0));
    }
}
