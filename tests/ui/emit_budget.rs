use lagrangian::lagrangian;

#[lagrangian(
    coordinates(x, y, z),
    kinetic = 0.5 * m * (dt(x).powi(2) + dt(y).powi(2) + dt(z).powi(2)),
    emit_budget = 20,
)]
pub struct Point {
    pub m: f64,
}

fn main() {}
