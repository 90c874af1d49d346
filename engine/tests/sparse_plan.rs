//! The planner of the written-out solve (`engine/src/solve.rs`) costs
//! O(nnz + fill) and no longer stops at 200 coordinates (issue 14): the
//! same plans as the O(N³) planner it replaced (kept here, verbatim, as the
//! reference) on random patterns of every density, large sparse patterns
//! planned in linear time, a dense one refused within its bound, and
//! through the expansion a diagonal M of 1000 coordinates written out as
//! 1000 divisions.

// The reference is the old planner as it was, index loops and all.
#![allow(clippy::needless_range_loop)]

use std::time::{Duration, Instant};

use lagrangian_engine::Derived;
use lagrangian_engine::expand::{MAX_WRITTEN_SOLVE_OPS, written_solve_bound};
use lagrangian_engine::solve::{SpdSolve, Step, Value};
use proc_macro2::{Literal, TokenStream};
use quote::quote;

/// SplitMix64, numbers in [0, 1).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// The planner before this change (`SpdSolve::plan` at 86d51fd), dense
/// bookkeeping: the reference the sparse one must agree with step by step.
/// Plans the solve for an `n × n` M whose entry (i, j) may be nonzero when
/// `nonzero(i, j)` (asked for i > j only; the diagonal is taken nonzero).
fn reference_plan(n: usize, nonzero: &dyn Fn(usize, usize) -> bool) -> SpdSolve {
    // Pattern in declaration order, symmetric, without the diagonal.
    let adj: Vec<Vec<bool>> = (0..n)
        .map(|i| {
            (0..n)
                .map(|j| i != j && nonzero(i.max(j), i.min(j)))
                .collect()
        })
        .collect();
    // Greedy minimum degree on the elimination graph: eliminating a node
    // joins its remaining neighbours into a clique (that is the fill).
    let mut order = Vec::with_capacity(n);
    let mut gone = vec![false; n];
    let mut elim = adj.clone();
    for _ in 0..n {
        let degree = |v: usize| (0..n).filter(|&w| !gone[w] && elim[v][w]).count();
        // Ties go to the node with fewer couplings in M itself: a hub
        // goes after all its tips, whose pivots are then independent.
        let v = (0..n)
            .filter(|&v| !gone[v])
            .min_by_key(|&v| (degree(v), adj[v].iter().filter(|&&x| x).count(), v))
            .expect("a node is left");
        let nbrs: Vec<usize> = (0..n).filter(|&w| !gone[w] && elim[v][w]).collect();
        for &a in &nbrs {
            for &b in &nbrs {
                if a != b {
                    elim[a][b] = true;
                }
            }
        }
        gone[v] = true;
        order.push(v);
    }
    // Symbolic factorization in the permuted order: L(i, j), i > j, can be
    // nonzero when M(i, j) can or some k < j has L(i, k) and L(j, k).
    let mass = |pi: usize, pj: usize| {
        let (a, b) = (order[pi], order[pj]);
        Value::Mass(a.max(b), a.min(b))
    };
    let mut nz = vec![vec![false; n]; n];
    for j in 0..n {
        for i in j + 1..n {
            nz[i][j] = adj[order[i]][order[j]] || (0..j).any(|k| nz[i][k] && nz[j][k]);
        }
    }
    let mut steps = Vec::new();
    let mut slots = 0;
    let mut fresh = || {
        slots += 1;
        slots - 1
    };
    // w[i][j] = L(i, j)·dⱼ and l[i][j] = L(i, j), for the nonzero ones.
    let mut w = vec![vec![usize::MAX; n]; n];
    let mut l = vec![vec![usize::MAX; n]; n];
    let mut recip = vec![usize::MAX; n];
    for j in 0..n {
        let d = fresh();
        let terms = (0..j)
            .filter(|&k| nz[j][k])
            .map(|k| (w[j][k], l[j][k]))
            .collect();
        steps.push(Step::Reduce {
            dst: d,
            base: mass(j, j),
            terms,
        });
        let r = fresh();
        steps.push(Step::Pivot { dst: r, pivot: d });
        recip[j] = r;
        for i in j + 1..n {
            if !nz[i][j] {
                continue;
            }
            let wij = fresh();
            let terms = (0..j)
                .filter(|&k| nz[i][k] && nz[j][k])
                .map(|k| (w[i][k], l[j][k]))
                .collect();
            let base = if adj[order[i]][order[j]] {
                mass(i, j)
            } else {
                Value::Zero
            };
            steps.push(Step::Reduce {
                dst: wij,
                base,
                terms,
            });
            let lij = fresh();
            steps.push(Step::Mul {
                dst: lij,
                a: wij,
                b: r,
            });
            w[i][j] = wij;
            l[i][j] = lij;
        }
    }
    // L y = f (L has a unit diagonal), z = D⁻¹ y, Lᵀ a = z.
    let mut y = vec![usize::MAX; n];
    for i in 0..n {
        let terms = (0..i)
            .filter(|&k| nz[i][k])
            .map(|k| (l[i][k], y[k]))
            .collect();
        let yi = fresh();
        steps.push(Step::Reduce {
            dst: yi,
            base: Value::Forcing(order[i]),
            terms,
        });
        y[i] = yi;
    }
    let mut z = vec![usize::MAX; n];
    for i in 0..n {
        let zi = fresh();
        steps.push(Step::Mul {
            dst: zi,
            a: y[i],
            b: recip[i],
        });
        z[i] = zi;
    }
    let mut a = vec![usize::MAX; n];
    for i in (0..n).rev() {
        let terms: Vec<(usize, usize)> = (i + 1..n)
            .filter(|&k| nz[k][i])
            .map(|k| (l[k][i], a[k]))
            .collect();
        if terms.is_empty() {
            a[i] = z[i];
            continue;
        }
        let ai = fresh();
        steps.push(Step::Reduce {
            dst: ai,
            base: Value::Slot(z[i]),
            terms,
        });
        a[i] = ai;
    }
    reference_divide_where_read_once(&mut steps);
    let mut solution = vec![0; n];
    for (k, &c) in order.iter().enumerate() {
        solution[c] = a[k];
    }
    SpdSolve {
        n,
        order,
        steps,
        slots,
        solution,
    }
}

