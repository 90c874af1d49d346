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

//!
//! The shared parts are `trees.rs` (the random expressions and their direct
//! evaluation), `scalars.rs` (f64, error bounds, dual numbers) and the runner
//! below; each property is a file of its own.

mod canonical;
mod derivatives;
mod lagrange_equations;
mod scalars;
mod trees;
mod values;

use std::cell::RefCell;
use std::collections::HashSet;
use std::fmt::Debug;

use lagrangian_engine::diff::Differentiator;
use lagrangian_engine::emit::Program;
use lagrangian_engine::expr::{Func, Graph, Id, Node, Sym};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed, TestCaseResult, TestRunner};

/// Unit roundoff.
const U: f64 = f64::EPSILON / 2.0;
/// Safety factor on the first-order error bound.
const K: f64 = 1024.0;
/// Largest relative error bound `K·u·s/|v|` an operand of a non-linear
/// operation may carry before the point counts as ill-conditioned.
const NONLINEAR_LIMIT: f64 = 1e-3;

use scalars::*;
use trees::*;

#[derive(Debug, Default)]
pub(crate) struct Stats {
    pub(crate) cases: u64,
    pub(crate) checked: u64,
    pub(crate) not_finite: u64,
    pub(crate) ill_conditioned: u64,
    /// Worst |graph − tree| / (u·(s_tree + s_graph)).
    pub(crate) worst_units: f64,
    /// Worst |graph − tree| / max(|tree|, 1e-300) among points with a
    /// condition number (s_tree + s_graph)/|tree| below 10.
    pub(crate) worst_rel_well: f64,
    /// Worst |graph − tree| / (s_tree + s_graph) over all points.
    pub(crate) worst_rel_scale: f64,
    pub(crate) exact: u64,
    /// Quotients `x/x` that folded to a constant other than exactly 1.
    pub(crate) inexact_quotients: u64,
}

impl Stats {
    pub(crate) fn report(&self, name: &str) {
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
pub(crate) fn compare(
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

pub(crate) fn config(cases: u32, seed: u64) -> Config {
    Config {
        cases,
        rng_seed: RngSeed::Fixed(seed),
        failure_persistence: None,
        source_file: Some(file!()),
        ..Config::default()
    }
}

/// Runs a property with a fixed seed and prints its statistics.
pub(crate) fn run<S: Strategy>(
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
    // Skipped points must stay the exception: of the values a property
    // compares, at least 90 % are checked (measured: 92.6 % for `value`,
    // 93.7 % to 100 % for the others), and at least one per case (measured:
    // 2.8 to 27.3).
    let st = stats.borrow();
    let seen = st.checked + st.not_finite + st.ill_conditioned;
    if seen > 0 {
        assert!(
            st.checked * 10 >= seen * 9,
            "{name}: only {} of {seen} values checked",
            st.checked
        );
        assert!(
            st.checked >= st.cases,
            "{name}: {} values checked in {} cases",
            st.checked,
            st.cases
        );
    }
}

pub(crate) fn env_at(p: &Point) -> impl Fn(Sym) -> f64 + '_ {
    move |s| p[idx(s)]
}

pub(crate) fn bound_env(p: &Point) -> impl Fn(Sym) -> Bound + '_ {
    move |s| Bound::exact(p[idx(s)])
}
