//! Stub items for a declaration with errors, as thiserror's `fallback.rs`:
//! the names, the constants and every method of the table the `System` impl
//! forwards, whose bodies are never reached (the crate does not compile), so
//! code that calls them adds no error to the one that matters.

use proc_macro2::{Ident, TokenStream};
use quote::{format_ident, quote};

use super::methods::{Forward, METHODS};
use super::model::Model;
use super::signature::{Side, Signatures, lit};

/// The stub items of a model whose declaration has errors; with
/// `constraints` (the holonomic and velocity counts as written), the
/// constraint constants, methods and `impl Constrained` too.
pub(super) fn stub(m: &Model, constraints: Option<(usize, usize)>) -> TokenStream {
    let name = &m.name;
    let krate = &m.krate;
    let n = m.coords.len();
    let k = m.inputs.len();
    let (nl, kl) = (lit(n), lit(k));
    let coords = Model::strings(&m.coords);
    let inputs = Model::strings(&m.inputs);
    let sigs = Signatures::new(krate, n, k);
    let trait_impl = sigs.trait_impl(
        name,
        true,
        |method| {
            let args = sigs.names(method.args, Side::Trait);
            quote!({
                let _ = (self, #(#args),*);
                ::core::unreachable!("the #[lagrangian] declaration has errors")
            })
        },
        |_| false,
        TokenStream::new(),
    );
    // The inherent methods too, so calls without the trait in scope resolve.
    let inherent = METHODS
        .iter()
        .filter(|method| method.forward != Forward::Never)
        .map(|method| {
            let fname = format_ident!("{}", method.name);
            let params = sigs.params(method.args, Side::Inherent, false, Ident::clone);
            let ret = sigs.returns(method.returns);
            let args = sigs.trait_call(method.args);
            quote! {
                #[allow(missing_docs)]
                pub fn #fname(&self, #params) -> #ret {
                    <Self as #krate::__private::System<#nl, #kl>>::#fname(#args)
                }
            }
        });
    let constrained = constraints.map(|(h, v)| {
        let sigs = Signatures::new(krate, n, k).with_constraints(h + v);
        let cl = &sigs.cl;
        let hl = lit(h);
        let methods: Vec<_> = METHODS.iter().filter(|m| m.only_with_constraints).collect();
        let trait_methods = methods.iter().map(|method| {
            let fname = format_ident!("{}", method.name);
            let params = sigs.params(method.args, Side::Trait, true, Ident::clone);
            let ret = sigs.returns(method.returns);
            let args = sigs.names(method.args, Side::Trait);
            quote! {
                fn #fname(&self, #params) -> #ret {
                    let _ = (self, #(#args),*);
                    ::core::unreachable!("the #[lagrangian] declaration has errors")
                }
            }
        });
        let inherent = methods.iter().map(|method| {
            let fname = format_ident!("{}", method.name);
            let params = sigs.params(method.args, Side::Inherent, false, Ident::clone);
            let ret = sigs.returns(method.returns);
            let args = sigs.call(Some(quote!(self)), method.args);
            quote! {
                #[allow(missing_docs)]
                pub fn #fname(&self, #params) -> #ret {
                    <Self as #krate::__private::Constrained<#nl, #kl, #cl>>::#fname(#args)
                }
            }
        });
        quote! {
            impl #name {
                #[allow(missing_docs)]
                pub const CONSTRAINTS: [&'static str; #cl] = [""; #cl];
                #[allow(missing_docs)]
                pub const HOLONOMIC: usize = #hl;
                #(#inherent)*
            }
            impl #krate::__private::Constrained<#nl, #kl, #cl> for #name {
                const CONSTRAINTS: [&'static str; #cl] = [""; #cl];
                const HOLONOMIC: usize = #hl;
                #(#trait_methods)*
            }
        }
    });
    quote! {
        #constrained
        impl #name {
            #[allow(missing_docs)]
            pub const COORDINATES: [&'static str; #nl] = [#(#coords),*];
            #[allow(missing_docs)]
            pub const INPUTS: [&'static str; #kl] = [#(#inputs),*];
            #[allow(missing_docs)]
            pub const MASS_MATRIX_TEXT: [[&'static str; #nl]; #nl] = [[""; #nl]; #nl];
            #[allow(missing_docs)]
            pub const FORCING_TEXT: [&'static str; #nl] = [""; #nl];
            #[allow(missing_docs)]
            pub const EQUATIONS: &'static str = "";
            #[allow(missing_docs)]
            pub const EQUATIONS_LATEX: &'static str = "";
            #[allow(missing_docs)]
            pub const GENERATED_RUST: &'static str = "";
            #(#inherent)*
        }
        #trait_impl
    }
}
