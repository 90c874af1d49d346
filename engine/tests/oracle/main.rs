//! The whole expansion against automatic differentiation, over random systems.
//!
//! Each case is a random declaration, run through [`Derived::new`] as the
//! attribute macro would run it (tokens in, graph out, no rustc), whose M, f,
//! Q, T and V are evaluated at random states and compared with the same
//! quantities computed from T and V alone by forward-mode automatic
//! differentiation with `num-dual`, which knows nothing of the engine:
//!
//! - M = ∂²T/∂q̇²;
//! - f = Q + ∂L/∂q − (∂²L/∂q̇∂q) q̇ − ∂²L/∂q̇∂t, with L = T − V.
//!
//! The q̈ of the solve `accelerations` writes out (`solve.rs`, run on the
//! engine's M and f) must solve the oracle's M q̈ = f to a residual bound
//! stated where it is checked; a 1e-8 relative error in one component of q̈
//! fails it.
//!
//! # What is generated
//!
//! 1 to 4 coordinates `q0..`, 0 to 2 inputs `u0..`, and scalar `f64` fields
//! (the parameters, `Sym::Param` in field order): a mass `m_b` per body, a
//! stiffness `k_i` per coordinate, an inertia `j_r` per rotor and 1 to 3 free
//! constants `c_k`. Scalar expressions are random trees ([`E`]) of constants,
//! parameters, coordinates and (in half of the systems) time, with `+ − ×`,
//! negation, `sin`, `cos`, `tanh`, `atan`, `powi(2 | 3)`, `sqrt(1 + x²)`,
//! `1/(1 + x²)` and `a/(1 + b²)`, nested up to five levels (see [`tame`] for
//! the one rewrite applied to them). A system has
//!
//! - 1 to 3 bodies, each `let p_b = [x, y, z]` of such trees, or
//!   `p_{b−1} + [x, y, z]` (a chain);
//! - `kinetic = Σ ½ m_b |dt(p_b)|² + Σ ½ k_i q̇ᵢ² + Σ ½ j_r (1 + w_r²) dt(s_r)²
//!   (+ a(q, t) q̇ᵢ)`: every quadratic part is positive semi-definite and the
//!   `k_i` (≥ 0.05) make M positive definite; the optional term linear in q̇
//!   is gyroscopic (it contributes to f, not to M);
//! - `potential =` a random tree;
//! - no forces, `forces = [..]` of trees that also read the velocities
//!   `dt(qᵢ)` and the inputs, or `power = Σ Qᵢ dt(qᵢ)` with Qᵢ of q, t and the
//!   inputs;
//! - optionally `dissipation = ½ (Σ aᵢ(q, t) dt(qᵢ))²`.
//!
//! # The oracle
//!
//! T and V are written once, generically over a `DualNum<f64>` scalar, from
//! the trees. The body velocities dt(p_b) = (∂p_b/∂q) q̇ + ∂p_b/∂t come from
//! one dual number per coordinate, qⱼ + ε q̇ⱼ and t + ε, nested inside
//! hyper-dual numbers (`Dual<HyperDual64, f64>`); a hyper-dual evaluation with
//! its two directions on the stacked variables z = (q, q̇, t) gives one second
//! partial ∂²/∂z_a∂z_b and the gradient along z_a. M needs the pairs
//! (q̇ᵢ, q̇ⱼ), j ≥ i; f the pairs (qⱼ, q̇ᵢ) and (t, q̇ᵢ). Q is the force trees
//! evaluated directly, minus ∂D/∂q̇ᵢ by a dual number.
//!
//! # Tolerance
//!
//! Both sides are double-precision evaluations of the same exact quantity at
//! the same inputs, so they differ only by rounding, which is relative to the
//! magnitude of the terms summed (not of the result, which may cancel). The
//! check is `|engine − oracle| ≤ 1e-10 · scale`, where `scale` is:
//!
//! - M[i][j]: √(M[i][i] M[j][j]) of the oracle. M is a sum of positive
//!   semi-definite contributions (m_b JᵀJ, k_i, j_r (1 + w²) ∇s∇sᵀ), and by
//!   Cauchy–Schwarz the sum of the magnitudes of all of their [i][j] terms is
//!   at most √(M[i][i] M[j][j]).
//! - f[i]: |Qᵢ| + |∂T/∂qᵢ| + |∂V/∂qᵢ| + Σⱼ |∂²L/∂q̇ᵢ∂qⱼ q̇ⱼ| + |∂²L/∂q̇ᵢ∂t|, the
//!   magnitudes of the terms of the formula above (with the scale of Q below).
//! - Q, T, V: a first-order magnitude of the tree, [`mag`] (sums add the
//!   magnitudes of their operands, products multiply them, a function adds
//!   |f'(x)|·mag(x) to |f(x)|), the usual running error bound divided by the
//!   unit roundoff; T sums the magnitudes of its terms.
//!
//! 1e-10 is about 4.5·10⁵ units of roundoff of that scale: far above the
//! rounding differences of these shallow trees, far below any wrong term. The
//! test prints the worst `|engine − oracle| / scale` it saw: below 1e-14 with
//! the fixed seed, at most 3e-12 over seven more seeds of 3,000 systems
//! each (`ORACLE_SEED`, `ORACLE_SYSTEMS`). The
//! largest ones are the oracle's own cancellations inside the trees, which
//! the scales above do not see: `((q0 + q2) − q0) − sin(q2)` at small q2 is
//! evaluated as written by the oracle, while the engine has simplified it to
//! `q2 − sin(q2)`. (Large arguments of `sin`, `cos` and `tanh`, the other
//! source, are kept out by [`tame`].)
//!
//! Every generated declaration is valid, so an engine error is a failure of
//! the case, not a skip; the test counts systems, states and rejections, and
//! proptest shrinks any failing system. The run uses a fixed RNG seed:
//! 1,000 systems of 8 states each, a few seconds.

