use lagrangian::lagrangian;

// `brake` appears in no force, so it would do nothing: an error at its name.
#[lagrangian(
    coordinates(x),
    inputs(push, brake),
    kinetic = 0.5 * m * dt(x).powi(2),
    power = push * dt(x),
)]
pub struct Cart {
    pub m: f64,
}

// With `allow(unused_inputs)` the same declaration compiles.
#[lagrangian(
    coordinates(x),
    inputs(push, brake),
    allow(unused_inputs),
    kinetic = 0.5 * m * dt(x).powi(2),
    power = push * dt(x),
)]
pub struct AllowedCart {
    pub m: f64,
}

fn main() {
    // The stubs keep calls to the first struct free of follow-on errors.
    let _ = Cart::INPUTS;
    let _ = AllowedCart::INPUTS;
}
