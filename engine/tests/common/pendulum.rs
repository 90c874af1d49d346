//! The planar N-link pendulum of point masses in the indexed syntax, as
//! `models/src/n_pendulum.rs` declares it, shared by `tests/indexed.rs`,
//! `tests/solve.rs` and `examples/npendulum_expand.rs`.

use proc_macro2::TokenStream;
use quote::quote;

/// The attribute's and the struct's tokens for N links.
pub fn indexed_pendulum(n: usize) -> (TokenStream, TokenStream) {
    let n = proc_macro2::Literal::usize_unsuffixed(n);
    let attr = quote! {
        const N = #n,
        coordinates(theta[N]),
        let p = scan(0..N, [0.0, 0.0, 0.0], |prev, i| {
            prev + l[i] * [theta[i].sin(), -theta[i].cos(), 0.0]
        }),
        kinetic = sum(0..N, |i| 0.5 * m[i] * dt(p[i]).norm_squared()),
        potential = sum(0..N, |i| m[i] * g * p[i][1]),
    };
    let item = quote!(
        pub struct P {
            pub m: [f64; N],
            pub l: [f64; N],
            pub g: f64,
        }
    );
    (attr, item)
}
