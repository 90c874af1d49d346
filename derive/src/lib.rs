//! The `#[lagrangian]` attribute. All the work happens in `lagrangian-engine`,
//! a plain library that can be tested without going through rustc; this crate
//! only hands it the tokens.

use proc_macro::TokenStream;

/// Derives the equations of motion of a rigid system from its energies.
///
/// See the `lagrangian` crate for the declaration language.
#[proc_macro_attribute]
pub fn lagrangian(attr: TokenStream, item: TokenStream) -> TokenStream {
    lagrangian_engine::expand(attr.into(), item.into()).into()
}
