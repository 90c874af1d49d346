//! The emit budget: a bound on the size of the generated code, checked
//! before anything is rendered, as the node budget bounds the DAG.
//!
//! The generated code holds, per method, one entry per output and at most
//! one operation per DAG node a method reads. M's entries are what it
//! writes out (`expand/mass.rs`): for a dense M all N² in `mass_matrix`,
//! `mass_matrix_and_forcing` and `MASS_MATRIX_TEXT` and the upper triangle
//! in `EQUATIONS`, `EQUATIONS_LATEX` and the rustdoc of `mass_matrix`; for
//! a sparse one only its nonzero entries there, on a zeroed matrix (the
//! other N² − nnz entries cost nothing to emit, so count nothing). f, Q and
//! p are N entries each; with `jacobians`, ∂f/∂q, ∂f/∂q̇, ∂f/∂u and ∂M/∂q_k
//! are laid out the same way (`expand/jacobian.rs`): 2N² + NK + N³
//! entries written whole, or only their nonzero ones. `entry_floor` counts
//! what the shape alone implies (the N-entry vectors), before lowering; the
//! Jacobians take only the derivatives that can be nonzero, counted from
//! the coordinate spans before any is taken and refused past the budget
//! ([`crate::lagrange::jacobians_bounded`]); `Derived::emitted_estimate`
//! counts everything once the equations are derived, M's and the
//! Jacobians' entries by their layout (and the derivation itself stops
//! once M's nonzero entries pass the budget,
//! [`crate::lagrange::derive_bounded`]).

use proc_macro2::Span;

use super::derive::Derived;

/// The default emit budget: operations plus entries of the generated code.
/// Measured (`engine/examples/limits.rs`, BENCHMARKS.md): the N = 40
/// pendulum with `jacobians` counts 112,410, N = 70 483,405; a diagonal
/// system of 10⁴ coordinates (the most an indexed name has) about 500,000.
pub const DEFAULT_EMIT_BUDGET: usize = 1_000_000;

/// Entries of the generated code that depend on the shape alone: f, Q and
/// p of N coordinates in their methods and texts. M's N² entries and the
/// Jacobians' 2N² + NK + N³ are not among them: only their nonzero ones
/// may be written out, and how many there are is known once derived.
pub(super) fn entry_floor(n: usize) -> usize {
    n.saturating_mul(10)
}

impl Derived {
    /// The size of the generated code the emit budget bounds: `entry_floor`
    /// plus, for each method, the DAG nodes it reads (an
    /// upper bound on its operations before sharing), the constraint
    /// methods and texts included.
    pub fn emitted_estimate(&self) -> usize {
        let eq = &self.equations;
        let reach = |roots: &[crate::expr::Id]| self.graph.reachable(roots).len();
        let mut mf: Vec<_> = eq.mass.upper().map(|(_, _, id)| id).collect();
        mf.extend(&eq.forcing);
        // mass_matrix, forcing, mass_matrix_and_forcing and accelerations
        // are cut from one program: at most four times its nodes.
        let mut e = reach(&mf).saturating_mul(4);
        for roots in [&[eq.kinetic][..], &[eq.potential], &eq.forces, &eq.momenta] {
            e = e.saturating_add(reach(roots));
        }
        let n = self.model.coords.len();
        let k = self.model.inputs.len();
        if let (Some(j), Some(layout)) = (&self.jacobians, self.jacobian_layout()) {
            // A dense layout with zeros among its entries also reads the
            // constant 0.
            let zero = self.equations.mass.zero();
            let (dense, mass_dense) = layout.dense_entries(n, k);
            let mut roots: Vec<_> = Vec::new();
            for m in [&j.forcing_q, &j.forcing_v, &j.forcing_u] {
                roots.extend(m.entries().map(|(.., id)| id));
            }
            if !layout.forcing_sparse && roots.len() < dense {
                roots.push(zero);
            }
            e = e.saturating_add(reach(&roots));
            let mut mq: Vec<_> = j.mass_q.iter().map(|&(.., id)| id).collect();
            if !layout.mass_sparse && j.mass_q_written() < mass_dense {
                mq.push(zero);
            }
            e = e.saturating_add(reach(&mq));
            e = e.saturating_add(layout.entries(j, n, k));
        }
        if let Some(c) = &self.constraints {
            // φ, J (C × N entries), c and γ, each its own program, and the
            // texts of CONSTRAINTS and EQUATIONS.
            let rows = c.residual.len();
            let j: Vec<_> = c.jacobian.iter().flatten().copied().collect();
            for roots in [&c.residual[..], &j, &c.bias, &c.gamma, &c.velocity_level] {
                e = e.saturating_add(reach(roots));
            }
            e = e.saturating_add(rows.saturating_mul(n.saturating_add(5)));
        }
        // Each output's methods (a frame's read its pose too) and its
        // entries in EQUATIONS.
        for o in &self.outputs {
            e = e.saturating_add(reach(&o.value).saturating_mul(5));
            if let Some(r) = &o.rates {
                for roots in [&r.velocity, &r.jacobian, &r.bias] {
                    e = e.saturating_add(reach(roots));
                }
            }
        }
        e.saturating_add(self.mass_entries())
            .saturating_add(entry_floor(n))
    }

    /// The entries of M the generated code writes out: for a dense layout
    /// N² in `mass_matrix`, `mass_matrix_and_forcing` and `MASS_MATRIX_TEXT`
    /// each, and the N(N + 1)/2 of the lower triangle in `accelerations`,
    /// `EQUATIONS`, `EQUATIONS_LATEX` and `mass_matrix`'s doc (counted as
    /// N²/2 + N); for a sparse one the same with only the nonzero entries.
    fn mass_entries(&self) -> usize {
        let mass = &self.equations.mass;
        let (all, upper) = if self.mass_layout().is_sparse() {
            (mass.nonzero_count(), mass.upper_count())
        } else {
            let n = mass.dim();
            let n2 = n.saturating_mul(n);
            (n2, n2 / 2 + n)
        };
        all.saturating_mul(3)
            .saturating_add(upper.saturating_mul(4))
    }
}

/// The error for generated code of about `size` operations and entries,
/// past `budget`, at `span` (the `coordinates` keyword).
pub(super) fn over_emit_budget(
    span: Span,
    size: usize,
    budget: usize,
    n: usize,
    jacobians: bool,
) -> syn::Error {
    let jac = if jacobians {
        ", and `jacobians` adds the entries of ∂f/∂q, ∂f/∂q̇ and ∂M/∂q_k that can be nonzero, \
         up to 2N² + N³ (drop it to take finite differences)"
    } else {
        ""
    };
    syn::Error::new(
        span,
        format!(
            "the generated code would hold about {size} operations and entries, more than the \
             emit budget of {budget}: with N = {n} coordinates the mass matrix's nonzero entries \
             are written out one by one in `mass_matrix`, `mass_matrix_and_forcing` and \
             `MASS_MATRIX_TEXT`{jac}; declare fewer coordinates (split the system) or simpler \
             energies, or raise the limit with `emit_budget = <integer>`"
        ),
    )
}
