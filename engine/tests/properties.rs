//! Property tests of the symbolic engine against independent oracles.
//!
//! Random expression trees (a plain recursive enum, [`E`]) are built into a
//! [`Graph`] and checked against:
//!
//! - a direct evaluation of the unsimplified tree (property 2);
//! - forward-mode dual numbers, nested for second derivatives (property 3);
//! - the interpreter of the CSE'd [`Program`] (property 4);
//! - canonical-form identities and determinism (property 5);
//! - Lagrange's equations computed with nested duals (property 6).
//!
//! # Tolerance rule (properties 2, 3 and 6)
//!
//! Every evaluation, of the tree and of the graph, is repeated in [`Bound`]
//! arithmetic: a value `v` with a first-order running error bound `s`, such
//! that the computed `v` is within `u·s` of the exact value of the same
//! formula at the same inputs (`u = 2⁻⁵³`). Each operation adds `|result|`
//! (one rounding; two for library functions and `atan2`, `|n|+1` for `powi`)
//! plus the propagated input errors weighted by the partial derivatives. For a
//! sum this is the usual `Σ|terms|` magnitude, so cancellation is accounted for,
//! and a pole (a small denominator, `tan` near π/2) gives a large bound.
//!
//! Since both evaluations approximate the same exact value, the check is
//! `|graph − tree| ≤ K·u·(s_tree + s_graph)` with `K = 1024`, i.e. about
//! 1.1e-13 relative to the magnitude scale `s_tree + s_graph`. Points are
//! skipped when the tree's value is not finite, and marked ill-conditioned (and
//! skipped) when a non-linear operation (a divisor, a power, a function or
//! `atan2`) receives an operand whose relative error bound `K·u·s/|v|` exceeds
//! 1e-3: there the first-order bound is no longer a bound. Products are
//! bilinear and carry their second-order term `K·u·s_a·s_b` instead. `atan2`
//! on its branch cut or at the origin (`y = 0`, `x ≤ 0`) is also skipped: its
//! value there depends on the sign of a zero, which the graph does not keep
//! (`Num` folds −0 into 0), so e.g. `atan2(−0, −1) = −π` in the tree and `π`
//! in the graph. The tests print how many points were checked and skipped,
//! and the worst `|graph − tree| / (u·(s_tree + s_graph))` seen.
//!
//! The runs use a fixed RNG seed, so they are reproducible without
//! persistence files.

use std::cell::RefCell;
use std::collections::HashSet;
use std::fmt::Debug;

use lagrangian_engine::diff::Differentiator;
use lagrangian_engine::emit::Program;
use lagrangian_engine::expr::{Func, Graph, Id, Node, Sym};
use lagrangian_engine::lagrange::{self, Declaration, Forces};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed, TestCaseResult, TestRunner};

/// Unit roundoff.
const U: f64 = f64::EPSILON / 2.0;
/// Safety factor on the first-order error bound.
const K: f64 = 1024.0;
/// Largest relative error bound `K·u·s/|v|` an operand of a non-linear
/// operation may carry before the point counts as ill-conditioned.
const NONLINEAR_LIMIT: f64 = 1e-3;

// ---------------------------------------------------------------------------
// Expression trees
// ---------------------------------------------------------------------------

/// An expression tree, evaluated without any simplification.
#[derive(Debug, Clone)]
enum E {
    Num(f64),
    Sym(Sym),
    Add(Box<E>, Box<E>),
    Sub(Box<E>, Box<E>),
    Mul(Box<E>, Box<E>),
    Div(Box<E>, Box<E>),
    Neg(Box<E>),
    Powi(Box<E>, i32),
    /// `base.powf(exponent)` for a constant exponent.
    Powf(Box<E>, f64),
    F(Func, Box<E>),
    /// `atan2(y, x)`.
    Atan2(Box<E>, Box<E>),
}

fn bx(e: E) -> Box<E> {
    Box::new(e)
}

/// `1 + a²`, a positive argument for `ln`, `sqrt` and `powf`.
fn one_plus_square(a: E) -> E {
    E::Add(bx(E::Num(1.0)), bx(E::Powi(bx(a), 2)))
}

/// `f(a)` with the argument moved into the domain of `f` where needed.
fn wrap_func(f: Func, a: E) -> E {
    match f {
        Func::Ln | Func::Sqrt => E::F(f, bx(one_plus_square(a))),
        Func::Asin | Func::Acos => {
            E::F(f, bx(E::Mul(bx(E::Num(0.9)), bx(E::F(Func::Tanh, bx(a))))))
        }
        _ => E::F(f, bx(a)),
    }
}

/// The symbols trees use, in the order of a point's coordinates.
const SYMS: [Sym; 9] = [
    Sym::Coord(0),
    Sym::Coord(1),
    Sym::Coord(2),
    Sym::Vel(0),
    Sym::Vel(1),
    Sym::Vel(2),
    Sym::Param(0),
    Sym::Param(1),
    Sym::Time,
];

fn idx(s: Sym) -> usize {
    SYMS.iter()
        .position(|&x| x == s)
        .unwrap_or_else(|| panic!("symbol {s:?} not used by the trees"))
}

type Point = [f64; 9];

fn point() -> impl Strategy<Value = Point> {
    prop::array::uniform9(-2.0f64..2.0)
}

fn sym() -> impl Strategy<Value = Sym> {
    prop::sample::select(SYMS.to_vec())
}

fn num() -> impl Strategy<Value = f64> {
    prop_oneof![
        // 0 and ±1 exercise the identities of the constructors.
        2 => (-2i32..=3).prop_map(f64::from),
        3 => -3.0f64..3.0,
    ]
}

fn exponent() -> impl Strategy<Value = f64> {
    prop_oneof![
        prop::sample::select(vec![0.5, -0.5, 1.5, 2.0, -1.0, 3.0]),
        -2.5f64..2.5,
    ]
}

