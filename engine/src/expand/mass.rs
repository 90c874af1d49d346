//! How M is laid out in the generated code: every entry, or, for a
//! structurally sparse M, only its nonzero entries on a zeroed matrix.
//!
//! A dense M (and any small one) is written as today: all N² entries in
//! the column-major array literal of `mass_matrix`, `mass_matrix_and_forcing`
//! and `MASS_MATRIX_TEXT`, the upper triangle in `EQUATIONS`. When the
//! zeros outnumber the nonzero entries eight to one (N² > 8·nnz: a diagonal
//! M past N = 8), each of those starts from a zeroed matrix and writes the
//! nonzero entries only, and the texts list only those ("all other entries
//! of M are 0"), so the generated code, its texts and the work to make them
//! grow with the nonzero entries, not with N². Eight to one because an
//! entry written on its own costs about eight tokens (`m[(i, j)] = …;`)
//! where one in the literal costs one.

use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::quote;

use super::derive::Derived;
use super::signature::lit;
use crate::expr::Id;

/// The mass roots of M and f's program and where each entry of M is.
pub(super) struct MassLayout {
    n: usize,
    /// `None`: all N² entries, column-major. `Some`: the nonzero entries
    /// `(i, j)` with i ≥ j, column by column (the order the solve reads).
    sparse: Option<Vec<(usize, usize)>>,
}

impl MassLayout {
    /// How many outputs of M and f's program are M's (then N of f).
    pub(super) fn len(&self) -> usize {
        match &self.sparse {
            None => self.n * self.n,
            Some(p) => p.len(),
        }
    }

    /// True when only the nonzero entries are written.
    pub(super) fn is_sparse(&self) -> bool {
        self.sparse.is_some()
    }

    /// The entries `(i, j)` of M's outputs, in order.
    fn entries(&self) -> Vec<(usize, usize)> {
        match &self.sparse {
            None => (0..self.n)
                .flat_map(|j| (0..self.n).map(move |i| (i, j)))
                .collect(),
            Some(p) => p.clone(),
        }
    }

    /// The outputs of M's lower triangle (i ≥ j, column by column) that the
    /// solve reads, as indices into M and f's program.
    pub(super) fn lower(&self) -> Vec<usize> {
        let n = self.n;
        match &self.sparse {
            None => (0..n)
                .flat_map(|j| (j..n).map(move |i| j * n + i))
                .collect(),
            Some(p) => (0..p.len()).collect(),
        }
    }

    /// Where `M[i][j]` (i ≥ j) is among the outputs of [`MassLayout::lower`],
    /// or `None` for a structural zero.
    pub(super) fn lower_index(&self, i: usize, j: usize) -> Option<usize> {
        let n = self.n;
        match &self.sparse {
            None => Some(j * n - j * (j + 1) / 2 + i),
            Some(p) => p.binary_search_by_key(&(j, i), |&(r, c)| (c, r)).ok(),
        }
    }
}

impl Derived {
    /// M's layout in the generated code (see the module docs).
    pub(super) fn mass_layout(&self) -> MassLayout {
        let mass = &self.equations.mass;
        let n = mass.dim();
        let sparse = (n * n > 8 * mass.nonzero_count())
            .then(|| mass.upper().map(|(i, j, _)| (j, i)).collect());
        MassLayout { n, sparse }
    }

    /// The ids of M's outputs in M and f's program, in layout order.
    pub(super) fn mass_roots(&self) -> Vec<Id> {
        let mass = &self.equations.mass;
        self.mass_layout()
            .entries()
            .into_iter()
            .map(|(i, j)| mass[(i, j)])
            .collect()
    }

    /// For a sparse layout, the `SMatrix` of `mass_matrix` from its
    /// outputs: zeroed, then each nonzero entry written (and mirrored); for
    /// a dense one `None` (the caller writes the array literal).
    pub(super) fn sparse_mass_value(
        &self,
        outs: &[TokenStream],
        na: &TokenStream,
        nl: &Literal,
    ) -> Option<TokenStream> {
        let layout = self.mass_layout();
        let pattern = layout.sparse?;
        let m = Ident::new("mass", Span::mixed_site());
        let writes = pattern.iter().zip(outs).map(|(&(i, j), e)| {
            let (il, jl) = (lit(i), lit(j));
            if i == j {
                quote!(#m[(#il, #jl)] = #e;)
            } else {
                quote!(#m[(#il, #jl)] = #e; #m[(#jl, #il)] = #m[(#il, #jl)];)
            }
        });
        Some(quote!({
            let mut #m = #na::SMatrix::<f64, #nl, #nl>::zeros();
            #(#writes)*
            #m
        }))
    }

    /// The initializers of `MASS_MATRIX_TEXT` and `FORCING_TEXT`: for a
    /// dense layout the N×N array literal of the entries' texts; for a
    /// sparse one an array of the text of 0 with each nonzero entry's text
    /// written in, in a `const` block.
    pub(super) fn entry_text_values(&self, nl: &Literal) -> (TokenStream, TokenStream) {
        let super::text::EntryTexts {
            upper,
            zero,
            dense,
            forcing,
        } = self.mass_entry_texts();
        let forcing = quote!([#(#forcing),*]);
        let mass = match dense {
            Some(rows) => {
                let rows = rows.iter().map(|row| quote!([#(#row),*]));
                quote!([#(#rows),*])
            }
            None => {
                let m = Ident::new("text", Span::mixed_site());
                let writes = upper.iter().map(|(i, j, s)| {
                    let (il, jl) = (lit(*i), lit(*j));
                    if i == j {
                        quote!(#m[#il][#jl] = #s;)
                    } else {
                        quote!(#m[#il][#jl] = #s; #m[#jl][#il] = #m[#il][#jl];)
                    }
                });
                quote!({
                    let mut #m = [[#zero; #nl]; #nl];
                    #(#writes)*
                    #m
                })
            }
        };
        (mass, forcing)
    }
}
