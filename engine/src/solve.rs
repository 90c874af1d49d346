//! The solve M q̈ = f written out for one sparsity pattern of M.
//!
//! The generated `accelerations` does not call a general factorization loop:
//! it runs an [`SpdSolve`], a straight-line LDLᵀ factorization and the two
//! triangular solves, planned at compile time for the dimension and for the
//! entries of M that are structurally zero. The plan
//!
//! 1. orders the coordinates by greedy minimum degree on the pattern of M
//!    (ties to the node with fewer couplings in M, then by declaration
//!    order), so an arrow-shaped M, a base coupled to bodies that do not
//!    couple to each other, has no fill-in and its tips' pivots are
//!    independent;
//! 2. finds the fill of L symbolically and writes a step only for entries that
//!    can be nonzero;
//! 3. uses LDLᵀ: the one division per column 1/dⱼ replaces Cholesky's square
//!    root and division on the critical path (and where 1/dⱼ would be read
//!    once, as the last pivot's is, that product is a quotient instead). With M symmetric positive
//!    definite the pivots dⱼ are the squares of Cholesky's, so the same test,
//!    dⱼ finite and positive, decides whether M is positive definite.
//!
//! The plan is plain data: [`SpdSolve::eval`] interprets it (for tests) and
//! [`SpdSolve::render`] writes it as Rust; both read the same steps.
//!
//! Checking only the pivots and the solution catches every non-finite M or f
//! (the generated code then asks the runtime which of the two failures it
//! was). A NaN in M(i, j), i ≥ j, reaches dᵢ. An infinite M(i, j), i > j,
//! makes L(i, j) infinite, and dᵢ subtracts L(i, j)² dⱼ = +∞ (every term it
//! subtracts is a square times a positive pivot), so dᵢ is −∞ or NaN. An
//! infinite diagonal is an infinite pivot. A non-finite fᵢ makes yᵢ and then
//! some component of q̈ non-finite, since every pivot and multiplier it meets
//! is finite.

use std::collections::BTreeSet;

mod render;

pub use render::{Test, finite_sum};

/// A value a step reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Value {
    /// Entry (i, j), i ≥ j, of M, in declaration order.
    Mass(usize, usize),
    /// Entry i of f, in declaration order.
    Forcing(usize),
    /// A structural zero (a filled-in entry starts from it).
    Zero,
    /// The result of an earlier step.
    Slot(usize),
}

/// One step of the plan; each defines slot `dst`.
#[derive(Debug, Clone, PartialEq)]
pub enum Step {
    /// `dst = base − Σ a·b`, subtracted left to right.
    Reduce {
        /// Slot defined.
        dst: usize,
        /// What the products are taken from.
        base: Value,
        /// Slot pairs multiplied.
        terms: Vec<(usize, usize)>,
    },
    /// `dst = a · b`.
    Mul {
        /// Slot defined.
        dst: usize,
        /// Factor.
        a: usize,
        /// Factor.
        b: usize,
    },
    /// `dst = 1 / pivot`, after checking that the pivot is finite and
    /// positive (the solve fails otherwise).
    Pivot {
        /// Slot defined.
        dst: usize,
        /// Slot of the pivot dⱼ.
        pivot: usize,
    },
    /// The check of [`Step::Pivot`] alone, for a pivot whose reciprocal
    /// would be read once: that product is a [`Step::Div`] instead.
    Check {
        /// Slot of the pivot dⱼ.
        pivot: usize,
    },
    /// `dst = a / pivot` (after its [`Step::Check`]).
    Div {
        /// Slot defined.
        dst: usize,
        /// Dividend.
        a: usize,
        /// Slot of the pivot dⱼ.
        pivot: usize,
    },
}