fn reference_divide_where_read_once(steps: &mut [Step]) {
    let mut reads = std::collections::HashMap::<usize, usize>::new();
    for step in steps.iter() {
        match step {
            Step::Reduce { base, terms, .. } => {
                if let Value::Slot(k) = base {
                    *reads.entry(*k).or_default() += 1;
                }
                for &(a, b) in terms {
                    *reads.entry(a).or_default() += 1;
                    *reads.entry(b).or_default() += 1;
                }
            }
            Step::Mul { a, b, .. } => {
                *reads.entry(*a).or_default() += 1;
                *reads.entry(*b).or_default() += 1;
            }
            Step::Pivot { .. } | Step::Check { .. } | Step::Div { .. } => {}
        }
    }
    let once: Vec<(usize, usize)> = steps
        .iter()
        .filter_map(|s| match *s {
            Step::Pivot { dst, pivot } if reads.get(&dst) == Some(&1) => Some((dst, pivot)),
            _ => None,
        })
        .collect();
    for (recip, pivot) in once {
        for step in steps.iter_mut() {
            match *step {
                Step::Pivot { dst, pivot: d } if dst == recip => {
                    *step = Step::Check { pivot: d };
                }
                Step::Mul { dst, a, b } if a == recip || b == recip => {
                    let a = if a == recip { b } else { a };
                    *step = Step::Div { dst, a, pivot };
                }
                _ => {}
            }
        }
    }
}

/// The pattern `nz[i][j]`, i > j, as the list the sparse planner takes.
fn lower_of(nz: &[Vec<bool>]) -> Vec<(usize, usize)> {
    let n = nz.len();
    (0..n)
        .flat_map(|i| (0..i).map(move |j| (i, j)))
        .filter(|&(i, j)| nz[i][j])
        .collect()
}

/// A random pattern: each entry below the diagonal present with
/// probability `density`.
fn random_pattern(rng: &mut Rng, n: usize, density: f64) -> Vec<Vec<bool>> {
    let mut nz = vec![vec![false; n]; n];
    for i in 0..n {
        for j in 0..i {
            nz[i][j] = rng.next() < density;
        }
    }
    nz
}

