//! Code generation: the inherent methods of the table, each rendered from
//! the program it is cut from (or composed from other methods), the
//! constants, and the `impl System<N, K>` forwarding to them.

use std::collections::HashSet;

use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::{format_ident, quote};

use super::derive::Derived;
use super::methods::{Body, Cut, METHODS, Method, Returns, by_name};
use super::model::Model;
use super::prepared::{Prep, prepared_value};
use super::signature::{Side, Signatures, doc_attrs, lit};
use crate::emit::{Program, Renderer};
use crate::expr::Sym;
use crate::parse::Scalar;
use crate::print::Style;

/// Why code generation never meets an integration variable: `integral(..)`
/// removes its variable from what it returns, and the derivation refuses a
/// declaration with one left (`derive.rs`).
const INTEGRATED_AWAY: &str = "integration variables are integrated away in lowering";
use crate::solve::{SpdSolve, Test};

/// The most operations (M and f's program and the solve) of an
/// `accelerations_and_forces`, the integrators' right-hand side, that is
/// always inlined. (`accelerations` is left to LLVM: inlined into a loop of
/// its own, as in `benches/integrator.rs`, its `sin_cos` pairs came apart
/// into separate `sin` and `cos` calls, 20 % more instructions.)
const ALWAYS_INLINE_OPS: usize = 120;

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
        let nl = lit(self.model.coords.len());
        let (mass_text, forcing_text) = self.entry_text_values(&nl);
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
        // The elementary functions as methods of `math::Float` too: with std
        // `x.sin()` is still f64's inherent method (inherent methods come
        // first), without std, where f64 has none, the trait's (libm). The
        // anonymous const scopes the import to the generated impls.
        let krate = &self.model.krate;
        quote! {
            const _: () = {
                #[allow(unused_imports)]
                use #krate::__private::math::Float as _;
                #body
            };
            #(#checks)*
            #tracked
            #urdf_items
            impl #name {
                /// The derived expression of each mass-matrix entry `M[i][j]`, as text in
                /// the notation of `EQUATIONS`.
                pub const MASS_MATRIX_TEXT: [[&'static str; #nl]; #nl] = #mass_text;
                /// The derived expression of each forcing entry `f[i]`, as text in the
                /// notation of `EQUATIONS`.
                pub const FORCING_TEXT: [&'static str; #nl] = #forcing_text;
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
        let always_inline = plan.as_ref().is_some_and(|plan| {
            programs.cut(self, Cut::Solve).op_count() + plan.op_count() <= ALWAYS_INLINE_OPS
        });
        let derived = self.jacobians.is_some();
        let constrained = self.constraints.is_some();
        // The integrators' right-hand side with the values of the
        // parameters alone computed once per run (`prepared.rs`).
        // An f32 system has the inherent methods alone: the runtime's
        // `System`, `Prepared` and `Jacobians` are f64.
        let single = m.scalar == Scalar::F32;
        let prepared = plan.as_ref().filter(|_| !single).and_then(|plan| {
            let program = super::merge::merge(
                &programs.cut(self, Cut::Solve),
                &programs.cut(self, Cut::Forces),
            );
            let method = by_name("accelerations_and_forces");
            self.prepared_methods(method, &program, plan, always_inline, &sigs)
        });
        let (prepared_inherent, prepared_trait) = prepared.unzip();
        let methods = METHODS
            .iter()
            .filter(|method| derived || !method.only_with_jacobians)
            .filter(|method| constrained || !method.only_with_constraints)
            .filter(|method| !(single && method.body == Body::Jacobians))
            .map(|method| match method.body {
                Body::Program(cut) => {
                    let doc = self.with_equations(method);
                    self.function(method, &doc, &programs.cut(self, cut), None, &sigs, None)
                }
                Body::Accelerations => match &plan {
                    Some(plan) => {
                        let program = programs.cut(self, Cut::Solve);
                        self.function(
                            method,
                            method.doc,
                            &program,
                            Some(Solve {
                                plan,
                                always_inline: false,
                            }),
                            &sigs,
                            None,
                        )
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
                Body::AccelerationsAndForces => match &plan {
                    Some(plan) => {
                        let program = super::merge::merge(
                            &programs.cut(self, Cut::Solve),
                            &programs.cut(self, Cut::Forces),
                        );
                        self.function(
                            method,
                            method.doc,
                            &program,
                            Some(Solve {
                                plan,
                                always_inline,
                            }),
                            &sigs,
                            None,
                        )
                    }
                    None => {
                        let args = sigs.call(None, method.args);
                        composed(
                            method,
                            method.fallback_doc,
                            &sigs,
                            quote! {
                                let a = self.accelerations(#args)?;
                                ::core::result::Result::Ok((a, self.generalized_forces(#args)))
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
            |method| method.body == Body::AccelerationsAndForces && always_inline,
            {
                let entry_text = entry_text_methods(name);
                quote!(#prepared_trait #entry_text)
            },
        );
        let constrained_impl = self.constrained_impl(&sigs);
        let (output_methods, outputs_impl) = self.output_items(&sigs);
        let Signatures { nl, kl, .. } = &sigs;
        if single {
            let inherent = quote! {
                impl #name {
                    /// Names of the generalized coordinates, in declaration order.
                    pub const COORDINATES: [&'static str; #nl] = [#(#coords),*];
                    /// Names of the inputs, in declaration order.
                    pub const INPUTS: [&'static str; #kl] = [#(#inputs),*];
                    #(#methods)*
                }
            };
            return crate::emit::scalar::retype(inherent, m.scalar);
        }
        quote! {
            impl #name {
                /// Names of the generalized coordinates, in declaration order.
                pub const COORDINATES: [&'static str; #nl] = [#(#coords),*];
                /// Names of the inputs, in declaration order.
                pub const INPUTS: [&'static str; #kl] = [#(#inputs),*];
                #(#methods)*
                #prepared_inherent
                #output_methods
            }
            #trait_impl
            #constrained_impl
            #outputs_impl
        }
    }

    /// A method rendered from its program; with a plan, the written-out
    /// solve of M q̈ = f over the program's M (i ≥ j) and f, inlined into
    /// every caller when `always_inline`: a small right-hand side costs no
    /// more than the call, its result through memory and the spills around
    /// it, so the integrator's stages get it inline whatever LLVM's cost
    /// model says.
    pub(super) fn function(
        &self,
        method: &Method,
        doc: &str,
        program: &Program,
        solve: Option<Solve<'_>>,
        sigs: &Signatures,
        prep: Option<&Prep<'_>>,
    ) -> TokenStream {
        let plan = solve.as_ref().map(|s| s.plan);
        let always_inline = solve.as_ref().is_some_and(|s| s.always_inline);
        let m = &self.model;
        let n = m.coords.len();
        let np = m.params.len();
        // With prepared values: value k, `Sym::Param(np + k)` in the program.
        let value = |i: u32| prep.and_then(|p| p.hoisted.value(Sym::Param(i)));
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
                Sym::Param(i) if value(i).is_some() => {
                    let k = value(i).unwrap_or_default();
                    let (id, kl) = (prepared_value(k), lit(k));
                    let prepared = prep.map(|p| &p.ident);
                    quote!(let #id: f64 = #prepared.0[#kl];)
                }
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
                Sym::Var(_) => unreachable!("{INTEGRATED_AWAY}"),
            }
        };
        let symbol = |s: Sym| -> TokenStream {
            match s {
                Sym::Time => quote!(#t),
                Sym::Param(i) if value(i).is_some() => {
                    let id = prepared_value(value(i).unwrap_or_default());
                    quote!(#id)
                }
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
                Sym::Var(_) => unreachable!("{INTEGRATED_AWAY}"),
            }
        };
        let renderer = Renderer {
            symbol: &symbol,
            prefix: "tmp",
        };
        let (stmts, outs) = match prep {
            Some(p) => renderer.render_inlining(program, Some(&bind), p.inline),
            None => renderer.render_with_bindings(program, Some(&bind)),
        };
        let _ = np;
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
                    Sym::Var(_) => false,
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
        let params = match prep {
            Some(p) => {
                let id = &p.ident;
                quote!(#id: &#krate::__private::Prepared, #params)
            }
            None => params,
        };
        // Matrices are built straight from their column-major array storage:
        // no iterator, no length check.
        let columns = |outs: &[TokenStream], rows: usize| -> TokenStream {
            let cols = outs.chunks(rows).map(|c| quote!([#(#c),*]));
            quote!(#na::ArrayStorage([#(#cols),*]))
        };
        // What follows the bindings' block, when the value does not end
        // the function inside it.
        let mut tail = None;
        let value = match method.returns {
            Returns::Scalar => outs[0].clone(),
            Returns::Vector => {
                let s = columns(&outs, n);
                quote!(#na::SVector::<f64, #nl>::from_array_storage(#s))
            }
            Returns::Matrix => self.sparse_mass_value(&outs, na, nl).unwrap_or_else(|| {
                let s = columns(&outs, n);
                quote!(#na::SMatrix::<f64, #nl, #nl>::from_array_storage(#s))
            }),
            Returns::ForcingJacobians => self
                .sparse_forcing_jacobians_value(&outs, na, nl, kl)
                .unwrap_or_else(|| {
                    let (qo, rest) = outs.split_at(n * n);
                    let (vo, uo) = rest.split_at(n * n);
                    let (qs, vs, us) = (columns(qo, n), columns(vo, n), columns(uo, n));
                    quote!((
                        #na::SMatrix::<f64, #nl, #nl>::from_array_storage(#qs),
                        #na::SMatrix::<f64, #nl, #nl>::from_array_storage(#vs),
                        #na::SMatrix::<f64, #nl, #kl>::from_array_storage(#us),
                    ))
                }),
            Returns::MatrixArray => self
                .sparse_mass_derivatives_value(&outs, na, nl)
                .unwrap_or_else(|| {
                    let ms = outs.chunks(n * n).map(|c| {
                        let s = columns(c, n);
                        quote!(#na::SMatrix::<f64, #nl, #nl>::from_array_storage(#s))
                    });
                    quote!([#(#ms),*])
                }),
            Returns::Accelerations | Returns::AccelerationsAndForces => {
                let plan = plan.expect("accelerations are rendered with their plan");
                // M's lower triangle (its nonzero entries for a sparse M),
                // then f.
                let layout = self.mass_layout();
                // With Q, its n outputs follow f's (see `merge`).
                let forces = if method.returns == Returns::AccelerationsAndForces {
                    n
                } else {
                    0
                };
                let ntri = outs.len() - n - forces;
                // Every failed check leaves the block for one failure path.
                let label = syn::Lifetime::new("'ldl_failed", Span::mixed_site());
                let fail = quote!(break #label;);
                // Each entry is read once by the plan, so inlined expressions
                // are not duplicated.
                let mass = |i: usize, j: usize| {
                    layout
                        .lower_index(i, j)
                        .map_or_else(|| quote!(0.0), |k| outs[k].clone())
                };
                let forcing = |i: usize| outs[ntri + i].clone();
                // The deferred call (with `prep`) leaves q̈'s test to its
                // caller; its pivots are tested by a select when there is
                // one (no branch: a failure makes q̈₀ NaN), by the branch of
                // the others when there are more (a failure returns NaN).
                let deferred = prep.is_some_and(|p| p.deferred);
                let kept_pivots = match prep {
                    Some(p) => plan.pivots_of(&|i| !p.pre_steps[i]),
                    None => plan.pivots_of(&|_| true),
                };
                let deferred_test = match (deferred, kept_pivots) {
                    (true, 1) => Test::Deferred,
                    (true, _) => Test::Pivots,
                    (false, _) => Test::PivotsAndSolution,
                };
                let (solve, sol) = match prep {
                    // The steps of the prepared values are done: their
                    // slots are read from `prepared`, their pivots tested.
                    Some(p) => plan.render_steps(
                        &mass,
                        &forcing,
                        &fail,
                        "ldl",
                        &|i| !p.pre_steps[i],
                        &|k| {
                            p.slots.iter().position(|&s| s == k).map(|x| {
                                let (id, x) = (&p.ident, lit(p.hoisted.len() + x));
                                quote!(#id.0[#x])
                            })
                        },
                        deferred_test,
                    ),
                    None => plan.render_steps(
                        &mass,
                        &forcing,
                        &fail,
                        "ldl",
                        &|_| true,
                        &|_| None,
                        deferred_test,
                    ),
                };
                let s = columns(&sol, n);
                let both = sigs.call(None, by_name("mass_matrix_and_forcing").args);
                let acc = quote!(#na::SVector::<f64, #nl>::from_array_storage(#s));
                // With Q: its outputs follow the solve's (see `merge`).
                let ok = if method.returns == Returns::AccelerationsAndForces {
                    let forces = columns(&outs[ntri + n..], n);
                    quote!((#acc, #na::SVector::<f64, #nl>::from_array_storage(#forces)))
                } else {
                    acc
                };
                // The deferred call (with `prep`) returns its value, not a
                // `Result`: on a failed pivot, q̈ (and Q) NaN, which its
                // caller's test of q̈ sees.
                let value = if deferred {
                    ok.clone()
                } else {
                    quote!(::core::result::Result::Ok(#ok))
                };
                let solved = quote! {
                    #label: {
                        // Ends with one test: the pivots positive, they and
                        // q̈ finite (Σ (a − a) = 0 exactly when every a is);
                        // in the deferred call the pivots alone.
                        #solve
                        return #value;
                    }
                };
                let failure = match deferred {
                    // Out of line, as the others' `solve_failure`.
                    true => {
                        let nan = quote!(#na::SVector::<f64, #nl>::from_element(::core::f64::NAN));
                        let nan = if method.returns == Returns::AccelerationsAndForces {
                            quote!((#nan, #nan))
                        } else {
                            nan
                        };
                        quote!(#krate::__private::cold(|| #nan))
                    }
                    false => quote! {
                        ::core::result::Result::Err(#krate::__private::solve_failure(
                            self.mass_matrix_and_forcing(#both),
                        ))
                    },
                };
                if deferred && (deferred_test == Test::Deferred || kept_pivots == 0) {
                    // No branch to fail by (see `Test::Deferred`).
                    quote!({ #solve #ok })
                } else if plan.writes_array() {
                    // A large system: the failure path goes after the
                    // bindings' scope, not inside it, so the inlined
                    // `mass_matrix_and_forcing`'s `let`s do not nest in
                    // this function's (rustc's DWARF writer recurses once
                    // per nested scope; see `solve::ARRAY_SLOTS`).
                    tail = Some(failure);
                    solved
                } else {
                    quote!({
                        #solved
                        #failure
                    })
                }
            }
            Returns::MatrixVector => {
                let (mo, fo) = outs.split_at(outs.len() - n);
                let ms = self.sparse_mass_value(mo, na, nl).unwrap_or_else(|| {
                    let ms = columns(mo, n);
                    quote!(#na::SMatrix::<f64, #nl, #nl>::from_array_storage(#ms))
                });
                let fs = columns(fo, n);
                quote!((
                    #ms,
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
        let (ret, fname) = match prep {
            Some(p) if p.deferred => (
                sigs.deferred_returns(method.returns),
                format_ident!("{}_deferred", method.name),
            ),
            Some(_) => (
                sigs.returns(method.returns),
                format_ident!("{}_prepared", method.name),
            ),
            None => (
                sigs.returns(method.returns),
                format_ident!("{}", method.name),
            ),
        };
        let doc = doc_attrs(doc, true);
        let inline = if plan.is_some() && always_inline {
            quote!(#[inline(always)])
        } else {
            quote!(#[inline])
        };
        let body = match tail {
            None => quote!(#stmts #value),
            Some(tail) => quote!({ #stmts #value } #tail),
        };
        quote! {
            #doc
            #inline
            #[allow(clippy::all)]
            pub fn #fname(&self, #params) -> #ret {
                #body
            }
        }
    }
}

/// The written-out solve of a method that returns q̈: its plan, and whether
/// the method is always inlined (see [`ALWAYS_INLINE_OPS`]).
pub(super) struct Solve<'a> {
    pub plan: &'a SpdSolve,
    pub always_inline: bool,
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
pub(super) fn velocity_names(m: &Model) -> Vec<Ident> {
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
