//! The prepared values: what `accelerations_and_forces` computes from the
//! parameters alone (their products, M's entries and pivots that do not
//! depend on q, the pivots' reciprocals), computed once per run by
//! `prepared_values` and read by `accelerations_and_forces_prepared`, the
//! integrators' right-hand side. What a hand-written right-hand side keeps
//! in its struct; the split of the program is `emit/hoist.rs`'s, that of
//! the solve `SpdSolve::parameter_steps`'. Both functions compute every
//! value by the operations `accelerations_and_forces` uses, so the results
//! are the same to the bit; a pivot among the prepared values that fails
//! its test makes the solve's prepared values NaN, so the prepared call's
//! test of q̈ fails and it reports what `accelerations_and_forces` does
//! (its failure path is the same call).

use proc_macro2::{Ident, Span, TokenStream};
use quote::{format_ident, quote};

use super::codegen::Solve;
use super::derive::Derived;
use super::methods::Method;
use super::signature::{Side, Signatures, doc_attrs};
use crate::emit::{Hoisted, Operand, Program, Renderer, number};
use crate::expr::Sym;
use crate::solve::SpdSolve;

/// How many values the runtime's `Prepared` holds
/// (`lagrangian_runtime::PREPARED_CAPACITY`; the generated array literal
/// has this length, so a mismatch does not compile).
pub(super) const PREPARED_CAPACITY: usize = 64;

/// The most operations (the program and the solve) of an
/// `accelerations_and_forces` that gets a prepared twin: the twin adds at
/// most this much to what the emit budget bounds.
const PREPARED_MAX_OPS: usize = 5_000;

/// The prepared values must save at least 1/this of those operations.
const PREPARED_MIN_SHARE: usize = 50;

/// How `accelerations_and_forces_prepared` is rendered (see
/// `Derived::function`).
pub(super) struct Prep<'a> {
    /// The program split.
    pub hoisted: &'a Hoisted,
    /// The whole program's inline decisions, for the rest.
    pub inline: &'a [bool],
    /// The solve's steps done in `prepared_values`.
    pub pre_steps: &'a [bool],
    /// The solve's slots `prepared_values` gives, in order, after the
    /// program's values.
    pub slots: &'a [usize],
    /// The `prepared` argument.
    pub ident: Ident,
    /// `accelerations_and_forces_deferred` (q̈ untested) rather than
    /// `accelerations_and_forces_prepared`.
    pub deferred: bool,
}

/// The binding of prepared value `k`.
pub(super) fn prepared_value(k: usize) -> Ident {
    let mut id = format_ident!("prepared{}", k);
    id.set_span(Span::mixed_site());
    id
}