/// Patterns of a given shape: a band of half-width `w`, an arrow with its
/// hub at `hub`, blocks of `b` coupled coordinates.
fn band(n: usize, w: usize) -> Vec<Vec<bool>> {
    (0..n)
        .map(|i| (0..n).map(|j| j < i && i - j <= w).collect())
        .collect()
}

fn arrow(n: usize, hub: usize) -> Vec<Vec<bool>> {
    (0..n)
        .map(|i| (0..n).map(|j| j < i && (i == hub || j == hub)).collect())
        .collect()
}

fn blocks(n: usize, b: usize) -> Vec<Vec<bool>> {
    (0..n)
        .map(|i| (0..n).map(|j| j < i && i / b == j / b).collect())
        .collect()
}

/// The new planner and the reference agree on `nz`, and the bounded
/// planner refuses exactly the plans past its bound.
fn check_same(nz: &[Vec<bool>], what: &str) {
    let n = nz.len();
    let want = reference_plan(n, &|i, j| nz[i][j]);
    let got = SpdSolve::plan(n, &|i, j| nz[i][j]);
    assert_eq!(got, want, "{what}");
    let lower = lower_of(nz);
    // The list in another order, with repeats and both orientations.
    let mut shuffled: Vec<(usize, usize)> = lower.iter().rev().copied().collect();
    shuffled.extend(lower.iter().map(|&(i, j)| (j, i)));
    assert_eq!(SpdSolve::plan_sparse(n, &shuffled), want, "{what}");
    let ops = want.op_count();
    assert_eq!(
        SpdSolve::plan_bounded(n, &lower, ops).as_ref(),
        Some(&want),
        "{what}"
    );
    if ops > 0 {
        assert_eq!(SpdSolve::plan_bounded(n, &lower, ops - 1), None, "{what}");
    }
}

#[test]
fn the_sparse_planner_makes_the_reference_plans() {
    let mut rng = Rng(20261222);
    let mut cases = 0;
    for n in 0..=40 {
        for &density in &[0.0, 0.05, 0.1, 0.2, 0.35, 0.5, 0.8, 1.0] {
            for _ in 0..4 {
                let nz = random_pattern(&mut rng, n, density);
                check_same(&nz, &format!("n = {n}, density {density}"));
                cases += 1;
            }
        }
    }
    for n in [1, 2, 7, 30, 64] {
        for w in [1, 2, 5] {
            check_same(&band(n, w), &format!("band {n}, {w}"));
        }
        for hub in [0, n / 2, n - 1] {
            check_same(&arrow(n, hub), &format!("arrow {n}, hub {hub}"));
        }
        for b in [2, 3, 8] {
            check_same(&blocks(n, b), &format!("blocks {n} of {b}"));
        }
        cases += 9;
    }
    assert_eq!(cases, 41 * 8 * 4 + 5 * 9);
}

#[test]
fn large_sparse_patterns_plan_in_linear_time() {
    let n = 10_000;
    let diagonal: Vec<(usize, usize)> = Vec::new();
    let chain: Vec<(usize, usize)> = (1..n).map(|i| (i, i - 1)).collect();
    let hub_first: Vec<(usize, usize)> = (1..n).map(|i| (i, 0)).collect();
    let penta: Vec<(usize, usize)> = (1..n)
        .flat_map(|i| [(i, i - 1), (i, i.saturating_sub(2))])
        .filter(|&(i, j)| i != j)
        .collect();
    for (what, lower) in [
        ("diagonal", diagonal),
        ("tridiagonal", chain),
        ("arrow", hub_first),
        ("pentadiagonal", penta),
    ] {
        let t = Instant::now();
        let bound = written_solve_bound(n, lower.len());
        let before = lagrangian_engine::work::plan_steps();
        let plan = SpdSolve::plan_bounded(n, &lower, bound)
            .unwrap_or_else(|| panic!("{what}: refused under {bound}"));
        let steps = lagrangian_engine::work::plan_steps() - before;
        let took = t.elapsed();
        println!(
            "{what} of {n}: {} operations (bound {bound}), {steps} planner steps in {took:?}",
            plan.op_count()
        );
        // The O(N³) planner took N³ = 10¹² steps here; a linear one takes
        // one per pivot and per pair of its neighbours (measured: n, 2n, 2n
        // and 6n - 9); an arrow eliminated hub first would take n².
        assert!(steps <= 10 * n as u64, "{what}: {steps} planner steps");
        // Time only as a hang guard, far above any loaded machine.
        assert!(took < Duration::from_secs(60), "{what}: {took:?}");
        if what == "diagonal" {
            // One division per coordinate.
            assert_eq!(plan.op_count(), n);
        }
        // No fill for a band or an arrow: every column of L has its M's
        // entries only, so no step starts from a structural zero.
        let fills = plan.steps.iter().filter(|s| {
            matches!(
                s,
                Step::Reduce {
                    base: Value::Zero,
                    ..
                }
            )
        });
        assert_eq!(fills.count(), 0, "{what}");
    }
}

