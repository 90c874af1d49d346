use lagrangian::lagrangian;

#[lagrangian(
    coordinates(x),
    kinetic = 0.5 * m * dt(x).powi(2),
    potential = c * x * dt(x),
)]
pub struct Cart {
    pub m: f64,
    pub c: f64,
}

fn main() {}