//!
//! The random expressions are `expressions.rs`, the random systems and their
//! declarations `systems.rs`, the automatic-differentiation side `ad.rs`; the
//! property is below.

mod ad;
mod expressions;
mod systems;

use std::cell::RefCell;

use lagrangian_engine::Derived;
use lagrangian_engine::expr::{Id, Sym};
use num_dual::{Dual, Dual64, DualNum, HyperDual64};
use proc_macro2::{Literal, TokenStream};
use proptest::prelude::*;
use proptest::strategy::Union;
use proptest::test_runner::{Config, RngSeed, TestCaseError, TestRunner};
use quote::{format_ident, quote};

/// Relative tolerance on every compared quantity (see the module docs).
const TOL: f64 = 1e-10;
/// Random systems per run (`ORACLE_SYSTEMS` overrides it, for long runs).
const SYSTEMS: u32 = 1000;
/// The RNG seed (`ORACLE_SEED` overrides it).
const SEED: u64 = 0x5ac1e;
/// Random states (with fresh parameter values) per system.
const STATES: usize = 8;
/// Recursion depth of the random trees.
const DEPTH: u32 = 5;

use ad::*;
use expressions::*;
use systems::*;

#[derive(Default, Debug)]
struct Stats {
    systems: usize,
    states: usize,
    rejected: usize,
    /// Systems by coordinate count 1..=4.
    by_n: [usize; 4],
    /// Graph nodes of the largest system.
    max_nodes: usize,
    /// Worst `|engine − oracle| / scale` of each quantity.
    worst_mass: f64,
    worst_forcing: f64,
    worst_other: f64,
    /// Worst q̈ residual as a fraction of its bound.
    worst_accel: f64,
}

fn check(
    what: &str,
    got: f64,
    (want, scale): (f64, f64),
    worst: &mut f64,
) -> Result<(), TestCaseError> {
    let err = (got - want).abs();
    // Written so that a NaN anywhere fails.
    let within = err <= TOL * scale;
    if !within {
        return Err(TestCaseError::fail(format!(
            "{what}: engine {got:e}, oracle {want:e}, difference {err:e} > {TOL:e} * scale {scale:e}"
        )));
    }
    if scale > 0.0 {
        *worst = worst.max(err / scale);
    }
    Ok(())
}