/// Random trees of the given recursion depth over all of [`SYMS`].
fn expr(depth: u32) -> BoxedStrategy<E> {
    let leaf = prop_oneof![
        1 => num().prop_map(E::Num),
        2 => sym().prop_map(E::Sym),
    ];
    leaf.prop_recursive(depth, 64, 1, |inner| {
        let b = || inner.clone();
        prop_oneof![
            3 => (b(), b()).prop_map(|(x, y)| E::Add(bx(x), bx(y))),
            2 => (b(), b()).prop_map(|(x, y)| E::Sub(bx(x), bx(y))),
            3 => (b(), b()).prop_map(|(x, y)| E::Mul(bx(x), bx(y))),
            2 => (b(), b()).prop_map(|(x, y)| E::Div(bx(x), bx(y))),
            1 => b().prop_map(|x| E::Neg(bx(x))),
            2 => (b(), -3i32..=3).prop_map(|(x, n)| E::Powi(bx(x), n)),
            1 => (b(), exponent()).prop_map(|(x, p)| E::Powf(bx(one_plus_square(x)), p)),
            4 => (b(), prop::sample::select(Func::ALL.to_vec()))
                .prop_map(|(x, f)| wrap_func(f, x)),
            1 => (b(), b()).prop_map(|(x, y)| E::Atan2(bx(x), bx(y))),
        ]
    })
    .boxed()
}

/// Builds the tree into the graph with the canonicalizing constructors.
fn build(g: &mut Graph, e: &E) -> Id {
    match e {
        E::Num(x) => g.constant(*x),
        E::Sym(s) => g.sym(*s),
        E::Add(a, b) => {
            let (a, b) = (build(g, a), build(g, b));
            g.add(a, b)
        }
        E::Sub(a, b) => {
            let (a, b) = (build(g, a), build(g, b));
            g.sub(a, b)
        }
        E::Mul(a, b) => {
            let (a, b) = (build(g, a), build(g, b));
            g.mul(a, b)
        }
        E::Div(a, b) => {
            let (a, b) = (build(g, a), build(g, b));
            g.div(a, b)
        }
        E::Neg(a) => {
            let a = build(g, a);
            g.neg(a)
        }
        E::Powi(a, n) => {
            let a = build(g, a);
            g.powi(a, i64::from(*n))
        }
        E::Powf(a, p) => {
            let a = build(g, a);
            let p = g.constant(*p);
            g.pow(a, p)
        }
        E::F(f, a) => {
            let a = build(g, a);
            g.func(*f, a)
        }
        E::Atan2(y, x) => {
            let (y, x) = (build(g, y), build(g, x));
            g.atan2(y, x)
        }
    }
}

// ---------------------------------------------------------------------------
// Scalars: f64, running error bounds, dual numbers
// ---------------------------------------------------------------------------

trait Scalar: Copy + Debug {
    fn cst(x: f64) -> Self;
    fn is_zero(self) -> bool;
    fn add(self, o: Self) -> Self;
    fn sub(self, o: Self) -> Self;
    fn mul(self, o: Self) -> Self;
    fn div(self, o: Self) -> Self;
    fn neg(self) -> Self;
    fn powi(self, n: i32) -> Self;
    fn pow(self, p: Self) -> Self;
    fn func(self, f: Func) -> Self;
    fn atan2(self, x: Self) -> Self;
}

impl Scalar for f64 {
    fn cst(x: f64) -> Self {
        x
    }
    fn is_zero(self) -> bool {
        self == 0.0
    }
    fn add(self, o: Self) -> Self {
        self + o
    }
    fn sub(self, o: Self) -> Self {
        self - o
    }
    fn mul(self, o: Self) -> Self {
        self * o
    }
    fn div(self, o: Self) -> Self {
        self / o
    }
    fn neg(self) -> Self {
        -self
    }
    fn powi(self, n: i32) -> Self {
        f64::powi(self, n)
    }
    fn pow(self, p: Self) -> Self {
        self.powf(p)
    }
    fn func(self, f: Func) -> Self {
        f.apply(self)
    }
    fn atan2(self, x: Self) -> Self {
        f64::atan2(self, x)
    }
}

/// f'(a), given `fa = f(a)`, in any scalar type.
fn outer_derivative<T: Scalar>(f: Func, a: T, fa: T) -> T {
    let one = T::cst(1.0);
    match f {
        Func::Sin => a.func(Func::Cos),
        Func::Cos => a.func(Func::Sin).neg(),
        Func::Tan => one.add(fa.mul(fa)),
        Func::Asin => one.div(one.sub(a.mul(a)).func(Func::Sqrt)),
        Func::Acos => one.div(one.sub(a.mul(a)).func(Func::Sqrt)).neg(),
        Func::Atan => one.div(one.add(a.mul(a))),
        Func::Sinh => a.func(Func::Cosh),
        Func::Cosh => a.func(Func::Sinh),
        Func::Tanh => one.sub(fa.mul(fa)),
        Func::Exp => fa,
        Func::Ln => one.div(a),
        Func::Sqrt => T::cst(0.5).div(fa),
    }
}

/// A value with a first-order running error bound: the computed `v` is within
/// `u·s` of the exact result of the same formula.
#[derive(Debug, Clone, Copy)]
struct Bound {
    v: f64,
    s: f64,
}

impl Bound {
    fn exact(v: f64) -> Bound {
        Bound { v, s: 0.0 }
    }

    /// True if linearizing a non-linear operation at this operand is unsafe.
    fn too_rough(self) -> bool {
        // NaN counts as too rough.
        self.s > 0.0
            && (K * U * self.s)
                .partial_cmp(&(NONLINEAR_LIMIT * self.v.abs()))
                .is_none_or(std::cmp::Ordering::is_gt)
    }

    /// The result of a non-linear operation: `v`, with propagated error
    /// `prop` plus `roundings·|v|`, or an infinite bound if an operand is too
    /// rough.
    fn nonlinear(v: f64, operands: &[Bound], prop: f64, roundings: f64) -> Bound {
        if operands.iter().any(|o| o.too_rough()) {
            return Bound {
                v,
                s: f64::INFINITY,
            };
        }
        Bound {
            v,
            s: prop + roundings * v.abs(),
        }
    }
}

/// `|d|·s`, zero when the operand is exact (so an infinite slope at an exact
/// operand does not poison the bound).
fn weighted(d: f64, s: f64) -> f64 {
    if s == 0.0 { 0.0 } else { d.abs() * s }
}

