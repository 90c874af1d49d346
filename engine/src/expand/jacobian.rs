//! How the symbolic Jacobians are laid out in the generated code, as M is
//! (`expand/mass.rs`): every entry, or, when the zeros outnumber the
//! nonzero entries eight to one, a zeroed matrix with only the nonzero
//! entries written.
//!
//! `forcing_jacobians` (∂f/∂q, ∂f/∂q̇, ∂f/∂u: 2N² + NK entries) and
//! `mass_matrix_derivatives` (∂M/∂q_k: N³ entries) each decide for
//! themselves, counting the nonzero entries they would write (an
//! off-diagonal ∂M[i][j]/∂q_k twice, as both triangles hold it). A diagonal
//! M of N springs has N nonzero entries of 2N² + N·K and none of N³: both
//! are written as zeros with those entries, O(N) tokens. The methods'
//! signatures are the same either way.

use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::quote;

use super::derive::Derived;
use super::signature::lit;
use crate::expr::Id;
use crate::lagrange::{Jacobians, SparseMatrix};

/// Which of the two methods write only their nonzero entries.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct JacobianLayout {
    /// `forcing_jacobians`.
    pub(super) forcing_sparse: bool,
    /// `mass_matrix_derivatives`.
    pub(super) mass_sparse: bool,
}

/// Entries of ∂M/∂q_k written out, both triangles.
fn mass_q_written(j: &Jacobians) -> usize {
    j.mass_q_written()
}

/// The nonzero entries of a matrix column by column: `(i, k, id)` ordered
/// by (k, i).
fn column_major(m: &SparseMatrix) -> Vec<(usize, usize, Id)> {
    let mut e: Vec<(usize, usize, Id)> = m.entries().collect();
    e.sort_by_key(|&(i, k, _)| (k, i));
    e
}

impl JacobianLayout {
    /// The layout of `j` for N coordinates and K inputs.
    pub(super) fn of(j: &Jacobians, n: usize, k: usize) -> JacobianLayout {
        let (forcing_dense, mass_dense) = Self::dense_entries_of(n, k);
        let forcing_nnz =
            j.forcing_q.nonzero_count() + j.forcing_v.nonzero_count() + j.forcing_u.nonzero_count();
        JacobianLayout {
            forcing_sparse: forcing_dense > forcing_nnz.saturating_mul(8),
            mass_sparse: mass_dense > mass_q_written(j).saturating_mul(8),
        }
    }

    /// The entries of the two methods written whole: 2N² + NK and N³.
    fn dense_entries_of(n: usize, k: usize) -> (usize, usize) {
        let forcing = n
            .saturating_mul(n)
            .saturating_mul(2)
            .saturating_add(n.saturating_mul(k));
        (forcing, n.saturating_mul(n).saturating_mul(n))
    }

    /// [`JacobianLayout::dense_entries_of`].
    pub(super) fn dense_entries(&self, n: usize, k: usize) -> (usize, usize) {
        Self::dense_entries_of(n, k)
    }

    /// The entries the two methods write: what the emit budget counts.
    pub(super) fn entries(&self, j: &Jacobians, n: usize, k: usize) -> usize {
        let (forcing_dense, mass_dense) = Self::dense_entries_of(n, k);
        let forcing = if self.forcing_sparse {
            j.forcing_q.nonzero_count() + j.forcing_v.nonzero_count() + j.forcing_u.nonzero_count()
        } else {
            forcing_dense
        };
        let mass = if self.mass_sparse {
            mass_q_written(j)
        } else {
            mass_dense
        };
        forcing.saturating_add(mass)
    }
}

impl Derived {
    /// The Jacobians' layout, when they are derived.
    pub(super) fn jacobian_layout(&self) -> Option<JacobianLayout> {
        let j = self.jacobians.as_ref()?;
        Some(JacobianLayout::of(
            j,
            self.model.coords.len(),
            self.model.inputs.len(),
        ))
    }

