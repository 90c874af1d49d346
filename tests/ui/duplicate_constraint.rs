use lagrangian::lagrangian;

#[lagrangian(
    coordinates(x, y, z),
    kinetic = 0.5 * m * (dt(x).powi(2) + dt(y).powi(2) + dt(z).powi(2)),
    constraints = [x + y - 1.0, x + y - 2.0 * 1.0],
)]
pub struct Twice {
    pub m: f64,
}

fn main() {}
