use lagrangian::lagrangian;

#[lagrangian(
    coordinates(x),
    let m = 2.0 * mass,
    kinetic = 0.5 * m * dt(x).powi(2),
)]
pub struct Cart {
    pub m: f64,
    pub mass: f64,
}

fn main() {}