/// A straight-line solve of M a = f for one sparsity pattern.
#[derive(Debug, Clone, PartialEq)]
pub struct SpdSolve {
    /// Dimension.
    pub n: usize,
    /// Elimination order: position k eliminates coordinate `order[k]`.
    pub order: Vec<usize>,
    /// The steps, in order.
    pub steps: Vec<Step>,
    /// Number of slots.
    pub slots: usize,
    /// The slot holding aᵢ, for each coordinate i in declaration order.
    pub solution: Vec<usize>,
}

/// Why an interpreted solve failed (the rendered code reports the runtime's
/// `MassMatrixError` instead).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SolveFailure {
    /// A pivot was not finite and positive, at this position of the order.
    Pivot(usize),
}

impl SpdSolve {
    /// Plans the solve for an `n × n` M whose entry (i, j) may be nonzero when
    /// `nonzero(i, j)` (asked for i > j only; the diagonal is taken nonzero).
    /// Asks for all n(n − 1)/2 entries: for tests and small systems;
    /// [`SpdSolve::plan_sparse`] takes the pattern as a list.
    pub fn plan(n: usize, nonzero: &dyn Fn(usize, usize) -> bool) -> SpdSolve {
        let lower: Vec<(usize, usize)> = (0..n)
            .flat_map(|i| (0..i).map(move |j| (i, j)))
            .filter(|&(i, j)| nonzero(i, j))
            .collect();
        Self::plan_sparse(n, &lower)
    }

    /// [`SpdSolve::plan`] for the pattern given as the entries (i, j),
    /// i > j, of M's strict lower triangle that may be nonzero (in any
    /// order, repeats allowed): O(nnz + fill + operations) steps of
    /// bookkeeping, times a logarithm, never N².
    pub fn plan_sparse(n: usize, lower: &[(usize, usize)]) -> SpdSolve {
        Self::plan_bounded(n, lower, usize::MAX).expect("no bound")
    }

