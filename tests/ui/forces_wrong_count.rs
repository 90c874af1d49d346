use lagrangian::lagrangian;

#[lagrangian(
    coordinates(x, y),
    inputs(f),
    kinetic = 0.5 * m * (dt(x).powi(2) + dt(y).powi(2)),
    forces = [f, 0.0, 0.0],
)]
pub struct Point {
    pub m: f64,
}

fn main() {}