impl Scalar for Bound {
    fn cst(x: f64) -> Self {
        Bound::exact(x)
    }
    fn is_zero(self) -> bool {
        self.v == 0.0 && self.s == 0.0
    }
    fn add(self, o: Self) -> Self {
        let v = self.v + o.v;
        Bound {
            v,
            s: self.s + o.s + v.abs(),
        }
    }
    fn sub(self, o: Self) -> Self {
        let v = self.v - o.v;
        Bound {
            v,
            s: self.s + o.s + v.abs(),
        }
    }
    fn mul(self, o: Self) -> Self {
        // Bilinear: the second-order term is added instead of requiring
        // smooth operands.
        let v = self.v * o.v;
        let prop = weighted(o.v, self.s) + weighted(self.v, o.s) + K * U * self.s * o.s;
        Bound::nonlinear(v, &[], prop, 1.0)
    }
    fn div(self, o: Self) -> Self {
        let v = self.v / o.v;
        let prop = weighted(1.0 / o.v, self.s) + weighted(v / o.v, o.s);
        Bound::nonlinear(v, &[o], prop, 1.0)
    }
    fn neg(self) -> Self {
        Bound {
            v: -self.v,
            s: self.s,
        }
    }
    fn powi(self, n: i32) -> Self {
        if n == 0 {
            return Bound::exact(1.0);
        }
        let v = self.v.powi(n);
        let prop = weighted(f64::from(n) * self.v.powi(n - 1), self.s);
        Bound::nonlinear(v, &[self], prop, f64::from(n.abs()) + 1.0)
    }
    fn pow(self, p: Self) -> Self {
        let v = self.v.powf(p.v);
        let prop = weighted(p.v * self.v.powf(p.v - 1.0), self.s) + weighted(v * self.v.ln(), p.s);
        Bound::nonlinear(v, &[self, p], prop, 2.0)
    }
    fn func(self, f: Func) -> Self {
        let v = f.apply(self.v);
        let prop = weighted(outer_derivative(f, self.v, v), self.s);
        Bound::nonlinear(v, &[self], prop, 2.0)
    }
    fn atan2(self, x: Self) -> Self {
        let v = self.v.atan2(x.v);
        let r2 = x.v * x.v + self.v * self.v;
        let prop = weighted(x.v / r2, self.s) + weighted(self.v / r2, x.s);
        if self.v == 0.0 && x.v <= 0.0 {
            // On the branch cut (and at the origin) the result depends on the
            // sign of a zero, which canonical forms do not keep (−0 folds
            // into 0): atan2(±0, −1) = ±π, atan2(0, ±0) = 0 or π.
            return Bound::nonlinear(v, &[], f64::INFINITY, 0.0);
        }
        Bound::nonlinear(v, &[self, x], prop, 2.0)
    }
}

/// A forward-mode dual number `v + d·ε`, ε² = 0; nests for higher derivatives.
#[derive(Debug, Clone, Copy)]
struct Dual<T> {
    v: T,
    d: T,
}

impl<T: Scalar> Dual<T> {
    fn var(v: T, d: T) -> Self {
        Dual { v, d }
    }
}

impl<T: Scalar> Scalar for Dual<T> {
    fn cst(x: f64) -> Self {
        Dual {
            v: T::cst(x),
            d: T::cst(0.0),
        }
    }
    fn is_zero(self) -> bool {
        self.v.is_zero() && self.d.is_zero()
    }
    fn add(self, o: Self) -> Self {
        Dual {
            v: self.v.add(o.v),
            d: self.d.add(o.d),
        }
    }
    fn sub(self, o: Self) -> Self {
        Dual {
            v: self.v.sub(o.v),
            d: self.d.sub(o.d),
        }
    }
    fn mul(self, o: Self) -> Self {
        Dual {
            v: self.v.mul(o.v),
            d: self.v.mul(o.d).add(self.d.mul(o.v)),
        }
    }
    fn div(self, o: Self) -> Self {
        let q = self.v.div(o.v);
        Dual {
            v: q,
            d: self.d.sub(q.mul(o.d)).div(o.v),
        }
    }
    fn neg(self) -> Self {
        Dual {
            v: self.v.neg(),
            d: self.d.neg(),
        }
    }
    fn powi(self, n: i32) -> Self {
        if n == 0 {
            return Dual::cst(1.0);
        }
        Dual {
            v: self.v.powi(n),
            d: self.d.mul(T::cst(f64::from(n))).mul(self.v.powi(n - 1)),
        }
    }
    fn pow(self, p: Self) -> Self {
        let v = self.v.pow(p.v);
        let mut d = self.d.mul(p.v).mul(self.v.pow(p.v.sub(T::cst(1.0))));
        if !p.d.is_zero() {
            d = d.add(v.mul(self.v.func(Func::Ln)).mul(p.d));
        }
        Dual { v, d }
    }
    fn func(self, f: Func) -> Self {
        let v = self.v.func(f);
        Dual {
            v,
            d: self.d.mul(outer_derivative(f, self.v, v)),
        }
    }
    fn atan2(self, x: Self) -> Self {
        let (y, x) = (self, x);
        let r2 = x.v.mul(x.v).add(y.v.mul(y.v));
        Dual {
            v: y.v.atan2(x.v),
            d: x.v.mul(y.d).sub(y.v.mul(x.d)).div(r2),
        }
    }
}

/// Evaluates the tree as written, in any scalar type.
fn eval<S: Scalar>(e: &E, env: &dyn Fn(Sym) -> S) -> S {
    match e {
        E::Num(x) => S::cst(*x),
        E::Sym(s) => env(*s),
        E::Add(a, b) => eval(a, env).add(eval(b, env)),
        E::Sub(a, b) => eval(a, env).sub(eval(b, env)),
        E::Mul(a, b) => eval(a, env).mul(eval(b, env)),
        E::Div(a, b) => eval(a, env).div(eval(b, env)),
        E::Neg(a) => eval(a, env).neg(),
        E::Powi(a, n) => eval(a, env).powi(*n),
        E::Powf(a, p) => eval(a, env).pow(S::cst(*p)),
        E::F(f, a) => eval(a, env).func(*f),
        E::Atan2(y, x) => eval(y, env).atan2(eval(x, env)),
    }
}

