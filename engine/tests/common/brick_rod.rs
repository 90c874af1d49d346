//! The brick-rod declaration of `src/models/brick_rod/generated.rs` (without
//! `crate = crate`), shared by `tests/brick_rod_expansion.rs` and
//! `examples/npendulum_expand.rs`.

use proc_macro2::TokenStream;
use quote::quote;

/// The attribute's and the struct's tokens; `jacobians` adds the key that
/// asks for symbolic Jacobians, as the library's declaration does.
pub fn brick_rod(jacobians: bool) -> (TokenStream, TokenStream) {
    let jacobians = jacobians.then(|| quote!(jacobians,));
    let attr = quote! {
        coordinates(x, theta1, theta2),
        inputs(f1, f2),
        let rod1 = [x + l / 2.0 * theta1.sin(), -l / 2.0 * theta1.cos(), w / 4.0 * l],
        let rod2 = [x + l / 2.0 * theta2.sin(), -l / 2.0 * theta2.cos(), -w / 4.0 * l],
        let j = mr * (3.0 * r * r + l * l) / 12.0,
        kinetic = 0.5 * mb * dt(x).powi(2)
            + 0.5 * mr * (dt(rod1).norm_squared() + dt(rod2).norm_squared())
            + 0.5 * j * (dt(theta1).powi(2) + dt(theta2).powi(2)),
        potential = -mr * g * l / 2.0 * (theta1.cos() + theta2.cos()),
        power = f1 * [theta1.cos(), theta1.sin(), 0.0].dot(dt(rod1))
            + f2 * [theta2.cos(), theta2.sin(), 0.0].dot(dt(rod2)),
        #jacobians
    };
    let item = quote! {
        pub struct BrickRods { pub mb: f64, pub w: f64, pub l: f64, pub r: f64, pub mr: f64, pub g: f64 }
    };
    (attr, item)
}
