use lagrangian::lagrangian;

#[lagrangian(
    coordinates(x),
    let mass = integral(0.0..l, |s| mu * (1.0 + s / l)),
    kinetic = 0.5 * mass * dt(x).powi(2) + s,
)]
pub struct S {
    pub mu: f64,
    pub l: f64,
}

fn main() {}