impl Derived {
    /// `prepared_values` and `accelerations_and_forces_prepared` as
    /// inherent methods, and their `System` forwarders; `None` when there
    /// is nothing to prepare. `program` is `accelerations_and_forces`'s (M,
    /// f, then Q), `method` its row of the table.
    pub(super) fn prepared_methods(
        &self,
        method: &Method,
        program: &Program,
        plan: &SpdSolve,
        always_inline: bool,
        sigs: &Signatures,
    ) -> Option<(TokenStream, TokenStream)> {
        let m = &self.model;
        let n = m.coords.len();
        let np = m.params.len() as u32;
        let inline = Renderer::inline_decisions(program);
        let hoisted = program.hoist_parameters(np, &inline, PREPARED_CAPACITY);
        let ntri = program.outputs.len() - 2 * n;
        let layout = self.mass_layout();
        // An output that `prepared_values` can compute: a number, a
        // parameter, a hoisted value.
        let known = |o: usize| {
            matches!(
                hoisted.main.outputs[o],
                Operand::Num(_) | Operand::Sym(Sym::Param(_))
            )
        };
        let mut pre_steps = plan
            .parameter_steps(&|i, j| layout.lower_index(i, j).is_none_or(known), &|i| {
                known(ntri + i)
            });
        let mut slots = plan.parameter_slots(&pre_steps);
        if hoisted.len() + slots.len() > PREPARED_CAPACITY {
            pre_steps = vec![false; plan.steps.len()];
            slots.clear();
        }
        // Worth a second right-hand side: a small one (the emit budget
        // counts the plain one; this bounds its twin) that saves a share of
        // its work. (The UR5 would prepare one product of its ~1,000
        // operations.)
        let total = program.op_count() + plan.op_count();
        let saved = hoisted.pre.op_count() + plan.op_count_of(&|i| pre_steps[i]);
        if total > PREPARED_MAX_OPS || saved * PREPARED_MIN_SHARE < total || saved == 0 {
            return None;
        }
        // M and f's entries that only the prepared steps read: not read
        // again (nor bound) in the prepared right-hand side.
        let mut read = vec![false; ntri + n];
        for (step, &pre) in plan.steps.iter().zip(&pre_steps) {
            if !pre && let crate::solve::Step::Reduce { base, .. } = step {
                match *base {
                    crate::solve::Value::Mass(i, j) => {
                        if let Some(k) = layout.lower_index(i, j) {
                            read[k] = true;
                        }
                    }
                    crate::solve::Value::Forcing(i) => read[ntri + i] = true,
                    _ => {}
                }
            }
        }
        let dropped: Vec<usize> = (0..ntri + n).filter(|&k| !read[k] && known(k)).collect();
        let main = hoisted.main_without(&dropped);
        let ident = Ident::new("prepared", Span::mixed_site());
        let prep = |deferred: bool| Prep {
            hoisted: &hoisted,
            inline: &inline,
            pre_steps: &pre_steps,
            slots: &slots,
            ident: ident.clone(),
            deferred,
        };
        let deferred_doc = "`accelerations_and_forces_prepared` without its test of q̈: the same values to\n\
                   the bit where that call succeeds; where it fails, a q̈ with a value that is not\n\
                   finite (NaN in q̈ when a pivot of M is not positive and finite) instead of the\n\
                   error. For a caller that tests what it computes from q̈ anyway (an integrator's\n\
                   error norm) and asks `accelerations_and_forces_prepared` which failure it was\n\
                   when that test fails.";
        let prepared_doc = "`accelerations_and_forces` reading `prepared`, from `prepared_values` (with the\n\
                   parameters `self` has now): the same values to the bit and the same errors,\n\
                   without recomputing what depends on the parameters alone.";
        // Both rendered in full: the prepared call as the deferred one and a
        // test of its q̈ was 413 instructions per brick-rod call against 393
        // (and about 25 % slower), its result through memory.
        let solve = || {
            Some(Solve {
                plan,
                always_inline,
            })
        };
        let deferred = self.function(
            method,
            deferred_doc,
            &main,
            solve(),
            sigs,
            Some(&prep(true)),
        );
        let tested = self.function(
            method,
            prepared_doc,
            &main,
            solve(),
            sigs,
            Some(&prep(false)),
        );
        let rhs = quote!(#deferred #tested);
        let values = self.prepared_values_fn(&hoisted, plan, &pre_steps, &slots, &layout, ntri);
        let Signatures { krate, .. } = sigs;
        let trait_params = sigs.params(method.args, Side::Trait, true, Ident::clone);
        let call = sigs.call(Some(quote!(self, prepared)), method.args);
        let ret = sigs.returns(method.returns);
        let inline_attr = if always_inline {
            quote!(#[inline(always)])
        } else {
            quote!(#[inline])
        };
        let forward = quote! {
            const DEFERS_TEST: bool = true;
            #[inline]
            fn prepared_values(&self) -> #krate::__private::Prepared {
                Self::prepared_values(self)
            }
            #inline_attr
            fn accelerations_and_forces_prepared(
                &self,
                prepared: &#krate::__private::Prepared,
                #trait_params
            ) -> #ret {
                Self::accelerations_and_forces_prepared(#call)
            }
            #inline_attr
            fn accelerations_and_forces_deferred(
                &self,
                prepared: &#krate::__private::Prepared,
                #trait_params
            ) -> #ret {
                ::core::result::Result::Ok(Self::accelerations_and_forces_deferred(#call))
            }
        };
        Some((quote!(#values #rhs), forward))
    }

    /// `prepared_values`: the hoisted program, the solve's prepared steps
    /// and their pivot tests, the values in an array.
    fn prepared_values_fn(
        &self,
        hoisted: &Hoisted,
        plan: &SpdSolve,
        pre_steps: &[bool],
        slots: &[usize],
        layout: &super::mass::MassLayout,
        ntri: usize,
    ) -> TokenStream {
        let m = &self.model;
        let bind = |s: Sym| -> TokenStream {
            match s {
                Sym::Param(i) => {
                    let p = &m.params[i as usize];
                    let (local, field) = (&p.local, p.field());
                    quote!(let #local: f64 = #field;)
                }
                _ => unreachable!("the prepared values read parameters alone"),
            }
        };
        let symbol = |s: Sym| -> TokenStream {
            match s {
                Sym::Param(i) => {
                    let p = &m.params[i as usize].local;
                    quote!(#p)
                }
                _ => unreachable!("the prepared values read parameters alone"),
            }
        };
        let renderer = Renderer {
            symbol: &symbol,
            prefix: "tmp",
        };
        let (stmts, outs) = renderer.render_with_bindings(&hoisted.pre, Some(&bind));
        let names: Vec<Ident> = (0..outs.len()).map(prepared_value).collect();
        // An entry of M or f the prepared steps read, as `prepared_values`
        // has it.
        let entry = |o: usize| -> TokenStream {
            match hoisted.main.outputs[o] {
                Operand::Num(x) => number(x),
                Operand::Sym(s @ Sym::Param(i)) => match hoisted.value(s) {
                    Some(k) => {
                        let id = &names[k];
                        quote!(#id)
                    }
                    None => m.params[i as usize].field(),
                },
                _ => unreachable!("a prepared step reads prepared entries"),
            }
        };
        // A constant pivot that fails its test (a massless rod): the plan's
        // values are NaN, so the prepared call's test of q̈ fails and it
        // reports the plain call's error (see `prepared_values`' doc).
        let tested = plan.steps.iter().zip(pre_steps).any(|(step, &pre)| {
            pre && matches!(
                step,
                crate::solve::Step::Pivot { .. } | crate::solve::Step::Check { .. }
            )
        });
        let ok = Ident::new("pivots_ok", Span::mixed_site());
        let fail = quote!(#ok = false;);
        let (solve, _) = plan.render_steps(
            &|i, j| layout.lower_index(i, j).map_or_else(|| quote!(0.0), entry),
            &|i| entry(ntri + i),
            &fail,
            "ldl",
            &|i| pre_steps[i],
            &|_| None,
            crate::solve::Test::Pivots,
        );
        let slot_names = slots.iter().map(|&k| {
            let mut id = format_ident!("ldl{}", k);
            id.set_span(Span::mixed_site());
            if tested {
                quote!(if #ok { #id } else { ::core::f64::NAN })
            } else {
                quote!(#id)
            }
        });
        let ok_binding = tested.then(|| quote!(let mut #ok: bool = true;));
        let mut values: Vec<TokenStream> = names.iter().map(|id| quote!(#id)).collect();
        values.extend(slot_names);
        values.resize(PREPARED_CAPACITY, quote!(0.0));
        let krate = &m.krate;
        let doc = doc_attrs(
            "The values of the parameters alone that `accelerations_and_forces_prepared` reads\n\
             (products of parameters, entries and pivots of M that do not depend on q), computed\n\
             once; NaN in the solve's place when one of those pivots is not finite and positive,\n\
             so the prepared call reports the plain call's error.",
            true,
        );
        quote! {
            #doc
            #[inline]
            #[allow(clippy::all)]
            pub fn prepared_values(&self) -> #krate::__private::Prepared {
                #stmts
                #(let #names: f64 = #outs;)*
                #ok_binding
                #solve
                #krate::__private::Prepared([#(#values),*])
            }
        }
    }
}
