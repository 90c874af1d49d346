//! Code generation: the inherent methods of the table, each rendered from
//! the program it is cut from (or composed from other methods), the
//! constants, and the `impl System<N, K>` forwarding to them.

use std::collections::HashSet;

use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::{format_ident, quote};

use super::derive::Derived;
use super::methods::{Body, Cut, METHODS, Method, Returns, by_name};
use super::model::Model;
use super::signature::{Side, Signatures, doc_attrs, lit};
use crate::emit::{Program, Renderer};
use crate::expr::Sym;
use crate::print::Style;
use crate::solve::SpdSolve;

impl Derived {
    /// The generated items (everything but the struct itself).
    pub fn generate(&self) -> TokenStream {
        let body = self.items();
        let source = format_source(&body);
        let name = &self.model.name;
        let text = self.equations_text(Style::Text);
        let latex = self.equations_text(Style::Latex);
        // An array field's length names a Rust constant: it must agree with
        // the attribute's `const`, or the model would silently differ.
        let mut checked = HashSet::new();
        let checks = self.model.const_checks.iter().filter(|(id, _)| checked.insert(id.to_string())).map(|(id, n)| {
            let msg = format!(
                "the Rust constant `{id}` differs from `const {id} = {n}` in `#[lagrangian(...)]`"
            );
            let n = Literal::i64_unsuffixed(*n);
            quote::quote_spanned!(id.span()=> const _: () = ::core::assert!(#id == #n, #msg);)
        });
        let (mass_text, forcing_text) = self.entry_texts();
        let mass_rows = mass_text.iter().map(|row| quote!([#(#row),*]));
        let nl = lit(self.model.coords.len());
        let tracked = self.urdf_file.as_ref().map(|p| {
            let p = p.to_string_lossy();
            quote!(
                const _: &[u8] = ::core::include_bytes!(#p);
            )
        });
        let urdf_items = self
            .urdf_items
            .as_ref()
            // The file's numbers as written: 6.28318530718 is the file's
            // limit, not a mistyped τ.
            .map(|items| quote!(#[allow(clippy::approx_constant)] impl #name { #items }));
        quote! {
            #body
            #(#checks)*
            #tracked
            #urdf_items
            impl #name {
                /// The derived expression of each mass-matrix entry `M[i][j]`, as text in
                /// the notation of `EQUATIONS`.
                pub const MASS_MATRIX_TEXT: [[&'static str; #nl]; #nl] = [#(#mass_rows),*];
                /// The derived expression of each forcing entry `f[i]`, as text in the
                /// notation of `EQUATIONS`.
                pub const FORCING_TEXT: [&'static str; #nl] = [#(#forcing_text),*];
                /// The derived equations as text: T, V, Q, the upper triangle of M, and f.
                pub const EQUATIONS: &'static str = #text;
                /// The derived equations as LaTeX (an `aligned` environment).
                pub const EQUATIONS_LATEX: &'static str = #latex;
                /// The Rust that `#[lagrangian]` generated for this struct, formatted
                /// (the constants of this impl block excluded).
                pub const GENERATED_RUST: &'static str = #source;
            }
        }
    }

    /// A method's doc with the lines of `EQUATIONS` it computes (and the
    /// shared names those lines use, defined first), or the doc alone.
    fn with_equations(&self, method: &Method) -> String {
        if method.equations.is_empty() {
            return method.doc.to_string();
        }
        format!(
            "{}\n\n```text\n{}\n```",
            method.doc,
            self.equations_excerpt(method.equations)
        )
    }

    /// The inherent impl, every method of the table, and the `System` impl.
    fn items(&self) -> TokenStream {
        let m = &self.model;
        let name = &m.name;
        let nc = self.constraints.as_ref().map_or(0, |c| c.residual.len());
        let sigs = Signatures::new(&m.krate, m.coords.len(), m.inputs.len()).with_constraints(nc);
        let coords = Model::strings(&m.coords);
        let inputs = Model::strings(&m.inputs);
        let programs = self.mass_and_forcing_programs();
        let plan = self.solve_plan();
        let derived = self.jacobians.is_some();
        let constrained = self.constraints.is_some();
        let methods = METHODS
            .iter()
            .filter(|method| derived || !method.only_with_jacobians)
            .filter(|method| constrained || !method.only_with_constraints)
            .map(|method| match method.body {
                Body::Program(cut) => {
                    let doc = self.with_equations(method);
                    self.function(method, &doc, &programs.cut(self, cut), None, &sigs)
                }
                Body::Accelerations => match &plan {
                    Some(plan) => {
                        let program = programs.cut(self, Cut::Solve);
                        self.function(method, method.doc, &program, Some(plan), &sigs)
                    }
                    None => {
                        let both = sigs.call(None, by_name("mass_matrix_and_forcing").args);
                        let krate = &sigs.krate;
                        composed(
                            method,
                            method.fallback_doc,
                            &sigs,
                            quote! {
                                let (m, f) = self.mass_matrix_and_forcing(#both);
                                #krate::__private::solve_spd(m, f)
                            },
                        )
                    }
                },
                Body::Jacobians if derived => {
                    let krate = &sigs.krate;
                    let forcing = sigs.call(None, by_name("forcing_jacobians").args);
                    let mass = sigs.call(None, by_name("mass_matrix_derivatives").args);
                    composed(
                        method,
                        method.doc,
                        &sigs,
                        quote! {
                            let (forcing_q, forcing_v, forcing_u) = self.forcing_jacobians(#forcing);
                            #krate::__private::Jacobians {
                                forcing_q,
                                forcing_v,
                                forcing_u,
                                mass_q: self.mass_matrix_derivatives(#mass),
                            }
                        },
                    )
                }
                Body::Jacobians => {
                    let Signatures { krate, nl, kl, .. } = &sigs;
                    let fname = format_ident!("{}", method.name);
                    let args = sigs.trait_call(method.args);
                    composed(
                        method,
                        method.fallback_doc,
                        &sigs,
                        quote!(<Self as #krate::__private::System<#nl, #kl>>::#fname(#args)),
                    )
                }
            });
        let methods: Vec<TokenStream> = methods.collect();
        let trait_impl = sigs.trait_impl(
            name,
            derived,
            |method| {
                let fname = format_ident!("{}", method.name);
                let call = sigs.call(Some(quote!(self)), method.args);
                quote!(Self::#fname(#call))
            },
            entry_text_methods(name),
        );
        let constrained_impl = self.constrained_impl(&sigs);
        let Signatures { nl, kl, .. } = &sigs;
        quote! {
            impl #name {
                /// Names of the generalized coordinates, in declaration order.
                pub const COORDINATES: [&'static str; #nl] = [#(#coords),*];
                /// Names of the inputs, in declaration order.
                pub const INPUTS: [&'static str; #kl] = [#(#inputs),*];
                #(#methods)*
            }
            #trait_impl
            #constrained_impl
        }
    }

    /// A method rendered from its program; with a plan, the written-out
    /// solve of M q̈ = f over the program's M (i ≥ j) and f.
    fn function(
        &self,
        method: &Method,
        doc: &str,
        program: &Program,
        plan: Option<&SpdSolve>,
        sigs: &Signatures,
    ) -> TokenStream {
        let m = &self.model;
        let n = m.coords.len();
        let used: HashSet<Sym> = program.symbols.iter().copied().collect();
        let vel_names = velocity_names(m);
        let Signatures {
            t,
            q,
            v,
            u,
            na,
            krate,
            nl,
            kl,
            ..
        } = sigs;
        let bind = |s: Sym| -> TokenStream {
            match s {
                Sym::Time => TokenStream::new(),
                Sym::Param(i) => {
                    let p = &m.params[i as usize];
                    let (local, field) = (&p.local, p.field());
                    quote!(let #local: f64 = #field;)
                }
                Sym::Coord(i) => {
                    let c = &m.coords[i as usize].local;
                    let il = lit(i as usize);
                    quote!(let #c: f64 = #q[#il];)
                }
                Sym::Vel(i) => {
                    let c = &vel_names[i as usize];
                    let il = lit(i as usize);
                    quote!(let #c: f64 = #v[#il];)
                }
                Sym::Input(i) => {
                    let c = &m.inputs[i as usize].local;
                    let il = lit(i as usize);
                    quote!(let #c: f64 = #u[#il];)
                }
            }
        };
        let symbol = |s: Sym| -> TokenStream {
            match s {
                Sym::Time => quote!(#t),
                Sym::Param(i) => {
                    let p = &m.params[i as usize].local;
                    quote!(#p)
                }
                Sym::Coord(i) => {
                    let c = &m.coords[i as usize].local;
                    quote!(#c)
                }
                Sym::Vel(i) => {
                    let c = &vel_names[i as usize];
                    quote!(#c)
                }
                Sym::Input(i) => {
                    let c = &m.inputs[i as usize].local;
                    quote!(#c)
                }
            }
        };
        let renderer = Renderer {
            symbol: &symbol,
            prefix: "tmp",
        };
        let (stmts, outs) = renderer.render_with_bindings(program, Some(&bind));
        // A failed written-out solve recomputes M and f to say which failure
        // it was, so it reads every argument.
        let uses = |id: &Ident| {
            plan.is_some()
                || used.iter().any(|s| match s {
                    Sym::Time => id == t,
                    Sym::Param(_) => false,
                    Sym::Coord(_) => id == q,
                    Sym::Vel(_) => id == v,
                    Sym::Input(_) => id == u,
                })
        };
        let params = sigs.params(method.args, Side::Inherent, false, |id| {
            if uses(id) {
                id.clone()
            } else {
                let mut x = format_ident!("_{}", id);
                x.set_span(Span::mixed_site());
                x
            }
        });
        // Matrices are built straight from their column-major array storage:
        // no iterator, no length check.
        let columns = |outs: &[TokenStream], rows: usize| -> TokenStream {
            let cols = outs.chunks(rows).map(|c| quote!([#(#c),*]));
            quote!(#na::ArrayStorage([#(#cols),*]))
        };
        let value = match method.returns {
            Returns::Scalar => outs[0].clone(),
            Returns::Vector => {
                let s = columns(&outs, n);
                quote!(#na::SVector::<f64, #nl>::from_array_storage(#s))
            }
            Returns::Matrix => {
                let s = columns(&outs, n);
                quote!(#na::SMatrix::<f64, #nl, #nl>::from_array_storage(#s))
            }
            Returns::ForcingJacobians => {
                let (qo, rest) = outs.split_at(n * n);
                let (vo, uo) = rest.split_at(n * n);
                let (qs, vs, us) = (columns(qo, n), columns(vo, n), columns(uo, n));
                quote!((
                    #na::SMatrix::<f64, #nl, #nl>::from_array_storage(#qs),
                    #na::SMatrix::<f64, #nl, #nl>::from_array_storage(#vs),
                    #na::SMatrix::<f64, #nl, #kl>::from_array_storage(#us),
                ))
            }
            Returns::MatrixArray => {
                let ms = outs.chunks(n * n).map(|c| {
                    let s = columns(c, n);
                    quote!(#na::SMatrix::<f64, #nl, #nl>::from_array_storage(#s))
                });
                quote!([#(#ms),*])
            }
            Returns::Accelerations => {
                let plan = plan.expect("accelerations are rendered with their plan");
                let tri = |i: usize, j: usize| j * n - j * (j + 1) / 2 + i;
                let ntri = n * (n + 1) / 2;
                // Every failed check leaves the block for one failure path.
                let label = syn::Lifetime::new("'ldl_failed", Span::mixed_site());
                let fail = quote!(break #label;);
                // Each entry is read once by the plan, so inlined expressions
                // are not duplicated.
                let (solve, sol) = plan.render(
                    &|i, j| outs[tri(i, j)].clone(),
                    &|i| outs[ntri + i].clone(),
                    &fail,
                    "ldl",
                );
                let s = columns(&sol, n);
                let finite = sol.iter().enumerate().map(|(i, a)| {
                    if i == 0 {
                        quote!(#a.is_finite())
                    } else {
                        quote!(&& #a.is_finite())
                    }
                });
                let finite: TokenStream = finite.collect();
                let both = sigs.call(None, by_name("mass_matrix_and_forcing").args);
                quote!({
                    #label: {
                        #solve
                        if !(#finite) {
                            break #label;
                        }
                        return ::core::result::Result::Ok(#na::SVector::<f64, #nl>::from_array_storage(#s));
                    }
                    ::core::result::Result::Err(#krate::__private::solve_failure(
                        self.mass_matrix_and_forcing(#both),
                    ))
                })
            }
            Returns::MatrixVector => {
                let (mo, fo) = outs.split_at(n * n);
                let ms = columns(mo, n);
                let fs = columns(fo, n);
                quote!((
                    #na::SMatrix::<f64, #nl, #nl>::from_array_storage(#ms),
                    #na::SVector::<f64, #nl>::from_array_storage(#fs),
                ))
            }
            Returns::ConstraintVector => {
                let s = columns(&outs, outs.len());
                let cl = &sigs.cl;
                quote!(#na::SVector::<f64, #cl>::from_array_storage(#s))
            }
            Returns::ConstraintMatrix => {
                let cl = &sigs.cl;
                let rows = outs.len() / n.max(1);
                let s = if rows == 0 {
                    quote!(#na::ArrayStorage([[]; #nl]))
                } else {
                    columns(&outs, rows)
                };
                quote!(#na::SMatrix::<f64, #cl, #nl>::from_array_storage(#s))
            }
            Returns::Jacobians => unreachable!("`jacobians` is composed, not rendered"),
        };
        let ret = sigs.returns(method.returns);
        let fname = format_ident!("{}", method.name);
        let doc = doc_attrs(doc, true);
        quote! {
            #doc
            #[inline]
            #[allow(clippy::all)]
            pub fn #fname(&self, #params) -> #ret {
                #stmts
                #value
            }
        }
    }
}

impl Derived {
    /// With constraints: the constants `CONSTRAINTS` (each constraint as
    /// text) and `HOLONOMIC`, and `impl Constrained<N, K, C>` forwarding to
    /// the inherent constraint methods; nothing without constraints.
    fn constrained_impl(&self, sigs: &Signatures) -> TokenStream {
        let Some(c) = &self.constraints else {
            return TokenStream::new();
        };
        let name = &self.model.name;
        let Signatures {
            krate, nl, kl, cl, ..
        } = sigs;
        let texts = self.constraint_texts();
        let h = lit(c.holonomic);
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
                #(#methods)*
                #motion
            }
        }
    }

    /// `Constrained::constrained_motion` written out: M's planned LDLᵀ solve
    /// (the plan of `accelerations`) for f and each column of Jᵀ, the
    /// Schur complement S = J M⁻¹ Jᵀ, its Cholesky with the runtime's rank
    /// test, λ and q̈, straight-line. Any failed check (a pivot of M or S,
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
        // diagonal entry must exceed RANK_TOLERANCE.
        let l_id = |a: usize, b: usize| id(format!("kkt_l{a}_{b}"));
        for k in 0..nc {
            let minus = (0..k).map(|p| {
                let lkp = l_id(k, p);
                quote!(- #lkp * #lkp)
            });
            let (skk, lkk, d) = (s_id(k, k), l_id(k, k), id(format!("kkt_d{k}")));
            body.extend(quote! {
                let #d: f64 = #skk #(#minus)*;
                if !(#d.is_finite() && #skk > 0.0
                    && #d / #skk > #krate::__private::RANK_TOLERANCE) {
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
            let #acc = #na::SVector::<f64, #nl>::new(#(#qdd),*);
            let #lam = #na::SVector::<f64, #cl>::new(#(#lambdas),*);
            if !(#acc.iter().all(|a| a.is_finite()) && #lam.iter().all(|a| a.is_finite())) {
                #fail
            }
            let #reac = #na::SVector::<f64, #nl>::new(#(#reactions),*);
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

/// The `System` methods that give an entry's derived expression as text,
/// from `MASS_MATRIX_TEXT` and `FORCING_TEXT`.
fn entry_text_methods(name: &Ident) -> TokenStream {
    let id = |s: &str| Ident::new(s, Span::mixed_site());
    let (i, j, row) = (id("i"), id("j"), id("row"));
    quote! {
        #[inline]
        fn mass_matrix_entry_text(&self, #i: usize, #j: usize) -> ::core::option::Option<&'static str> {
            #name::MASS_MATRIX_TEXT.get(#i).and_then(|#row| #row.get(#j)).copied()
        }
        #[inline]
        fn forcing_entry_text(&self, #i: usize) -> ::core::option::Option<&'static str> {
            #name::FORCING_TEXT.get(#i).copied()
        }
    }
}

/// A method whose body calls other methods.
fn composed(method: &Method, doc: &str, sigs: &Signatures, body: TokenStream) -> TokenStream {
    let doc = doc_attrs(doc, false);
    let fname = format_ident!("{}", method.name);
    let params = sigs.params(method.args, Side::Inherent, true, Ident::clone);
    let ret = sigs.returns(method.returns);
    quote! {
        #doc
        #[inline]
        pub fn #fname(&self, #params) -> #ret {
            #body
        }
    }
}

/// Locals for the velocities: `{coordinate}_dot`, made unique.
fn velocity_names(m: &Model) -> Vec<Ident> {
    let mut taken: HashSet<String> = m
        .params
        .iter()
        .chain(&m.coords)
        .chain(&m.inputs)
        .map(|e| e.local.to_string())
        .collect();
    m.coords
        .iter()
        .map(|c| &c.local)
        .map(|c| {
            let mut name = format!("{c}_dot");
            while taken.contains(&name) {
                name.push('_');
            }
            taken.insert(name.clone());
            Ident::new(&name, c.span())
        })
        .collect()
}

/// The generated tokens as formatted Rust source.
fn format_source(tokens: &TokenStream) -> String {
    match syn::parse2::<syn::File>(tokens.clone()) {
        Ok(file) => prettyplease::unparse(&file),
        Err(_) => tokens.to_string(),
    }
}