/// Evaluates a graph node with the same operations, in the same order, as
/// `Graph::eval_all`, in any scalar type (for the error bound of the graph).
fn eval_graph<S: Scalar>(g: &Graph, root: Id, env: &dyn Fn(Sym) -> S) -> S {
    let mut val: Vec<Option<S>> = vec![None; root.0 as usize + 1];
    let get = |val: &[Option<S>], id: &Id| val[id.0 as usize].expect("child before parent");
    for id in g.reachable(&[root]) {
        let x = match g.node(id) {
            Node::Const(c) => S::cst(c.get()),
            Node::Sym(s) => env(*s),
            Node::Add(c, terms) => terms.iter().fold(S::cst(c.get()), |acc, (t, k)| {
                acc.add(S::cst(k.get()).mul(get(&val, t)))
            }),
            Node::Mul(factors) => factors
                .iter()
                .fold(S::cst(1.0), |acc, (f, e)| acc.mul(get(&val, f).powi(*e))),
            Node::Pow(a, b) => get(&val, a).pow(get(&val, b)),
            Node::Func(f, a) => get(&val, a).func(*f),
            Node::Atan2(y, x) => get(&val, y).atan2(get(&val, x)),
        };
        val[id.0 as usize] = Some(x);
    }
    get(&val, &root)
}

// ---------------------------------------------------------------------------
// Running the properties and checking values
// ---------------------------------------------------------------------------

#[derive(Debug, Default)]
struct Stats {
    cases: u64,
    checked: u64,
    not_finite: u64,
    ill_conditioned: u64,
    /// Worst |graph − tree| / (u·(s_tree + s_graph)).
    worst_units: f64,
    /// Worst |graph − tree| / max(|tree|, 1e-300) among points with a
    /// condition number (s_tree + s_graph)/|tree| below 10.
    worst_rel_well: f64,
    /// Worst |graph − tree| / (s_tree + s_graph) over all points.
    worst_rel_scale: f64,
    exact: u64,
    /// Quotients `x/x` that folded to a constant other than exactly 1.
    inexact_quotients: u64,
}

impl Stats {
    fn report(&self, name: &str) {
        if self.checked == 0 {
            eprintln!(
                "{name}: {} cases ({} quotients x/x not exactly 1)",
                self.cases, self.inexact_quotients
            );
            return;
        }
        eprintln!(
            "{name}: {} cases, {} values checked ({} bit-exact), {} skipped (not finite), \
             {} skipped (ill-conditioned); worst error {:.3} u·scale, {:.3e} of scale, \
             {:.3e} relative at well-conditioned points",
            self.cases,
            self.checked,
            self.exact,
            self.not_finite,
            self.ill_conditioned,
            self.worst_units,
            self.worst_rel_scale,
            self.worst_rel_well,
        );
    }
}

/// Compares the graph's value with the tree's, by the rule in the module docs.
fn compare(
    stats: &RefCell<Stats>,
    what: &dyn Fn() -> String,
    tree: Bound,
    graph_value: f64,
    graph: Bound,
) -> TestCaseResult {
    let mut st = stats.borrow_mut();
    if !tree.v.is_finite() {
        st.not_finite += 1;
        return Ok(());
    }
    if !tree.s.is_finite() || !graph.s.is_finite() {
        st.ill_conditioned += 1;
        return Ok(());
    }
    // The graph evaluator here mirrors Graph::eval_all operation by operation
    // (today bit for bit); allow for a reordering within the bound.
    prop_assert!(
        (graph.v - graph_value).abs() <= K * U * graph.s
            || graph.v.to_bits() == graph_value.to_bits()
            || (graph.v.is_nan() && graph_value.is_nan()),
        "{}: model of Graph::eval gives {:e}, Graph::eval {:e}",
        what(),
        graph.v,
        graph_value
    );
    prop_assert!(
        graph_value.is_finite(),
        "{}: tree gives {:e} but graph gives {:e}",
        what(),
        tree.v,
        graph_value
    );
    let scale = tree.s + graph.s;
    let err = (graph_value - tree.v).abs();
    st.checked += 1;
    if err == 0.0 {
        st.exact += 1;
    }
    let tol = K * U * scale + 1e-300;
    if scale > 0.0 {
        st.worst_units = st.worst_units.max(err / (U * scale));
        st.worst_rel_scale = st.worst_rel_scale.max(err / scale);
    }
    if scale < 10.0 * tree.v.abs() {
        st.worst_rel_well = st.worst_rel_well.max(err / tree.v.abs().max(1e-300));
    }
    prop_assert!(
        err <= tol,
        "{}: tree {:e} (bound {:e}), graph {:e} (bound {:e}), error {:e} > tolerance {:e}",
        what(),
        tree.v,
        tree.s,
        graph_value,
        graph.s,
        err,
        tol
    );
    Ok(())
}

fn config(cases: u32, seed: u64) -> Config {
    Config {
        cases,
        rng_seed: RngSeed::Fixed(seed),
        failure_persistence: None,
        source_file: Some(file!()),
        ..Config::default()
    }
}

/// Runs a property with a fixed seed and prints its statistics.
fn run<S: Strategy>(
    name: &str,
    cases: u32,
    strategy: S,
    test: impl Fn(S::Value, &RefCell<Stats>) -> TestCaseResult,
) where
    S::Value: Debug,
{
    let seed = name.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3)
    });
    let stats = RefCell::new(Stats::default());
    let mut runner = TestRunner::new(config(cases, seed));
    let result = runner.run(&strategy, |v| {
        stats.borrow_mut().cases += 1;
        test(v, &stats)
    });
    stats.borrow().report(name);
    if let Err(e) = result {
        panic!("{name}: {e}");
    }
}

fn env_at(p: &Point) -> impl Fn(Sym) -> f64 + '_ {
    move |s| p[idx(s)]
}

fn bound_env(p: &Point) -> impl Fn(Sym) -> Bound + '_ {
    move |s| Bound::exact(p[idx(s)])
}

// ---------------------------------------------------------------------------
// 2. Simplification preserves value
// ---------------------------------------------------------------------------

