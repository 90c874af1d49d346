//! The constrained part of the generated code: `CONSTRAINTS`, `HOLONOMIC`,
//! `impl Constrained<N, K, C>` and the written-out KKT solve of
//! `constrained_motion`.

use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::{format_ident, quote};

use super::derive::Derived;
use super::methods::METHODS;
use super::signature::{Side, Signatures, lit};

impl Derived {
    /// With constraints: the constants `CONSTRAINTS` (each constraint as
    /// text) and `HOLONOMIC`, and `impl Constrained<N, K, C>` forwarding to
    /// the inherent constraint methods; nothing without constraints.
    pub(super) fn constrained_impl(&self, sigs: &Signatures) -> TokenStream {
        let Some(c) = &self.constraints else {
            return TokenStream::new();
        };
        let name = &self.model.name;
        let Signatures {
            krate, nl, kl, cl, ..
        } = sigs;
        let texts = self.constraint_texts();
        let h = lit(c.holonomic);
        // c = [φ_t; b] identically zero: the constraint forces do no work.
        let workless = c.bias.iter().all(|&b| self.graph.is_zero(b));
        let methods = METHODS.iter().filter(|m| m.only_with_constraints).map(|m| {
            let fname = format_ident!("{}", m.name);
            let params = sigs.params(m.args, Side::Trait, true, Ident::clone);
            let ret = sigs.returns(m.returns);
            let call = sigs.call(Some(quote!(self)), m.args);
            quote! {
                #[inline]
                fn #fname(&self, #params) -> #ret {
                    #name::#fname(#call)
                }
            }
        });
        let motion = self.written_kkt(sigs, c.residual.len());
        quote! {
            impl #name {
                /// Each constraint as text, holonomic ones (`phi[i] = 0`) first, then
                /// velocity ones (`psi[i] = A q̇ + b = 0`), in the notation of `EQUATIONS`.
                pub const CONSTRAINTS: [&'static str; #cl] = [#(#texts),*];
                /// How many of the constraints (the first rows) are holonomic.
                pub const HOLONOMIC: usize = #h;
            }
            #[automatically_derived]
            impl #krate::__private::Constrained<#nl, #kl, #cl> for #name {
                const CONSTRAINTS: [&'static str; #cl] = #name::CONSTRAINTS;
                const HOLONOMIC: usize = #h;
                const WORKLESS: bool = #workless;
                #(#methods)*
                #motion
            }
        }
    }

    /// `Constrained::constrained_motion` written out: M's planned LDLᵀ solve
    /// (the plan of `accelerations`) for f and each column of Jᵀ, the
    /// Schur complement S = J M⁻¹ Jᵀ, its Cholesky with the runtime's rank
    /// test (each pivot relative to its diagonal entry and to S's largest),
    /// λ and q̈, straight-line. Any failed check (a pivot of M or S,
    /// a non-finite result) leaves for the runtime's `solve_kkt` on the same
    /// M, f, J and γ, so the error values are the runtime's, word for word.
    /// Nothing (the trait's default, `solve_kkt`) where M has no plan.
    fn written_kkt(&self, sigs: &Signatures, nc: usize) -> TokenStream {
        let Some(plan) = self.solve_plan() else {
            return TokenStream::new();
        };
        let Signatures {
            krate,
            na,
            nl,
            kl,
            cl,
            ..
        } = sigs;
        let n = self.model.coords.len();
        let id = |s: String| Ident::new(&s, Span::mixed_site());
        let (t, q, v, u) = (
            id("t".into()),
            id("q".into()),
            id("v".into()),
            id("u".into()),
        );
        let (m, f, j, gamma) = (
            id("m".into()),
            id("f".into()),
            id("j".into()),
            id("gamma".into()),
        );
        let label = syn::Lifetime::new("'kkt_failed", Span::mixed_site());
        let fail = quote!(break #label;);
        let idx = |i: usize| Literal::usize_unsuffixed(i);
        let mass = |a: usize, b: usize| {
            let (a, b) = (idx(a), idx(b));
            quote!(#m[(#a, #b)])
        };
        // x = M⁻¹ f and y_a = M⁻¹ (row a of J)ᵀ.
        let (solve_f, x) = plan.render(
            &mass,
            &|i| {
                let i = idx(i);
                quote!(#f[#i])
            },
            &fail,
            "kkt_x",
        );
        let mut body = solve_f;
        let mut ys = Vec::with_capacity(nc);
        for a in 0..nc {
            let al = idx(a);
            let (solve, y) = plan.render(
                &mass,
                &|i| {
                    let i = idx(i);
                    quote!(#j[(#al, #i)])
                },
                &fail,
                &format!("kkt_y{a}_"),
            );
            body.extend(solve);
            ys.push(y);
        }
        let jt = |a: usize, i: usize| {
            let (a, i) = (idx(a), idx(i));
            quote!(#j[(#a, #i)])
        };
        // S (lower triangle) and r = J x − γ.
        let s_id = |a: usize, b: usize| id(format!("kkt_s{a}_{b}"));
        let r_id = |a: usize| id(format!("kkt_r{a}"));
        for a in 0..nc {
            for (b, yb) in ys.iter().enumerate().take(a + 1) {
                let terms = (0..n).map(|i| {
                    let (ja, ybi) = (jt(a, i), &yb[i]);
                    quote!(#ja * #ybi)
                });
                let sab = s_id(a, b);
                body.extend(quote!(let #sab: f64 = 0.0 #(+ #terms)*;));
            }
            let terms = (0..n).map(|i| {
                let (ja, xi) = (jt(a, i), &x[i]);
                quote!(#ja * #xi)
            });
            let ra = r_id(a);
            let al = idx(a);
            body.extend(quote!(let #ra: f64 = 0.0 #(+ #terms)* - #gamma[#al];));
        }
        // Cholesky of S with the runtime's test: the pivot relative to its
        // diagonal entry and to S's largest diagonal entry (the scale of J
        // in M's metric) must exceed RANK_TOLERANCE.
        let l_id = |a: usize, b: usize| id(format!("kkt_l{a}_{b}"));
        let scale = id("kkt_scale".into());
        let diagonal = (0..nc).map(|k| {
            let skk = s_id(k, k);
            quote!(.max(#skk))
        });
        body.extend(quote!(let #scale: f64 = 0.0f64 #(#diagonal)*;));
        for k in 0..nc {
            let minus = (0..k).map(|p| {
                let lkp = l_id(k, p);
                quote!(- #lkp * #lkp)
            });
            let (skk, lkk, d) = (s_id(k, k), l_id(k, k), id(format!("kkt_d{k}")));
            body.extend(quote! {
                let #d: f64 = #skk #(#minus)*;
                if !(#d.is_finite() && #skk > 0.0
                    && #d / #skk.max(#scale) > #krate::__private::RANK_TOLERANCE) {
                    #fail
                }
                let #lkk: f64 = #d.sqrt();
            });
            for i in k + 1..nc {
                let minus = (0..k).map(|p| {
                    let (lip, lkp) = (l_id(i, p), l_id(k, p));
                    quote!(- #lip * #lkp)
                });
                let (sik, lik) = (s_id(i, k), l_id(i, k));
                body.extend(quote!(let #lik: f64 = (#sik #(#minus)*) / #lkk;));
            }
        }
        // L Lᵀ λ = r.
        let w_id = |a: usize| id(format!("kkt_w{a}"));
        for a in 0..nc {
            let minus = (0..a).map(|p| {
                let (lap, wp) = (l_id(a, p), w_id(p));
                quote!(- #lap * #wp)
            });
            let (wa, ra, laa) = (w_id(a), r_id(a), l_id(a, a));
            body.extend(quote!(let #wa: f64 = (#ra #(#minus)*) / #laa;));
        }
        let lam_id = |a: usize| id(format!("kkt_lambda{a}"));
        for a in (0..nc).rev() {
            let minus = (a + 1..nc).map(|p| {
                let (lpa, lp) = (l_id(p, a), lam_id(p));
                quote!(- #lpa * #lp)
            });
            let (la, wa, laa) = (lam_id(a), w_id(a), l_id(a, a));
            body.extend(quote!(let #la: f64 = (#wa #(#minus)*) / #laa;));
        }
        let qdd: Vec<TokenStream> = (0..n)
            .map(|i| {
                let xi = &x[i];
                let minus = (0..nc).map(|a| {
                    let (ya, la) = (&ys[a][i], lam_id(a));
                    quote!(- #ya * #la)
                });
                quote!(#xi #(#minus)*)
            })
            .collect();
        let reactions: Vec<TokenStream> = (0..n)
            .map(|i| {
                let terms = (0..nc).map(|a| {
                    let (ja, la) = (jt(a, i), lam_id(a));
                    quote!(- #ja * #la)
                });
                quote!(0.0 #(#terms)*)
            })
            .collect();
        let lambdas: Vec<Ident> = (0..nc).map(lam_id).collect();
        let (acc, lam, reac) = (
            id("kkt_acc".into()),
            id("kkt_lam".into()),
            id("kkt_reac".into()),
        );
        body.extend(quote! {
            let #acc = #na::SVector::<f64, #nl>::from_array_storage(#na::ArrayStorage([[#(#qdd),*]]));
            let #lam =
                #na::SVector::<f64, #cl>::from_array_storage(#na::ArrayStorage([[#(#lambdas),*]]));
            if !(#acc.iter().all(|a| a.is_finite()) && #lam.iter().all(|a| a.is_finite())) {
                #fail
            }
            let #reac =
                #na::SVector::<f64, #nl>::from_array_storage(#na::ArrayStorage([[#(#reactions),*]]));
            return ::core::result::Result::Ok(#krate::__private::Motion {
                accelerations: #acc,
                multipliers: #lam,
                reactions: #reac,
            });
        });
        quote! {
            #[inline]
            #[allow(clippy::all)]
            fn constrained_motion(
                &self,
                #t: f64,
                #q: &#na::SVector<f64, #nl>,
                #v: &#na::SVector<f64, #nl>,
                #u: &#na::SVector<f64, #kl>,
            ) -> ::core::result::Result<
                #krate::__private::Motion<#nl, #cl>,
                #krate::__private::MassMatrixError,
            > {
                let (#m, #f) =
                    <Self as #krate::__private::System<#nl, #kl>>::mass_matrix_and_forcing(
                        self, #t, #q, #v, #u,
                    );
                let #j = <Self as #krate::__private::Constrained<#nl, #kl, #cl>>::constraint_jacobian(
                    self, #t, #q,
                );
                let #gamma = <Self as #krate::__private::Constrained<#nl, #kl, #cl>>::constraint_gamma(
                    self, #t, #q, #v,
                );
                #label: {
                    #body
                }
                #krate::__private::solve_kkt(#m, #f, &#j, &#gamma)
            }
        }
    }
}
