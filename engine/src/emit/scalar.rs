//! The generated code in another scalar: `scalar = f32` is the f64 code
//! with its type named `f32`.
//!
//! Every value the renderers emit is typed by the ident `f64` (`let x: f64`,
//! `SVector<f64, N>`, `::core::f64::NAN`) or by the suffix of a literal
//! (`0.0f64`); the literals of the derived constants are unsuffixed and take
//! the type of what they meet. So retyping the emitted tokens is the same
//! program in the other precision, operation for operation, and no renderer
//! needs a scalar of its own. The `System`-facing items (the trait impl,
//! prepared values, the runtime's Jacobians) are f64 by contract and are not
//! emitted for an f32 system.

use proc_macro2::{Group, Ident, Literal, TokenStream, TokenTree};

use crate::parse::Scalar;

/// `tokens` with every `f64` type and literal suffix made `scalar`'s
/// (unchanged for f64). Spans are kept.
pub fn retype(tokens: TokenStream, scalar: Scalar) -> TokenStream {
    if scalar == Scalar::F64 {
        return tokens;
    }
    let name = scalar.name();
    tokens
        .into_iter()
        .map(|tt| match tt {
            TokenTree::Ident(id) if id == "f64" => TokenTree::Ident(Ident::new(name, id.span())),
            TokenTree::Literal(lit) => {
                let text = lit.to_string();
                match text.strip_suffix("f64") {
                    Some(digits) if !text.starts_with('"') && !text.starts_with('r') => {
                        let mut new: Literal = format!("{digits}{name}")
                            .parse()
                            .expect("a float literal with another suffix");
                        new.set_span(lit.span());
                        TokenTree::Literal(new)
                    }
                    _ => TokenTree::Literal(lit),
                }
            }
            TokenTree::Group(g) => {
                let mut new = Group::new(g.delimiter(), retype(g.stream(), scalar));
                new.set_span(g.span());
                TokenTree::Group(new)
            }
            other => other,
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use quote::quote;

    #[test]
    fn retypes_types_paths_and_suffixes_but_not_text() {
        let t = quote! {
            let a: f64 = 0.5 * x;
            let b = [0.0f64; 3];
            let c = ::core::f64::NAN;
            let d: SVector<f64, 2> = v;
            /// Returns f64 values.
            fn f() -> &'static str { "f64" }
        };
        let out = retype(t, Scalar::F32).to_string();
        // Only the doc text and the string literal still say f64.
        assert_eq!(out.matches("f64").count(), 2, "{out}");
        assert!(out.contains("let a : f32 = 0.5 * x"), "{out}");
        assert!(out.contains("[0.0f32 ; 3]"), "{out}");
        assert!(out.contains(":: core :: f32 :: NAN"), "{out}");
        assert!(out.contains("SVector < f32 , 2 >"), "{out}");
        // Doc text and string literals are not code.
        assert!(out.contains("Returns f64 values."), "{out}");
        assert!(out.contains("\"f64\""), "{out}");
        let same = quote!(let a: f64 = 1.0f64;);
        assert_eq!(
            retype(same.clone(), Scalar::F64).to_string(),
            same.to_string()
        );
    }
}