#[test]
fn simplification_preserves_value() {
    let strategy = (expr(6), prop::collection::vec(point(), 4));
    run("value", 4000, strategy, |(e, points), stats| {
        let mut g = Graph::new();
        let id = build(&mut g, &e);
        for p in &points {
            let tree: Bound = eval(&e, &bound_env(p));
            let graph_value = g.eval(id, &env_at(p));
            let graph: Bound = eval_graph(&g, id, &bound_env(p));
            compare(stats, &|| format!("{p:?}"), tree, graph_value, graph)?;
        }
        Ok(())
    });
}

// ---------------------------------------------------------------------------
// 3. Derivatives against dual numbers
// ---------------------------------------------------------------------------

fn indicator(a: Sym, b: Sym) -> f64 {
    if a == b { 1.0 } else { 0.0 }
}

#[test]
fn partial_derivatives_match_duals() {
    let strategy = (expr(5), sym(), prop::collection::vec(point(), 3));
    run("first partials", 2000, strategy, |(e, s, points), stats| {
        let mut g = Graph::new();
        let mut d = Differentiator::new();
        let id = build(&mut g, &e);
        let de = d.partial(&mut g, id, s);
        for p in &points {
            let env = |x: Sym| Dual::var(Bound::exact(p[idx(x)]), Bound::exact(indicator(x, s)));
            let tree: Dual<Bound> = eval(&e, &env);
            let graph_value = g.eval(de, &env_at(p));
            let graph: Bound = eval_graph(&g, de, &bound_env(p));
            compare(
                stats,
                &|| format!("d/d{s:?} at {p:?}"),
                tree.d,
                graph_value,
                graph,
            )?;
        }
        Ok(())
    });
}

#[test]
fn second_partials_match_nested_duals() {
    let strategy = (expr(4), sym(), sym(), prop::collection::vec(point(), 3));
    run(
        "second partials",
        1000,
        strategy,
        |(e, s1, s2, points), stats| {
            let mut g = Graph::new();
            let mut d = Differentiator::new();
            let id = build(&mut g, &e);
            let d1 = d.partial(&mut g, id, s1);
            let d12 = d.partial(&mut g, d1, s2);
            for p in &points {
                let env = |x: Sym| {
                    Dual::var(
                        Dual::var(Bound::exact(p[idx(x)]), Bound::exact(indicator(x, s2))),
                        Dual::var(Bound::exact(indicator(x, s1)), Bound::exact(0.0)),
                    )
                };
                let tree: Dual<Dual<Bound>> = eval(&e, &env);
                let graph_value = g.eval(d12, &env_at(p));
                let graph: Bound = eval_graph(&g, d12, &bound_env(p));
                compare(
                    stats,
                    &|| format!("d²/d{s1:?}d{s2:?} at {p:?}"),
                    tree.d.d,
                    graph_value,
                    graph,
                )?;
            }
            Ok(())
        },
    );
}

#[test]
fn directional_derivatives_match_duals() {
    // A seed for each symbol, present or not; seeds are small expressions.
    let seeds = prop::collection::vec(prop::option::weighted(0.6, expr(1)), SYMS.len());
    let strategy = (expr(5), seeds, prop::collection::vec(point(), 3));
    run(
        "directional",
        1000,
        strategy,
        |(e, seeds, points), stats| {
            let mut g = Graph::new();
            let mut d = Differentiator::new();
            let id = build(&mut g, &e);
            let seed_ids: Vec<(Sym, Id)> = SYMS
                .iter()
                .zip(&seeds)
                .filter_map(|(&s, t)| t.as_ref().map(|t| (s, build(&mut g, t))))
                .collect();
            let t = d.tangent(seed_ids);
            let de = d.derive(&mut g, id, t);
            for p in &points {
                let seed_values: Vec<Bound> = seeds
                    .iter()
                    .map(|t| {
                        t.as_ref()
                            .map_or(Bound::exact(0.0), |t| eval(t, &bound_env(p)))
                    })
                    .collect();
                let env = |x: Sym| Dual::var(Bound::exact(p[idx(x)]), seed_values[idx(x)]);
                let tree: Dual<Bound> = eval(&e, &env);
                let graph_value = g.eval(de, &env_at(p));
                let graph: Bound = eval_graph(&g, de, &bound_env(p));
                compare(stats, &|| format!("at {p:?}"), tree.d, graph_value, graph)?;
            }
            Ok(())
        },
    );
}

// ---------------------------------------------------------------------------
// 4. CSE equals no CSE
// ---------------------------------------------------------------------------

