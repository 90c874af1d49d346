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
    /// K > 0.
    pub inputs: bool,
    /// C, the number of constraints (0 without any).
    pub cl: Literal,
}

/// Where a method is: in the inherent impl or in `impl System`.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(super) enum Side {
    Inherent,
    Trait,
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
            inputs: k > 0,
            cl: lit(0),
        }
    }

    /// The same, for a system with `c` constraints.
    pub(super) fn with_constraints(mut self, c: usize) -> Self {
        self.cl = lit(c);
        self
    }

    /// The arguments `args` names, in order, as the method takes them on
    /// `side`: a system without inputs has no `u` in its inherent methods,
    /// and its `System` impl names the `u` it takes `_u`.
    pub(super) fn names(&self, args: Args, side: Side) -> Vec<Ident> {
        let Signatures { t, q, v, u, .. } = self;
        let mut names = match args {
            Args::Positions => vec![t.clone(), q.clone()],
            Args::Velocities => vec![t.clone(), q.clone(), v.clone()],
            Args::Inputs => vec![t.clone(), q.clone(), v.clone(), u.clone()],
        };
        if args == Args::Inputs && !self.inputs {
            match side {
                Side::Inherent => {
                    names.pop();
                }
                Side::Trait => names[3] = Ident::new("_u", Span::mixed_site()),
            }
        }
        names
    }

    /// The typed parameters of `args` on `side`, each named by `name` (given
    /// the plain name); a trailing comma after four, as rustfmt writes them.
    pub(super) fn params(
        &self,
        args: Args,
        side: Side,
        trailing_comma: bool,
        name: impl Fn(&Ident) -> Ident,
    ) -> TokenStream {
        let Signatures { na, nl, kl, .. } = self;
        let names = self.names(args, side);
        let four = names.len() == 4;
        let params = names.iter().enumerate().map(|(i, id)| {
            let id = name(id);
            match i {
                0 => quote!(#id: f64),
                3 => quote!(#id: &#na::SVector<f64, #kl>),
                _ => quote!(#id: &#na::SVector<f64, #nl>),
            }
        });
        let comma = (trailing_comma && four).then(|| quote!(,));
        quote!(#(#params),* #comma)
    }

    /// The arguments of an inherent method's call, after `first`, from
    /// inside an inherent method or the `System` impl.
    pub(super) fn call(&self, first: Option<TokenStream>, args: Args) -> TokenStream {
        let names = self.names(args, Side::Inherent);
        match first {
            Some(first) => quote!(#first, #(#names),*),
            None => quote!(#(#names),*),
        }
    }

    /// The arguments of a `System` method's call, after `self`, from inside
    /// an inherent method: a system without inputs passes a zero-length `u`.
    pub(super) fn trait_call(&self, args: Args) -> TokenStream {
        let call = self.call(Some(quote!(self)), args);
        if args == Args::Inputs && !self.inputs {
            let na = &self.na;
            quote!(#call, &#na::SVector::<f64, 0>::zeros())
        } else {
            call
        }
    }

    /// The return type of a method.
    pub(super) fn returns(&self, r: Returns) -> TokenStream {
        let Signatures {
            na,
            krate,
            nl,
            kl,
            cl,
            ..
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
            Returns::AccelerationsAndForces => quote!(
                ::core::result::Result<(#vector, #vector), #krate::__private::MassMatrixError>
            ),
            Returns::ForcingJacobians => {
                quote!((#matrix, #matrix, #na::SMatrix<f64, #nl, #kl>))
            }
            Returns::MatrixArray => quote!([#matrix; #nl]),
            Returns::Jacobians => quote!(#krate::__private::Jacobians<#nl, #kl>),
            Returns::ConstraintVector => quote!(#na::SVector<f64, #cl>),
            Returns::ConstraintMatrix => quote!(#na::SMatrix<f64, #cl, #nl>),
        }
    }

    /// The return type of a method's `_deferred` twin (which leaves its
    /// test of q̈ to the caller): its value without the `Result`.
    pub(super) fn deferred_returns(&self, r: Returns) -> TokenStream {
        let Signatures { na, nl, .. } = self;
        let vector = quote!(#na::SVector<f64, #nl>);
        match r {
            Returns::Accelerations => vector,
            Returns::AccelerationsAndForces => quote!((#vector, #vector)),
            other => self.returns(other),
        }
    }

    /// `impl System<N, K> for Name`: the methods of the table the impl
    /// forwards (those forwarded only when derived if `derived`), each with
    /// the body `body(method)` (`#[inline(always)]` where `always(method)`,
    /// `#[inline]` otherwise), then the `extra` items.
    pub(super) fn trait_impl(
        &self,
        name: &Ident,
        derived: bool,
        body: impl Fn(&Method) -> TokenStream,
        always: impl Fn(&Method) -> bool,
        extra: TokenStream,
    ) -> TokenStream {
        let Signatures { krate, nl, kl, .. } = self;
        let methods = METHODS.iter().filter(|m| match m.forward {
            Forward::Always => true,
            Forward::WhenDerived => derived,
            Forward::Never => false,
        });
        let methods = methods.map(|m| {
            let fname = format_ident!("{}", m.name);
            let params = self.params(m.args, Side::Trait, true, Ident::clone);
            let ret = self.returns(m.returns);
            let body = body(m);
            let inline = if always(m) {
                quote!(#[inline(always)])
            } else {
                quote!(#[inline])
            };
            quote! {
                #inline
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
                #extra
            }
        }
    }
}
