use lagrangian::lagrangian;

#[lagrangian(
    coordinates(x),
    kinetic = 0.5 * dt(x).powi(2),
)]
pub struct Cart(pub f64);

fn main() {}
