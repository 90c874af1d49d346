//! From the attribute and the struct to generated code, stage by stage:
//!
//! - [`crate::parse`] reads the attribute;
//! - `model`: `Model::new` checks the struct and every name;
//! - `derive`: [`Derived::new`] lowers each declaration into the DAG
//!   (errors collected, each at its token), derives the equations
//!   ([`crate::lagrange`]) and checks that every input appears in a force;
//! - `text`: the equations as text and LaTeX;
//! - `mass`: how M is written out, every entry or, for a sparse M, only its
//!   nonzero ones on a zeroed matrix; `jacobian` the same for the symbolic
//!   Jacobians;
//! - `methods`: the one table of the generated methods, from which
//!   `signature` and `codegen` produce the inherent functions and the
//!   `System` impl, and `fallback` the stubs;
//! - `messages`: the errors found after lowering.
//!
//! On an error the struct is kept and, where the shape of the system is
//! known, stub impls are emitted too, so the user sees the error that
//! matters and not a pile of "no method" errors after it.

mod budget;
mod codegen;
mod constrained;
mod derive;
mod fallback;
mod jacobian;
mod mass;
mod merge;
mod messages;
mod methods;
mod model;
mod outputs;
mod prepared;
mod signature;
mod text;

use proc_macro2::TokenStream;
use quote::quote;

pub use budget::DEFAULT_EMIT_BUDGET;
pub use derive::{
    Derived, ForcingRoute, MAX_WRITTEN_SOLVE_OPS, WRITTEN_SOLVE_OPS_PER_ENTRY, written_solve_bound,
};
pub use model::{Elem, MAX_INDEXED, Model};
pub use outputs::{Output, OutputShape, Rates};

/// Expands `#[lagrangian(attr)] item`: the entry point of the proc-macro.
/// Never panics on any input; errors become `compile_error!`s.
pub fn expand(attr: TokenStream, item: TokenStream) -> TokenStream {
    match expand_checked(attr, item.clone()) {
        Ok(tokens) => tokens,
        Err(Failure { error, stub }) => {
            let error = error.to_compile_error();
            let stub = stub.unwrap_or_default();
            quote!(#item #error #stub)
        }
    }
}

/// An expansion error, with stubs for the items a user may already call.
pub struct Failure {
    /// The error(s), each at its token.
    pub error: syn::Error,
    /// Stub impls, when the system's shape is known.
    pub stub: Option<TokenStream>,
}

impl From<syn::Error> for Failure {
    fn from(error: syn::Error) -> Self {
        Failure { error, stub: None }
    }
}

/// Expands, returning the error instead of turning it into tokens.
pub fn expand_checked(attr: TokenStream, item: TokenStream) -> Result<TokenStream, Failure> {
    let derived = Derived::new(attr, item.clone())?;
    let generated = derived.generate();
    Ok(quote!(#item #generated))
}
