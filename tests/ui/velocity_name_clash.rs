use lagrangian::lagrangian;

#[lagrangian(
    coordinates(x, x_dot),
    kinetic = 0.5 * m * (dt(x).powi(2) + dt(x_dot).powi(2)),
)]
pub struct Point {
    pub m: f64,
}

fn main() {}
