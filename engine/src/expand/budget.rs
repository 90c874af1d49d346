//! The emit budget: a bound on the size of the generated code, checked
//! before anything is rendered, as the node budget bounds the DAG.
//!
//! The generated code holds, per method, one entry per output (the N×N
//! mass matrix is written out in `mass_matrix`, `mass_matrix_and_forcing`
//! and `MASS_MATRIX_TEXT`, its upper triangle in `EQUATIONS`,
//! `EQUATIONS_LATEX` and the rustdoc of `mass_matrix`; with `jacobians`,
//! 2N² + NK + N³ more) and at most one operation per DAG node a method
//! reads. `entry_floor` counts the first from the shape alone, so a
//! declaration with too many coordinates is refused before it is lowered;
//! `Derived::emitted_estimate` adds the second once the equations are derived.

use proc_macro2::Span;

use super::derive::Derived;

/// The default emit budget: operations plus entries of the generated code.
/// Measured (`engine/examples/limits.rs`): the N = 40 pendulum with
/// `jacobians` counts 112,410, N = 70 483,405; a diagonal system of 440
/// coordinates 984,734 (1.8 s and 0.28 GB to expand in release, 22 MB of
/// tokens) is within it, one of 450 is refused before it is lowered.
pub const DEFAULT_EMIT_BUDGET: usize = 1_000_000;

/// Entries of the generated code that depend on the shape alone: N
/// coordinates, K inputs, with or without the symbolic Jacobians.
pub(super) fn entry_floor(n: usize, k: usize, jacobians: bool) -> usize {
    let n2 = n.saturating_mul(n);
    let upper = n2 / 2 + n;
    // mass_matrix, mass_matrix_and_forcing and MASS_MATRIX_TEXT: N² each;
    // accelerations' lower triangle; EQUATIONS, LaTeX, mass_matrix's doc.
    let mut e = n2.saturating_mul(3).saturating_add(upper.saturating_mul(4));
    // f, Q and p in their methods and texts.
    e = e.saturating_add(n.saturating_mul(10));
    if jacobians {
        let jac = n2
            .saturating_mul(2)
            .saturating_add(n.saturating_mul(k))
            .saturating_add(n2.saturating_mul(n));
        e = e.saturating_add(jac);
    }
    e
}

impl Derived {
    /// The size of the generated code the emit budget bounds: `entry_floor`
    /// plus, for each method, the DAG nodes it reads (an
    /// upper bound on its operations before sharing), the constraint
    /// methods and texts included.
    pub fn emitted_estimate(&self) -> usize {
        let eq = &self.equations;
        let reach = |roots: &[crate::expr::Id]| self.graph.reachable(roots).len();
        let mut mf: Vec<_> = eq.mass.iter().flatten().copied().collect();
        mf.extend(&eq.forcing);
        // mass_matrix, forcing, mass_matrix_and_forcing and accelerations
        // are cut from one program: at most four times its nodes.
        let mut e = reach(&mf).saturating_mul(4);
        for roots in [&[eq.kinetic][..], &[eq.potential], &eq.forces, &eq.momenta] {
            e = e.saturating_add(reach(roots));
        }
        if let Some(j) = &self.jacobians {
            let mut roots: Vec<_> = Vec::new();
            for m in [&j.forcing_q, &j.forcing_v, &j.forcing_u] {
                roots.extend(m.iter().flatten());
            }
            e = e.saturating_add(reach(&roots));
            let mq: Vec<_> = j.mass_q.iter().flatten().flatten().copied().collect();
            e = e.saturating_add(reach(&mq));
        }
        let n = self.model.coords.len();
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
        e.saturating_add(entry_floor(
            n,
            self.model.inputs.len(),
            self.jacobians.is_some(),
        ))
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
        ", and `jacobians` adds N³ entries of ∂M/∂q_k (drop it to take finite differences)"
    } else {
        ""
    };
    syn::Error::new(
        span,
        format!(
            "the generated code would hold about {size} operations and entries, more than the \
             emit budget of {budget}: with N = {n} coordinates the N×N mass matrix is written \
             out entry by entry in `mass_matrix`, `mass_matrix_and_forcing` and \
             `MASS_MATRIX_TEXT`{jac}; declare fewer coordinates (split the system) or simpler \
             energies, or raise the limit with `emit_budget = <integer>`"
        ),
    )
}