    /// The roots of `forcing_jacobians`: every entry of ∂f/∂q, ∂f/∂q̇ and
    /// ∂f/∂u column by column, or for a sparse layout their nonzero entries
    /// column by column.
    pub(super) fn forcing_jacobian_roots(&self) -> Vec<Id> {
        let (Some(j), Some(layout)) = (&self.jacobians, self.jacobian_layout()) else {
            return Vec::new();
        };
        let mats = [&j.forcing_q, &j.forcing_v, &j.forcing_u];
        if layout.forcing_sparse {
            mats.iter()
                .flat_map(|m| column_major(m).into_iter().map(|(_, _, id)| id))
                .collect()
        } else {
            mats.iter()
                .flat_map(|m| {
                    (0..m.cols()).flat_map(move |k| (0..m.rows()).map(move |i| m[(i, k)]))
                })
                .collect()
        }
    }

    /// The roots of `mass_matrix_derivatives`: every entry of each
    /// ∂M/∂q_k column by column, or for a sparse layout the nonzero entries
    /// of the upper triangles (k by k, in M's order).
    pub(super) fn mass_derivative_roots(&self) -> Vec<Id> {
        let (Some(j), Some(layout)) = (&self.jacobians, self.jacobian_layout()) else {
            return Vec::new();
        };
        if layout.mass_sparse {
            return j.mass_q.iter().map(|&(.., id)| id).collect();
        }
        let n = self.model.coords.len();
        let zero = self.equations.mass.zero();
        let mut dense = vec![zero; n * n * n];
        for &(k, i, jj, id) in &j.mass_q {
            dense[(k * n + i) * n + jj] = id;
            dense[(k * n + jj) * n + i] = id;
        }
        // Matrix k, column c, row r: dense[(k n + r) n + c].
        (0..n)
            .flat_map(|k| (0..n).flat_map(move |c| (0..n).map(move |r| (k, r, c))))
            .map(|(k, r, c)| dense[(k * n + r) * n + c])
            .collect()
    }

    /// For a sparse layout, the value of `forcing_jacobians` from its
    /// outputs (the nonzero entries of [`Derived::forcing_jacobian_roots`]):
    /// three zeroed matrices with those entries written; `None` for a dense
    /// one.
    pub(super) fn sparse_forcing_jacobians_value(
        &self,
        outs: &[TokenStream],
        na: &TokenStream,
        nl: &Literal,
        kl: &Literal,
    ) -> Option<TokenStream> {
        let j = self.jacobians.as_ref()?;
        if !self.jacobian_layout()?.forcing_sparse {
            return None;
        }
        let mut outs = outs.iter();
        let mats = [(&j.forcing_q, nl), (&j.forcing_v, nl), (&j.forcing_u, kl)];
        let names = ["dfdq", "dfdv", "dfdu"].map(|s| Ident::new(s, Span::mixed_site()));
        let mut body = TokenStream::new();
        for ((m, cols), name) in mats.iter().zip(&names) {
            let writes = column_major(m).into_iter().map(|(i, k, _)| {
                let e = outs.next().expect("one output per nonzero entry");
                let (il, cl) = (lit(i), lit(k));
                quote!(#name[(#il, #cl)] = #e;)
            });
            body.extend(quote! {
                let mut #name = #na::SMatrix::<f64, #nl, #cols>::zeros();
                #(#writes)*
            });
        }
        let [q, v, u] = &names;
        Some(quote!({
            #body
            (#q, #v, #u)
        }))
    }

    /// For a sparse layout, the value of `mass_matrix_derivatives`: an
    /// array of N zeroed matrices with the nonzero entries written (and
    /// mirrored); `None` for a dense one.
    pub(super) fn sparse_mass_derivatives_value(
        &self,
        outs: &[TokenStream],
        na: &TokenStream,
        nl: &Literal,
    ) -> Option<TokenStream> {
        let j = self.jacobians.as_ref()?;
        if !self.jacobian_layout()?.mass_sparse {
            return None;
        }
        let d = Ident::new("dmdq", Span::mixed_site());
        let writes = j.mass_q.iter().zip(outs).map(|(&(k, i, jj, _), e)| {
            let (kl, il, jl) = (lit(k), lit(i), lit(jj));
            if i == jj {
                quote!(#d[#kl][(#il, #jl)] = #e;)
            } else {
                quote!(#d[#kl][(#il, #jl)] = #e; #d[#kl][(#jl, #il)] = #d[#kl][(#il, #jl)];)
            }
        });
        Some(quote!({
            let mut #d = [#na::SMatrix::<f64, #nl, #nl>::zeros(); #nl];
            #(#writes)*
            #d
        }))
    }
}
