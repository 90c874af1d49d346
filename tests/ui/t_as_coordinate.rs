use lagrangian::lagrangian;

#[lagrangian(
    coordinates(t),
    kinetic = 0.5 * m * dt(t).powi(2),
)]
pub struct Clock {
    pub m: f64,
}

fn main() {}
