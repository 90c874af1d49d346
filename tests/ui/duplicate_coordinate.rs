use lagrangian::lagrangian;

#[lagrangian(
    coordinates(x, y, x),
    kinetic = 0.5 * m * (dt(x).powi(2) + dt(y).powi(2)),
)]
pub struct Point {
    pub m: f64,
}

fn main() {}
