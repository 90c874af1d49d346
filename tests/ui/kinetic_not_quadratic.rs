use lagrangian::lagrangian;

#[lagrangian(
    coordinates(x),
    kinetic = 0.5 * m * dt(x).powi(4),
)]
pub struct Quartic {
    pub m: f64,
}

fn main() {}
