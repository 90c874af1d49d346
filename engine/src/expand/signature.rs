//! The signatures of the generated methods, from the table: argument lists,
//! return types, and the `impl System<N, K>` forwarding to the inherent
//! methods, shared by real and stub expansions.

use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::{format_ident, quote};

use super::methods::{Args, Forward, METHODS, Method, Returns};

/// An unsuffixed integer literal, so the generated code reads `3`, not `3usize`.
pub(super) fn lit(x: usize) -> Literal {
    Literal::usize_unsuffixed(x)
}

/// The rustdoc of a method as attributes: one `#[doc]` of the whole text
/// (`whole`), or one per line as `///` writes them.
pub(super) fn doc_attrs(text: &str, whole: bool) -> TokenStream {
    if whole {
        return quote!(#[doc = #text]);
    }
    text.lines()
        .map(|line| {
            // What `/// line` becomes: a raw string with a leading space.
            let raw = format!("r\" {line}\"")
                .parse::<Literal>()
                .unwrap_or_else(|_| Literal::string(&format!(" {line}")));
            quote!(#[doc = #raw])
        })
        .collect()
}

/// The argument names (mixed-site, so no user name can capture them), the
/// sizes, and the paths generated code names.
pub(super) struct Signatures {
    pub t: Ident,
    pub q: Ident,
    pub v: Ident,
    pub u: Ident,
    /// `krate::__private::nalgebra`.
    pub na: TokenStream,
    /// The facade crate.
    pub krate: TokenStream,
    /// N.
    pub nl: Literal,
    /// K.
    pub kl: Literal,
}

impl Signatures {
    pub(super) fn new(krate: &TokenStream, n: usize, k: usize) -> Self {
        let id = |s: &str| Ident::new(s, Span::mixed_site());
        Signatures {
            t: id("t"),
            q: id("q"),
            v: id("v"),
            u: id("u"),
            na: quote!(#krate::__private::nalgebra),
            krate: krate.clone(),
            nl: lit(n),
            kl: lit(k),
        }
    }

    /// The arguments `args` names, in order.
    pub(super) fn names(&self, args: Args) -> Vec<&Ident> {
        let Signatures { t, q, v, u, .. } = self;
        match args {
            Args::Positions => vec![t, q],
            Args::Velocities => vec![t, q, v],
            Args::Inputs => vec![t, q, v, u],
        }
    }

    /// The typed parameters of `args`, each named by `name` (given the
    /// plain name); a trailing comma after four, as rustfmt writes them.
    pub(super) fn params(
        &self,
        args: Args,
        trailing_comma: bool,
        name: impl Fn(&Ident) -> Ident,
    ) -> TokenStream {
        let Signatures { na, nl, kl, .. } = self;
        let params = self.names(args).into_iter().enumerate().map(|(i, id)| {
            let id = name(id);
            match i {
                0 => quote!(#id: f64),
                3 => quote!(#id: &#na::SVector<f64, #kl>),
                _ => quote!(#id: &#na::SVector<f64, #nl>),
            }
        });
        let comma = (trailing_comma && args == Args::Inputs).then(|| quote!(,));
        quote!(#(#params),* #comma)
    }

    /// The arguments of `args` as a call passes them, after `first`.
    pub(super) fn call(&self, first: Option<TokenStream>, args: Args) -> TokenStream {
        let names = self.names(args);
        match first {
            Some(first) => quote!(#first, #(#names),*),
            None => quote!(#(#names),*),
        }
    }

    /// The return type of a method.
    pub(super) fn returns(&self, r: Returns) -> TokenStream {
        let Signatures {
            na, krate, nl, kl, ..
        } = self;
        let vector = quote!(#na::SVector<f64, #nl>);
        let matrix = quote!(#na::SMatrix<f64, #nl, #nl>);
        match r {
            Returns::Scalar => quote!(f64),
            Returns::Vector => vector,
            Returns::Matrix => matrix,
            Returns::MatrixVector => quote!((#matrix, #vector)),
            Returns::Accelerations => {
                quote!(::core::result::Result<#vector, #krate::__private::MassMatrixError>)
            }
            Returns::ForcingJacobians => {
                quote!((#matrix, #matrix, #na::SMatrix<f64, #nl, #kl>))
            }
            Returns::MatrixArray => quote!([#matrix; #nl]),
            Returns::Jacobians => quote!(#krate::__private::Jacobians<#nl, #kl>),
        }
    }

    /// `impl System<N, K> for Name`: the methods of the table the impl
    /// forwards (those forwarded only when derived if `derived`), each with
    /// the body `body(method, self and the arguments)`.
    pub(super) fn trait_impl(
        &self,
        name: &Ident,
        derived: bool,
        body: impl Fn(&Method, TokenStream) -> TokenStream,
    ) -> TokenStream {
        let Signatures { krate, nl, kl, .. } = self;
        let methods = METHODS.iter().filter(|m| match m.forward {
            Forward::Always => true,
            Forward::WhenDerived => derived,
            Forward::Never => false,
        });
        let methods = methods.map(|m| {
            let fname = format_ident!("{}", m.name);
            let params = self.params(m.args, true, Ident::clone);
            let ret = self.returns(m.returns);
            let body = body(m, self.call(Some(quote!(self)), m.args));
            quote! {
                #[inline]
                fn #fname(&self, #params) -> #ret {
                    #body
                }
            }
        });
        quote! {
            #[automatically_derived]
            impl #krate::__private::System<#nl, #kl> for #name {
                const COORDINATES: [&'static str; #nl] = #name::COORDINATES;
                const INPUTS: [&'static str; #kl] = #name::INPUTS;
                #(#methods)*
            }
        }
    }
}