    /// [`SpdSolve::plan_sparse`], or `None` as soon as the plan is sure to
    /// take more than `max_ops` operations ([`SpdSolve::op_count`]): the
    /// elimination stops there, so a dense M of many coordinates costs
    /// about `max_ops` steps to refuse, not N³.
    pub fn plan_bounded(n: usize, lower: &[(usize, usize)], max_ops: usize) -> Option<SpdSolve> {
        // Pattern in declaration order, symmetric, without the diagonal:
        // each node's neighbours, ascending.
        let mut adj: Vec<Vec<usize>> = vec![Vec::new(); n];
        for &(i, j) in lower {
            if i != j {
                adj[i].push(j);
                adj[j].push(i);
            }
        }
        for a in &mut adj {
            a.sort_unstable();
            a.dedup();
        }
        let coupled = |a: usize, b: usize| adj[a].binary_search(&b).is_ok();
        // Greedy minimum degree on the elimination graph: eliminating a node
        // joins its remaining neighbours into a clique (that is the fill).
        // Ties go to the node with fewer couplings in M itself (a hub goes
        // after all its tips, whose pivots are then independent), then to
        // declaration order. `elim[v]` holds v's remaining neighbours.
        let mut elim: Vec<BTreeSet<usize>> =
            adj.iter().map(|a| a.iter().copied().collect()).collect();
        let key = |elim: &[BTreeSet<usize>], v: usize| (elim[v].len(), adj[v].len(), v);
        let mut queue: BTreeSet<(usize, usize, usize)> = (0..n).map(|v| key(&elim, v)).collect();
        let mut order = Vec::with_capacity(n);
        // Column k of L (position k eliminates order[k]): the nodes that
        // were v's neighbours when it was eliminated.
        let mut columns: Vec<Vec<usize>> = Vec::with_capacity(n);
        // A lower bound on the plan's operations so far (see `op_count`:
        // each entry of L costs at least 7, each pair of entries of one
        // column 2, each coordinate 1 net of its quotient).
        let mut floor = 0usize;
        while let Some((_, _, v)) = queue.pop_first() {
            let nbrs: Vec<usize> = std::mem::take(&mut elim[v]).into_iter().collect();
            let d = nbrs.len();
            crate::work::count_plan_steps(1);
            floor = floor
                .saturating_add(d.saturating_mul(d.saturating_add(6)))
                .saturating_add(1);
            if floor > max_ops {
                return None;
            }
            for &a in &nbrs {
                crate::work::count_plan_steps(nbrs.len());
                queue.remove(&key(&elim, a));
                elim[a].remove(&v);
                for &b in &nbrs {
                    if a != b {
                        elim[a].insert(b);
                    }
                }
                queue.insert(key(&elim, a));
            }
            order.push(v);
            columns.push(nbrs);
        }
        // Symbolic factorization in the permuted order: L(i, j), i > j, can
        // be nonzero when M(i, j) can or some k < j has L(i, k) and L(j, k),
        // which is exactly the elimination graph's edges above.
        let mut position = vec![0; n];
        for (k, &v) in order.iter().enumerate() {
            position[v] = k;
        }
        for col in &mut columns {
            for r in col.iter_mut() {
                *r = position[*r];
            }
            col.sort_unstable();
        }
        // Entries of L numbered column by column, rows ascending; `start[j]`
        // is column j's first.
        let mut start = Vec::with_capacity(n + 1);
        let mut rows_of: Vec<usize> = Vec::new();
        let mut col_of: Vec<usize> = Vec::new();
        for (j, col) in columns.iter().enumerate() {
            start.push(rows_of.len());
            rows_of.extend(col);
            col_of.extend(std::iter::repeat_n(j, col.len()));
        }
        start.push(rows_of.len());
        let entry = |i: usize, j: usize| -> usize {
            let col = &rows_of[start[j]..start[j + 1]];
            start[j] + col.binary_search(&i).expect("an entry of L")
        };
        // Row i of L: its entries (k, e), k ascending.
        let mut rows: Vec<Vec<usize>> = vec![Vec::new(); n];
        for j in 0..n {
            for e in start[j]..start[j + 1] {
                rows[rows_of[e]].push(e);
            }
        }
        // The products of each off-diagonal entry (i, j): for each k < j
        // with L(i, k) and L(j, k), ascending k, the entries (i, k), (j, k).
        let mut products: Vec<Vec<(usize, usize)>> = vec![Vec::new(); rows_of.len()];
        for k in 0..n {
            let col = start[k]..start[k + 1];
            for a in col.clone() {
                crate::work::count_plan_steps(a - col.start);
                for b in col.start..a {
                    // rows_of[b] < rows_of[a]: entry (rows_of[a], rows_of[b]).
                    products[entry(rows_of[a], rows_of[b])].push((a, b));
                }
            }
        }
        let mass = |pi: usize, pj: usize| {
            let (a, b) = (order[pi], order[pj]);
            Value::Mass(a.max(b), a.min(b))
        };
        let mut steps = Vec::new();
        let mut slots = 0;
        let mut fresh = || {
            slots += 1;
            slots - 1
        };
        // w[e] = L(i, j)·dⱼ and l[e] = L(i, j), per entry e = (i, j) of L.
        let mut w = vec![usize::MAX; rows_of.len()];
        let mut l = vec![usize::MAX; rows_of.len()];
        let mut recip = vec![usize::MAX; n];
        for j in 0..n {
            let d = fresh();
            let terms = rows[j].iter().map(|&e| (w[e], l[e])).collect();
            steps.push(Step::Reduce {
                dst: d,
                base: mass(j, j),
                terms,
            });
            let r = fresh();
            steps.push(Step::Pivot { dst: r, pivot: d });
            recip[j] = r;
            for e in start[j]..start[j + 1] {
                let i = rows_of[e];
                let wij = fresh();
                let terms = products[e].iter().map(|&(a, b)| (w[a], l[b])).collect();
                let base = if coupled(order[i], order[j]) {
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
                w[e] = wij;
                l[e] = lij;
            }
        }
        // L y = f (L has a unit diagonal), z = D⁻¹ y, Lᵀ a = z.
        let mut y = vec![usize::MAX; n];
        for i in 0..n {
            let terms = rows[i].iter().map(|&e| (l[e], y[col_of[e]])).collect();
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
            let terms: Vec<(usize, usize)> = (start[i]..start[i + 1])
                .map(|e| (l[e], a[rows_of[e]]))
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
        divide_where_read_once(&mut steps, slots);
        let mut solution = vec![0; n];
        for (k, &c) in order.iter().enumerate() {
            solution[c] = a[k];
        }
        let plan = SpdSolve {
            n,
            order,
            steps,
            slots,
            solution,
        };
        (plan.op_count() <= max_ops).then_some(plan)
    }

    /// Floating-point operations of the plan (a multiplication and a
    /// subtraction per product, or a negation for the first product of a
    /// filled-in entry; one per other step), not counting the checks.
    pub fn op_count(&self) -> usize {
        self.op_count_of(&|_| true)
    }

    /// [`SpdSolve::op_count`] of the steps `keep` selects (by index).
    pub fn op_count_of(&self, keep: &dyn Fn(usize) -> bool) -> usize {
        self.steps
            .iter()
            .enumerate()
            .filter(|&(i, _)| keep(i))
            .map(|(_, s)| match s {
                Step::Reduce { terms, .. } => 2 * terms.len(),
                Step::Mul { .. } | Step::Pivot { .. } | Step::Div { .. } => 1,
                Step::Check { .. } => 0,
            })
            .sum()
    }

    /// Runs the plan on M (`mass(i, j)`, i ≥ j) and f.
    pub fn eval(
        &self,
        mass: &dyn Fn(usize, usize) -> f64,
        forcing: &[f64],
    ) -> Result<Vec<f64>, SolveFailure> {
        let mut s = vec![0.0; self.slots];
        let mut pivots = 0;
        for step in &self.steps {
            match *step {
                Step::Reduce {
                    dst,
                    base,
                    ref terms,
                } => {
                    let mut x = match base {
                        Value::Mass(i, j) => mass(i, j),
                        Value::Forcing(i) => forcing[i],
                        Value::Zero => 0.0,
                        Value::Slot(k) => s[k],
                    };
                    for &(a, b) in terms {
                        x -= s[a] * s[b];
                    }
                    s[dst] = x;
                }
                Step::Mul { dst, a, b } => s[dst] = s[a] * s[b],
                Step::Pivot { pivot, .. } | Step::Check { pivot } => {
                    let d = s[pivot];
                    if !(d > 0.0 && d < f64::INFINITY) {
                        return Err(SolveFailure::Pivot(pivots));
                    }
                    pivots += 1;
                    if let Step::Pivot { dst, .. } = *step {
                        s[dst] = 1.0 / d;
                    }
                }
                Step::Div { dst, a, pivot } => s[dst] = s[a] / s[pivot],
            }
        }
        Ok(self.solution.iter().map(|&k| s[k]).collect())
    }

    /// Which steps read only what is known before a run, given which
    /// entries of M (i ≥ j) and f are: values of the parameters alone (see
    /// `emit/hoist.rs`), computed once by a `prepared_values`. A plan that
    /// writes an array hoists nothing.
    pub fn parameter_steps(
        &self,
        mass: &dyn Fn(usize, usize) -> bool,
        forcing: &dyn Fn(usize) -> bool,
    ) -> Vec<bool> {
        if self.writes_array() {
            return vec![false; self.steps.len()];
        }
        let mut known = vec![false; self.slots];
        self.steps
            .iter()
            .map(|step| {
                let (dst, pre) = match *step {
                    Step::Reduce {
                        dst,
                        base,
                        ref terms,
                    } => {
                        let base = match base {
                            Value::Mass(i, j) => mass(i, j),
                            Value::Forcing(i) => forcing(i),
                            Value::Zero => true,
                            Value::Slot(k) => known[k],
                        };
                        (
                            Some(dst),
                            base && terms.iter().all(|&(a, b)| known[a] && known[b]),
                        )
                    }
                    Step::Mul { dst, a, b } => (Some(dst), known[a] && known[b]),
                    Step::Pivot { dst, pivot } => (Some(dst), known[pivot]),
                    Step::Check { pivot } => (None, known[pivot]),
                    Step::Div { dst, a, pivot } => (Some(dst), known[a] && known[pivot]),
                };
                if let Some(dst) = dst {
                    known[dst] = pre;
                }
                pre
            })
            .collect()
    }

    /// The slots that the steps `pre` (from [`SpdSolve::parameter_steps`])
    /// define and the others, or the solution, read: what a run's
    /// prepared values hold of the plan, in increasing order.
    pub fn parameter_slots(&self, pre: &[bool]) -> Vec<usize> {
        let mut defined = vec![false; self.slots];
        let mut read = vec![false; self.slots];
        for (step, &p) in self.steps.iter().zip(pre) {
            let mut reads = Vec::new();
            let dst = match *step {
                Step::Reduce {
                    dst,
                    base,
                    ref terms,
                } => {
                    if let Value::Slot(k) = base {
                        reads.push(k);
                    }
                    reads.extend(terms.iter().flat_map(|&(a, b)| [a, b]));
                    Some(dst)
                }
                Step::Mul { dst, a, b } => {
                    reads.extend([a, b]);
                    Some(dst)
                }
                Step::Pivot { dst, pivot } => {
                    reads.push(pivot);
                    Some(dst)
                }
                Step::Check { pivot } => {
                    reads.push(pivot);
                    None
                }
                Step::Div { dst, a, pivot } => {
                    reads.extend([a, pivot]);
                    Some(dst)
                }
            };
            if p {
                if let Some(d) = dst {
                    defined[d] = true;
                }
            } else {
                reads.iter().for_each(|&k| read[k] = true);
            }
        }
        self.solution.iter().for_each(|&k| read[k] = true);
        (0..self.slots).filter(|&k| defined[k] && read[k]).collect()
    }

    /// How many pivots the steps `keep` selects test.
    pub fn pivots_of(&self, keep: &dyn Fn(usize) -> bool) -> usize {
        self.steps
            .iter()
            .enumerate()
            .filter(|&(i, step)| keep(i) && matches!(step, Step::Pivot { .. } | Step::Check { .. }))
            .count()
    }
}

/// A reciprocal 1/dⱼ read by one product only (the last pivot's, or a
/// pivot with no multipliers below it) becomes that quotient: one division
/// instead of a division and a product, and one rounding fewer. One pass
/// to count the reads of each of the `slots` slots and one to rewrite.
fn divide_where_read_once(steps: &mut [Step], slots: usize) {
    let mut reads = vec![0usize; slots];
    for step in steps.iter() {
        match step {
            Step::Reduce { base, terms, .. } => {
                if let Value::Slot(k) = base {
                    reads[*k] += 1;
                }
                for &(a, b) in terms {
                    reads[a] += 1;
                    reads[b] += 1;
                }
            }
            Step::Mul { a, b, .. } => {
                reads[*a] += 1;
                reads[*b] += 1;
            }
            Step::Pivot { .. } | Step::Check { .. } | Step::Div { .. } => {}
        }
    }
    // For each reciprocal read once, its pivot.
    let mut pivot_of = vec![usize::MAX; slots];
    for step in steps.iter_mut() {
        match *step {
            Step::Pivot { dst, pivot } if reads[dst] == 1 => {
                pivot_of[dst] = pivot;
                *step = Step::Check { pivot };
            }
            Step::Mul { dst, a, b } if pivot_of[a] != usize::MAX || pivot_of[b] != usize::MAX => {
                let (x, recip) = if pivot_of[a] != usize::MAX {
                    (b, a)
                } else {
                    (a, b)
                };
                *step = Step::Div {
                    dst,
                    a: x,
                    pivot: pivot_of[recip],
                };
            }
            _ => {}
        }
    }
}
