use lagrangian::lagrangian;

#[lagrangian(
    coordinates(x),
    let fact = |v| v * fact(v - 1.0),
    kinetic = 0.5 * m * fact(dt(x)),
)]
pub struct S {
    pub m: f64,
}

fn main() {}
