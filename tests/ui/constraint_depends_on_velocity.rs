use lagrangian::lagrangian;

#[lagrangian(
    coordinates(x, y),
    kinetic = 0.5 * m * (dt(x).powi(2) + dt(y).powi(2)),
    constraints = [x * x + y * y - 1.0, dt(x) - y],
)]
pub struct Bead {
    pub m: f64,
}

fn main() {}