#[test]
fn program_equals_graph_eval() {
    let strategy = (
        prop::collection::vec(expr(5), 2..=4),
        prop::collection::vec(point(), 3),
    );
    run("cse", 1000, strategy, |(trees, points), stats| {
        let mut g = Graph::new();
        let mut d = Differentiator::new();
        let built: Vec<Id> = trees.iter().map(|e| build(&mut g, e)).collect();
        // Roots sharing subterms: the trees, their products, sin/cos pairs and
        // a derivative (which reuses the tree's nodes).
        let mut roots = built.clone();
        for w in built.windows(2) {
            roots.push(g.mul(w[0], w[1]));
        }
        let s = g.func(Func::Sin, built[0]);
        let c = g.func(Func::Cos, built[0]);
        roots.push(g.add(s, c));
        roots.push(g.func(Func::Sin, built[1]));
        roots.push(g.func(Func::Cos, built[1]));
        roots.push(d.partial(&mut g, built[0], Sym::Coord(0)));

        let program = Program::new(&g, &roots);

        // One let per distinct non-leaf node, a sin/cos pair sharing one.
        let reachable = g.reachable(&roots);
        let cos_args: HashSet<Id> = reachable
            .iter()
            .filter_map(|&id| match g.node(id) {
                Node::Func(Func::Cos, a) => Some(*a),
                _ => None,
            })
            .collect();
        let non_leaf = reachable
            .iter()
            .filter(|&&id| !matches!(g.node(id), Node::Const(_) | Node::Sym(_)))
            .count();
        let pairs = reachable
            .iter()
            .filter(|&&id| matches!(g.node(id), Node::Func(Func::Sin, a) if cos_args.contains(a)))
            .count();
        prop_assert_eq!(program.lets.len(), non_leaf - pairs);
        prop_assert_eq!(program.locals, non_leaf);

        let mut st = stats.borrow_mut();
        for p in &points {
            let out = program.eval(&env_at(p));
            prop_assert_eq!(out.len(), roots.len());
            for (&r, &o) in roots.iter().zip(&out) {
                let v = g.eval(r, &env_at(p));
                st.checked += 1;
                if v.to_bits() == o.to_bits() || (v.is_nan() && o.is_nan()) {
                    st.exact += 1;
                    continue;
                }
                if v.is_finite() && o.is_finite() {
                    let rel = (v - o).abs() / v.abs().max(1e-300);
                    st.worst_rel_well = st.worst_rel_well.max(rel);
                    prop_assert!(rel <= 1e-12, "root {:?}: program {:e}, graph {:e}", r, o, v);
                } else {
                    prop_assert!(false, "root {:?}: program {:e}, graph {:e}", r, o, v);
                }
            }
        }
        // The emitted form shares partial sums between sums: the same
        // values up to the rounding of regrouped additions, which the
        // graph's running error bound covers (tolerance rule above).
        let optimized = Program::optimized(&g, &roots);
        prop_assert!(optimized.op_count() <= program.op_count());
        for p in &points {
            let out = optimized.eval(&env_at(p));
            for (&r, &o) in roots.iter().zip(&out) {
                let b: Bound = eval_graph(&g, r, &bound_env(p));
                if !b.v.is_finite() || !b.s.is_finite() || b.too_rough() {
                    continue;
                }
                if o.to_bits() == b.v.to_bits() {
                    continue;
                }
                let tol = K * U * 2.0 * b.s;
                prop_assert!(
                    (o - b.v).abs() <= tol,
                    "root {:?}: optimized program {:e}, graph {:e} ± {:e}",
                    r,
                    o,
                    b.v,
                    tol
                );
            }
        }
        // A restriction to some of the outputs (each alone, every other one)
        // computes them with the same operations: the same bits, no more
        // work, and no `let` that no kept output reads.
        let full: Vec<Vec<f64>> = points.iter().map(|p| optimized.eval(&env_at(p))).collect();
        let mut subsets: Vec<Vec<usize>> = (0..roots.len()).map(|i| vec![i]).collect();
        subsets.push((0..roots.len()).step_by(2).collect());
        for keep in &subsets {
            let part = optimized.restrict(keep);
            prop_assert!(part.op_count() <= optimized.op_count());
            prop_assert!(part.uses.iter().zip(&optimized.uses).all(|(a, b)| a <= b));
            for l in &part.lets {
                prop_assert!(l.targets.iter().any(|&t| part.uses[t] > 0), "dead let kept");
            }
            for (p, all) in points.iter().zip(&full) {
                let out = part.eval(&env_at(p));
                for (&k, &o) in keep.iter().zip(&out) {
                    prop_assert!(
                        o.to_bits() == all[k].to_bits() || (o.is_nan() && all[k].is_nan()),
                        "output {}: restricted {:e}, whole {:e}",
                        k,
                        o,
                        all[k]
                    );
                }
            }
        }
        Ok(())
    });
}

// ---------------------------------------------------------------------------
// 5. Canonical-form invariants
// ---------------------------------------------------------------------------

/// True if every number stored below `id` is finite (identities like
/// `x − x = 0` need not hold for infinite or NaN coefficients).
fn all_finite(g: &Graph, id: Id) -> bool {
    g.reachable(&[id]).iter().all(|&n| match g.node(n) {
        Node::Const(c) => c.get().is_finite(),
        Node::Add(c, terms) => {
            c.get().is_finite() && terms.iter().all(|(_, k)| k.get().is_finite())
        }
        _ => true,
    })
}

#[test]
fn canonical_identities() {
    let strategy = (expr(5), expr(3), num());
    run("identities", 2000, strategy, |(e, a, k), stats| {
        let mut g = Graph::new();
        let x = build(&mut g, &e);
        let len = g.len();
        // Hash-consing: building the same tree again creates nothing.
        prop_assert_eq!(build(&mut g, &e), x);
        prop_assert_eq!(g.len(), len);
        if !all_finite(&g, x) {
            return Ok(());
        }
        let zero = g.constant(0.0);
        let one = g.constant(1.0);

        let d = g.sub(x, x);
        prop_assert!(g.is_zero(d), "x - x = {:?}", g.node(d));
        prop_assert_eq!(g.add(x, zero), x);
        prop_assert_eq!(g.add(zero, x), x);
        prop_assert_eq!(g.mul(one, x), x);
        prop_assert_eq!(g.mul(x, one), x);
        let z = g.mul(zero, x);
        prop_assert!(g.is_zero(z), "0·x = {:?}", g.node(z));
        if g.as_const(x) != Some(0.0) {
            let q = g.div(x, x);
            let r = g.as_const(q);
            if r != Some(1.0) {
                stats.borrow_mut().inexact_quotients += 1;
            }
            // x·x⁻¹ cancels symbolically; a numeric coefficient k of x leaves
            // k·k⁻¹, which rounds to within an ulp of 1.
            prop_assert!(
                r.is_some_and(|r| (r - 1.0).abs() <= f64::EPSILON),
                "x/x = {:?}",
                g.node(q)
            );
        }

        // sin²u + cos²u = 1, and k·A·sin²u + k·A·cos²u = k·A.
        let s = g.func(Func::Sin, x);
        let c = g.func(Func::Cos, x);
        let s2 = g.powi(s, 2);
        let c2 = g.powi(c, 2);
        let sum = g.add(s2, c2);
        if g.as_const(x).is_some() {
            let v = g.as_const(sum).expect("constant");
            prop_assert!((v - 1.0).abs() <= 2.0 * f64::EPSILON, "{}", v);
            return Ok(());
        }
        prop_assert_eq!(
            g.as_const(sum),
            Some(1.0),
            "sin² + cos² = {:?}",
            g.node(sum)
        );

        let a = build(&mut g, &a);
        let Node::Func(Func::Cos, m) = *g.node(c) else {
            return Err(TestCaseError::fail(format!("cos u is {:?}", g.node(c))));
        };
        // The rewrite looks at the factors of each term, so A must not
        // contain sin m or cos m itself.
        let touches = g
            .reachable(&[a])
            .iter()
            .any(|&n| matches!(g.node(n), Node::Func(Func::Sin | Func::Cos, arg) if *arg == m));
        if all_finite(&g, a) && !touches && k != 0.0 {
            let as2 = g.mul(a, s2);
            let ac2 = g.mul(a, c2);
            let lhs = g.sum(&[(as2, k), (ac2, k)]);
            let rhs = g.scale(a, k);
            prop_assert_eq!(
                lhs,
                rhs,
                "k·A·sin²u + k·A·cos²u = {:?}, k·A = {:?}",
                g.node(lhs),
                g.node(rhs)
            );
        }
        Ok(())
    });
}

