use lagrangian::lagrangian;

#[lagrangian(
    coordinates(x),
    kinetic = 0.5 * m * dt(x).powi(2),
    scalar = i32,
)]
pub struct Cart {
    pub m: f64,
}

fn main() {}
