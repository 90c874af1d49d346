use lagrangian::lagrangian;

#[lagrangian(
    coordinates(x),
    kinetic = 0.5 * m * dt(x).powi(2),
    potential = k * x / 0.0,
)]
pub struct Spring {
    pub m: f64,
    pub k: f64,
}

fn main() {}