/// Builds trees, their partials and a time derivative: a fixed sequence of
/// operations.
fn build_sequence(trees: &[E]) -> (Graph, Vec<Id>) {
    let mut g = Graph::new();
    let mut d = Differentiator::new();
    let mut ids = Vec::new();
    for e in trees {
        let id = build(&mut g, e);
        ids.push(id);
        ids.push(d.partial(&mut g, id, Sym::Coord(0)));
        let one = g.constant(1.0);
        let v0 = g.sym(Sym::Vel(0));
        let v1 = g.sym(Sym::Vel(1));
        let t = d.tangent(vec![
            (Sym::Time, one),
            (Sym::Coord(0), v0),
            (Sym::Coord(1), v1),
        ]);
        ids.push(d.derive(&mut g, id, t));
    }
    (g, ids)
}

#[test]
fn construction_is_deterministic() {
    let strategy = prop::collection::vec(expr(5), 1..=4);
    run("determinism", 500, strategy, |trees, _| {
        let (g1, ids1) = build_sequence(&trees);
        let (g2, ids2) = build_sequence(&trees);
        prop_assert_eq!(&ids1, &ids2);
        prop_assert_eq!(g1.len(), g2.len());
        for i in 0..g1.len() as u32 {
            prop_assert_eq!(g1.node(Id(i)), g2.node(Id(i)));
        }
        Ok(())
    });
}

// ---------------------------------------------------------------------------
// 6. Lagrange's equations against nested duals
// ---------------------------------------------------------------------------

/// A point mass: its mass and the components of its position, functions of
/// t, q and the parameters.
type Mass = (f64, Vec<E>);

#[derive(Debug, Clone)]
struct System {
    n: usize,
    masses: Vec<Mass>,
    potential: E,
    states: Vec<State>,
}

#[derive(Debug, Clone)]
struct State {
    q: Vec<f64>,
    qd: Vec<f64>,
    t: f64,
    params: [f64; 2],
}

/// Trig/polynomial trees in q₀..qₙ₋₁ (plus t and parameters, rarely).
fn position(n: usize) -> BoxedStrategy<E> {
    let leaf = prop_oneof![
        4 => (0..n as u32).prop_map(|i| E::Sym(Sym::Coord(i))),
        2 => (-2.0f64..2.0).prop_map(E::Num),
        1 => (0u32..2).prop_map(|i| E::Sym(Sym::Param(i))),
        1 => Just(E::Sym(Sym::Time)),
    ];
    leaf.prop_recursive(3, 16, 2, |inner| {
        let b = || inner.clone();
        prop_oneof![
            3 => (b(), b()).prop_map(|(x, y)| E::Add(bx(x), bx(y))),
            1 => (b(), b()).prop_map(|(x, y)| E::Sub(bx(x), bx(y))),
            2 => (b(), b()).prop_map(|(x, y)| E::Mul(bx(x), bx(y))),
            2 => b().prop_map(|x| E::F(Func::Sin, bx(x))),
            2 => b().prop_map(|x| E::F(Func::Cos, bx(x))),
            1 => (b(), 2i32..=3).prop_map(|(x, k)| E::Powi(bx(x), k)),
        ]
    })
    .boxed()
}

fn system() -> impl Strategy<Value = System> {
    (1usize..=3).prop_flat_map(|n| {
        let mass = (0.5f64..2.0, prop::collection::vec(position(n), 2..=3));
        let state = (
            prop::collection::vec(-2.0f64..2.0, n),
            prop::collection::vec(-2.0f64..2.0, n),
            -1.0f64..1.0,
            prop::array::uniform2(-2.0f64..2.0),
        )
            .prop_map(|(q, qd, t, params)| State { q, qd, t, params });
        (
            prop::collection::vec(mass, 1..=3),
            position(n),
            prop::collection::vec(state, 2),
        )
            .prop_map(move |(masses, potential, states)| System {
                n,
                masses,
                potential,
                states,
            })
    })
}

/// L = Σ ½ m |ṗ|² − V with ṗ by duals along (t: 1, q: q̇), in any scalar type.
fn lagrangian<S: Scalar>(sys: &System, q: &[S], qd: &[S], t: S, params: &[f64; 2]) -> S {
    let motion = |s: Sym| -> Dual<S> {
        match s {
            Sym::Coord(i) => Dual::var(q[i as usize], qd[i as usize]),
            Sym::Time => Dual::var(t, S::cst(1.0)),
            Sym::Param(j) => Dual::cst(params[j as usize]),
            other => panic!("{other:?} in a position"),
        }
    };
    let mut kinetic = S::cst(0.0);
    for (m, components) in &sys.masses {
        for c in components {
            let v = eval::<Dual<S>>(c, &motion).d;
            kinetic = kinetic.add(S::cst(0.5 * m).mul(v.mul(v)));
        }
    }
    let at = |s: Sym| -> S {
        match s {
            Sym::Coord(i) => q[i as usize],
            Sym::Time => t,
            Sym::Param(j) => S::cst(params[j as usize]),
            other => panic!("{other:?} in the potential"),
        }
    };
    kinetic.sub(eval(&sys.potential, &at))
}

type D2 = Dual<Dual<Bound>>;

/// A second-order variable: value `x`, outer seed `a`, inner seed `b`.
fn var2(x: f64, a: f64, b: f64) -> D2 {
    Dual::var(
        Dual::var(Bound::exact(x), Bound::exact(b)),
        Dual::var(Bound::exact(a), Bound::exact(0.0)),
    )
}