#[test]
fn a_dense_pattern_is_refused_within_its_bound() {
    // 600 coordinates, 179,700 entries: a dense LDLᵀ of about n³/3 = 7·10⁷
    // operations, far past 8 per entry; the elimination stops after the
    // first few pivots, once the operations are sure to pass the bound.
    let n = 600;
    let lower: Vec<(usize, usize)> = (0..n).flat_map(|i| (0..i).map(move |j| (i, j))).collect();
    let bound = written_solve_bound(n, lower.len());
    assert_eq!(bound, 8 * (n + lower.len()));
    let t = Instant::now();
    let before = lagrangian_engine::work::plan_steps();
    assert_eq!(SpdSolve::plan_bounded(n, &lower, bound), None);
    let steps = lagrangian_engine::work::plan_steps() - before;
    let took = t.elapsed();
    println!("dense {n}: refused after {steps} planner steps in {took:?}");
    // Four pivots of about n² steps each (measured: 1,428,035); the whole
    // elimination would be n³/3 = 7.2·10⁷. Bounded at a tenth of that.
    assert!(steps <= (n * n * n / 30) as u64, "{steps} planner steps");
    // Time only as a hang guard, far above any loaded machine.
    assert!(took < Duration::from_secs(60), "{took:?}");
    // The bound: 6,000 operations, or 8 per coordinate and entry past it.
    assert_eq!(written_solve_bound(20, 190), MAX_WRITTEN_SOLVE_OPS);
    assert_eq!(written_solve_bound(10_000, 0), 80_000);
}

/// The diagonal system of `n` coordinates, and the same with a coupling of
/// neighbours in M (an inerter: tridiagonal).
fn system(n: usize, coupled: bool) -> (TokenStream, TokenStream) {
    let nl = Literal::usize_unsuffixed(n);
    let coupling = if coupled {
        quote!(+ sum(0..N - 1, |i| 0.5 * c * (dt(th[i + 1]) - dt(th[i])).powi(2)))
    } else {
        quote!()
    };
    (
        quote!(
            const N = #nl,
            coordinates(th[N]),
            kinetic = sum(0..N, |i| 0.5 * m[i] * dt(th[i]).powi(2)) #coupling,
            potential = sum(0..N, |i| 0.5 * k[i] * th[i].powi(2)),
        ),
        quote!(pub struct D { pub m: [f64; #nl], pub k: [f64; #nl], pub c: f64 }),
    )
}

fn derived((attr, item): (TokenStream, TokenStream)) -> Derived {
    Derived::new(attr, item).unwrap_or_else(|f| panic!("{}", f.error))
}

#[test]
fn a_diagonal_mass_matrix_of_a_thousand_is_written_out() {
    // Past 200 coordinates `accelerations` called the runtime's dense
    // Cholesky (`solve_plan` was `None`), which builds the N × N M first.
    let d = derived(system(1000, false));
    let plan = d.solve_plan().expect("a diagonal M is written out");
    assert_eq!(plan.op_count(), 1000);
    let text = d.generate().to_string();
    assert!(!text.contains("solve_spd"), "no call to the runtime's loop");
    // A tridiagonal M of 500: no fill, about 8 operations per coordinate.
    let d = derived(system(500, true));
    let plan = d.solve_plan().expect("a tridiagonal M is written out");
    let ops = plan.op_count();
    println!("tridiagonal 500: {ops} operations");
    assert!(ops <= written_solve_bound(500, 499), "{ops}");
    assert!(ops >= 500, "{ops}");
}
