use lagrangian::lagrangian;

#[lagrangian(
    coordinates(x),
    inputs(x),
    kinetic = 0.5 * m * dt(x).powi(2),
)]
pub struct Cart {
    pub m: f64,
}

fn main() {}