/// L at a state with seeds `(outer, inner)` on q, q̇ and t.
fn lagrangian_seeded(
    sys: &System,
    st: &State,
    q_seed: &dyn Fn(usize) -> (f64, f64),
    qd_seed: &dyn Fn(usize) -> (f64, f64),
    t_seed: (f64, f64),
) -> D2 {
    let q: Vec<D2> = (0..sys.n)
        .map(|k| var2(st.q[k], q_seed(k).0, q_seed(k).1))
        .collect();
    let qd: Vec<D2> = (0..sys.n)
        .map(|k| var2(st.qd[k], qd_seed(k).0, qd_seed(k).1))
        .collect();
    let t = var2(st.t, t_seed.0, t_seed.1);
    lagrangian(sys, &q, &qd, t, &st.params)
}

fn unit(k: usize, i: usize) -> f64 {
    if k == i { 1.0 } else { 0.0 }
}

#[test]
fn lagrange_matches_nested_duals() {
    run("lagrange", 1000, system(), |sys, stats| {
        let n = sys.n;
        let mut g = Graph::new();
        let mut d = Differentiator::new();
        let one = g.constant(1.0);
        let mut seeds = vec![(Sym::Time, one)];
        for i in 0..n as u32 {
            let v = g.sym(Sym::Vel(i));
            seeds.push((Sym::Coord(i), v));
        }
        let along = d.tangent(seeds);
        let mut terms = Vec::new();
        for (m, components) in &sys.masses {
            for c in components {
                let p = build(&mut g, c);
                let v = d.derive(&mut g, p, along);
                terms.push((g.powi(v, 2), 0.5 * m));
            }
        }
        let kinetic = g.sum(&terms);
        let potential = build(&mut g, &sys.potential);
        let decl = Declaration {
            coordinates: n,
            kinetic,
            potential,
            forces: Forces::None,
            dissipation: None,
        };
        let eq = match lagrange::derive(&mut g, &mut d, &decl) {
            Ok(eq) => eq,
            Err(e) => return Err(TestCaseError::fail(format!("derive failed: {e:?}"))),
        };
        for i in 0..n {
            for j in 0..n {
                prop_assert_eq!(eq.mass[i][j], eq.mass[j][i], "M not symmetric");
            }
        }
        for st in &sys.states {
            let env = |s: Sym| -> f64 {
                match s {
                    Sym::Coord(i) => st.q[i as usize],
                    Sym::Vel(i) => st.qd[i as usize],
                    Sym::Time => st.t,
                    Sym::Param(j) => st.params[j as usize],
                    Sym::Input(_) => panic!("no inputs"),
                }
            };
            let benv = |s: Sym| Bound::exact(env(s));
            let none = |_: usize| (0.0, 0.0);
            for i in 0..n {
                for j in 0..n {
                    // M_ij = ∂²L/∂q̇_i∂q̇_j.
                    let l = lagrangian_seeded(
                        &sys,
                        st,
                        &none,
                        &|k| (unit(k, i), unit(k, j)),
                        (0.0, 0.0),
                    );
                    let m = eq.mass[i][j];
                    let value = g.eval(m, &env);
                    prop_assert_eq!(
                        value.to_bits(),
                        g.eval(eq.mass[j][i], &env).to_bits(),
                        "M values not symmetric"
                    );
                    let bound: Bound = eval_graph(&g, m, &benv);
                    compare(
                        stats,
                        &|| format!("M[{i}][{j}] at {st:?}"),
                        l.d.d,
                        value,
                        bound,
                    )?;
                }
                // f_i = ∂L/∂q_i − Σ_j ∂²L/∂q̇_i∂q_j q̇_j − ∂²L/∂q̇_i∂t.
                let dl_dq = lagrangian_seeded(&sys, st, &|k| (0.0, unit(k, i)), &none, (0.0, 0.0))
                    .v
                    .d;
                let mut f = dl_dq;
                for j in 0..n {
                    let l = lagrangian_seeded(
                        &sys,
                        st,
                        &|k| (0.0, unit(k, j)),
                        &|k| (unit(k, i), 0.0),
                        (0.0, 0.0),
                    );
                    f = f.sub(l.d.d.mul(Bound::exact(st.qd[j])));
                }
                let l = lagrangian_seeded(&sys, st, &none, &|k| (unit(k, i), 0.0), (0.0, 1.0));
                f = f.sub(l.d.d);
                let value = g.eval(eq.forcing[i], &env);
                let bound: Bound = eval_graph(&g, eq.forcing[i], &benv);
                compare(stats, &|| format!("f[{i}] at {st:?}"), f, value, bound)?;
            }
        }
        Ok(())
    });
}

// ---------------------------------------------------------------------------
// Bugs found (minimal reproductions)
// ---------------------------------------------------------------------------

/// `(49·x)/(49·x)` used to fold the coefficients as `49 · 49⁻¹`, which rounds
/// to 0.9999999999999999. Products now keep numeric factors as powers of
/// each number, so they cancel exactly.
#[test]
fn scaled_quotient_is_one() {
    let mut g = Graph::new();
    let x = g.sym(Sym::Coord(0));
    let a = g.scale(x, 49.0);
    let q = g.div(a, a);
    assert_eq!(g.as_const(q), Some(1.0), "{:?}", g.node(q));
}

/// `49·(x/49)` is `0.9999999999999999·x`: coefficients are `f64`, not
/// rationals, and 1/49 is not representable. A known limitation.
#[test]
#[ignore = "limitation: coefficients are f64, not exact rationals"]
fn scaled_reciprocal_coefficient_is_exact() {
    let mut g = Graph::new();
    let x = g.sym(Sym::Coord(0));
    let b = g.scale(x, 1.0 / 49.0);
    let c = g.scale(b, 49.0);
    assert_eq!(c, x, "{:?}", g.node(c));
}

/// `powi` keeps exponents up to 64 in a product, and nesting multiplies them:
/// `(x^64)^64…` six times is x^(2³⁶), beyond i32. It used to overflow (a
/// panic in debug builds, the constant 1 in release); such exponents now
/// become a general power.
#[test]
fn nested_powi_does_not_overflow_the_exponent() {
    let mut g = Graph::new();
    let mut x = g.sym(Sym::Coord(0));
    for _ in 0..6 {
        x = g.powi(x, 64);
    }
    assert_eq!(g.eval(x, &|_| 0.5), 0.0);
}
