//! The brick-rod declaration, read from the library's own
//! `models/src/brick_rod/generated.rs` (so there is no copy to drift), for
//! `tests/brick_rod_expansion.rs` and `examples/npendulum_expand.rs`.

use proc_macro2::TokenStream;
use quote::ToTokens;

/// The attribute's tokens (with its `jacobians` key, as
/// the library declares it) and the struct's, without the attribute.
pub fn brick_rod() -> (TokenStream, TokenStream) {
    let src = include_str!("../../../models/src/brick_rod/generated.rs");
    let file = syn::parse_file(src).expect("generated.rs parses");
    for item in file.items {
        if let syn::Item::Struct(mut s) = item {
            let Some(at) = s.attrs.iter().position(|a| a.path().is_ident("lagrangian")) else {
                continue;
            };
            let attr = s.attrs.remove(at);
            let syn::Meta::List(list) = attr.meta else {
                panic!("`#[lagrangian(...)]` takes a list");
            };
            return (list.tokens, s.into_token_stream());
        }
    }
    panic!("no `#[lagrangian]` struct in models/src/brick_rod/generated.rs")
}
