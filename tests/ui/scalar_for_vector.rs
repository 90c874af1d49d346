use lagrangian::lagrangian;

#[lagrangian(
    coordinates(x),
    kinetic = 0.5 * m * dt(x).norm_squared(),
)]
pub struct Point {
    pub m: f64,
}

fn main() {}
