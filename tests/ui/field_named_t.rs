use lagrangian::lagrangian;

#[lagrangian(
    coordinates(x),
    kinetic = 0.5 * m * dt(x).powi(2),
    potential = t * x,
)]
pub struct Point {
    pub m: f64,
    pub t: f64,
}

fn main() {}
