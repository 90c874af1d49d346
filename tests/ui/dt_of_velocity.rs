use lagrangian::lagrangian;

#[lagrangian(
    coordinates(x),
    kinetic = 0.5 * m * dt(dt(x)).powi(2),
)]
pub struct Jerk {
    pub m: f64,
}

fn main() {}
