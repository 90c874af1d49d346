use lagrangian::lagrangian;

#[lagrangian(
    coordinates(m),
    kinetic = 0.5 * m * dt(m).powi(2),
)]
pub struct Cart {
    pub m: f64,
}

fn main() {}
