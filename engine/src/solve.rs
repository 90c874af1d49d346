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
//!    root and division on the critical path. With M symmetric positive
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

use proc_macro2::{Ident, Span, TokenStream};
use quote::{format_ident, quote};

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
    pub fn plan(n: usize, nonzero: &dyn Fn(usize, usize) -> bool) -> SpdSolve {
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

    /// Floating-point operations of the plan (a multiplication and a
    /// subtraction per product, or a negation for the first product of a
    /// filled-in entry; one per other step), not counting the checks.
    pub fn op_count(&self) -> usize {
        self.steps
            .iter()
            .map(|s| match s {
                Step::Reduce { terms, .. } => 2 * terms.len(),
                Step::Mul { .. } | Step::Pivot { .. } => 1,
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
                Step::Pivot { dst, pivot } => {
                    let d = s[pivot];
                    if !(d > 0.0 && d < f64::INFINITY) {
                        return Err(SolveFailure::Pivot(pivots));
                    }
                    pivots += 1;
                    s[dst] = 1.0 / d;
                }
            }
        }
        Ok(self.solution.iter().map(|&k| s[k]).collect())
    }

    /// The plan as Rust statements, given the expression of each entry of M
    /// (i ≥ j) and of f, and `fail`, the statement that leaves on a failed
    /// pivot (a `break` out of a labeled block, so there is one failure path).
    /// The statements end with `let` bindings for the solution; the returned
    /// expressions name them, in declaration order. The bindings are
    /// hygienic, with prefix `prefix`.
    pub fn render(
        &self,
        mass: &dyn Fn(usize, usize) -> TokenStream,
        forcing: &dyn Fn(usize) -> TokenStream,
        fail: &TokenStream,
        prefix: &str,
    ) -> (TokenStream, Vec<TokenStream>) {
        let slot = |k: usize| -> Ident {
            let mut id = format_ident!("{}{}", prefix, k);
            id.set_span(Span::mixed_site());
            id
        };
        let mut out = TokenStream::new();
        for step in &self.steps {
            match *step {
                Step::Reduce {
                    dst,
                    base,
                    ref terms,
                } => {
                    let dst = slot(dst);
                    let products = terms.iter().map(|&(a, b)| {
                        let (a, b) = (slot(a), slot(b));
                        quote!(#a * #b)
                    });
                    let base = match base {
                        Value::Mass(i, j) => Some(mass(i, j)),
                        Value::Forcing(i) => Some(forcing(i)),
                        Value::Zero => None,
                        Value::Slot(k) => {
                            let k = slot(k);
                            Some(quote!(#k))
                        }
                    };
                    let expr = match base {
                        Some(b) => quote!(#b #(- #products)*),
                        None => {
                            let mut ps = products;
                            match ps.next() {
                                Some(first) => quote!(-(#first) #(- #ps)*),
                                None => quote!(0.0),
                            }
                        }
                    };
                    out.extend(quote!(let #dst: f64 = #expr;));
                }
                Step::Mul { dst, a, b } => {
                    let (dst, a, b) = (slot(dst), slot(a), slot(b));
                    out.extend(quote!(let #dst: f64 = #a * #b;));
                }
                Step::Pivot { dst, pivot } => {
                    let (dst, d) = (slot(dst), slot(pivot));
                    out.extend(quote! {
                        if !(#d > 0.0 && #d < f64::INFINITY) {
                            #fail
                        }
                        let #dst: f64 = 1.0 / #d;
                    });
                }
            }
        }
        let sol = self
            .solution
            .iter()
            .map(|&k| {
                let k = slot(k);
                quote!(#k)
            })
            .collect();
        (out, sol)
    }
}
