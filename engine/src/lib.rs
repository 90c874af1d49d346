//! Symbolic engine behind `#[lagrangian]`.
use proc_macro2::TokenStream;

/// Expands `#[lagrangian(attr)] item`.
pub fn expand(_attr: TokenStream, item: TokenStream) -> TokenStream {
    item
}