fn run_system(sys: &System, states: &[State], stats: &RefCell<Stats>) -> Result<(), TestCaseError> {
    let n = sys.n;
    let (attr, item) = declaration(sys);
    let d = match Derived::new(attr.clone(), item) {
        Ok(d) => d,
        Err(f) => {
            stats.borrow_mut().rejected += 1;
            return Err(TestCaseError::fail(format!(
                "engine rejected a valid declaration: {}\n{attr}",
                f.error
            )));
        }
    };
    let (g, eq) = (&d.graph, &d.equations);
    prop_assert_eq!(eq.mass.dim(), n);
    prop_assert_eq!(eq.forcing.len(), n);
    prop_assert_eq!(eq.forces.len(), n);
    for i in 0..n {
        for j in 0..n {
            prop_assert_eq!(eq.mass[(i, j)], eq.mass[(j, i)], "M is not symmetric");
        }
    }
    {
        let mut s = stats.borrow_mut();
        s.systems += 1;
        s.by_n[n - 1] += 1;
        s.max_nodes = s.max_nodes.max(g.len());
    }
    let mut roots: Vec<Id> = eq.mass.to_dense().concat();
    roots.extend(&eq.forcing);
    roots.extend(&eq.forces);
    roots.extend([eq.kinetic, eq.potential]);
    for st in states {
        prop_assert_eq!(st.p.len(), sys.params());
        let env = |s: Sym| match s {
            Sym::Param(i) => st.p[i as usize],
            Sym::Coord(i) => st.q[i as usize],
            Sym::Vel(i) => st.qd[i as usize],
            Sym::Input(i) => st.u[i as usize],
            Sym::Time => st.t,
            Sym::Var(_) => f64::NAN,
        };
        let all = g.eval_all(&roots, &env);
        let at = |id: Id| all[id.0 as usize];
        let want = oracle(sys, st);
        let mut s = stats.borrow_mut();
        let s = &mut *s;
        s.states += 1;
        let ctx = |q: &str| format!("{q} at {st:?}\n{attr}");
        check(&ctx("T"), at(eq.kinetic), want.kinetic, &mut s.worst_other)?;
        check(
            &ctx("V"),
            at(eq.potential),
            want.potential,
            &mut s.worst_other,
        )?;
        for i in 0..n {
            check(
                &ctx(&format!("Q[{i}]")),
                at(eq.forces[i]),
                want.forces[i],
                &mut s.worst_other,
            )?;
            for j in 0..n {
                check(
                    &ctx(&format!("M[{i}][{j}]")),
                    at(eq.mass[(i, j)]),
                    want.mass[i][j],
                    &mut s.worst_mass,
                )?;
            }
            check(
                &ctx(&format!("f[{i}]")),
                at(eq.forcing[i]),
                want.forcing[i],
                &mut s.worst_forcing,
            )?;
        }
        // q̈ by the solve `accelerations` writes out, from the engine's M and
        // f (a structurally zero entry read would be NaN and fail), solves
        // the oracle's M q̈ = f: row i's residual is within TOL of the
        // oracle's scales (M and f agree to that) plus 1e-13 of |M||q̈| + |f|
        // (a backward-stable solve, n ≤ 4), whatever the conditioning.
        let plan = d.solve_plan().expect("n ≤ 4 is always written out");
        let mass = |i: usize, j: usize| {
            let id = eq.mass[(i, j)];
            if g.is_zero(id) { f64::NAN } else { at(id) }
        };
        let f: Vec<f64> = eq.forcing.iter().map(|&id| at(id)).collect();
        let Ok(a) = plan.eval(&mass, &f) else {
            return Err(TestCaseError::fail(ctx("the written-out solve failed")));
        };
        for i in 0..n {
            let residual =
                (0..n).map(|j| want.mass[i][j].0 * a[j]).sum::<f64>() - want.forcing[i].0;
            let scale =
                (0..n).map(|j| want.mass[i][j].1 * a[j].abs()).sum::<f64>() + want.forcing[i].1;
            let size = (0..n)
                .map(|j| (want.mass[i][j].0 * a[j]).abs())
                .sum::<f64>()
                + want.forcing[i].0.abs();
            let bound = TOL * scale + 1e-13 * size;
            // Written so that a NaN fails.
            let within = residual.abs() <= bound;
            if !within {
                return Err(TestCaseError::fail(ctx(&format!(
                    "q̈ residual of row {i}: {residual:e} > {bound:e} (q̈ = {a:?})"
                ))));
            }
            if bound > 0.0 {
                s.worst_accel = s.worst_accel.max(residual.abs() / bound);
            }
        }
    }
    Ok(())
}

#[test]
fn random_systems_match_automatic_differentiation() {
    let start = std::time::Instant::now();
    let stats = RefCell::new(Stats::default());
    let var = |name: &str| std::env::var(name).ok().and_then(|v| v.parse().ok());
    let seed = var("ORACLE_SEED").unwrap_or(SEED);
    let cases = var("ORACLE_SYSTEMS").map_or(SYSTEMS, |n: u64| n as u32);
    let mut runner = TestRunner::new(Config {
        cases,
        rng_seed: RngSeed::Fixed(seed),
        failure_persistence: None,
        source_file: Some(file!()),
        ..Config::default()
    });
    let result = runner.run(&system(), |(sys, states)| run_system(&sys, &states, &stats));
    let s = stats.borrow();
    eprintln!(
        "oracle (seed {seed}): {} systems ({:?} with 1..=4 coordinates), {} states, {} rejected, \
         largest graph {} nodes; worst |engine - oracle|/scale: M {:.1e}, f {:.1e}, \
         Q/T/V {:.1e}; worst q̈ residual {:.1e} of its bound; {:.1?}",
        s.systems,
        s.by_n,
        s.states,
        s.rejected,
        s.max_nodes,
        s.worst_mass,
        s.worst_forcing,
        s.worst_other,
        s.worst_accel,
        start.elapsed()
    );
    if let Err(e) = result {
        eprintln!("(the counts above include proptest's shrinking steps)");
        panic!("{e}");
    }
    assert_eq!(s.rejected, 0);
}
