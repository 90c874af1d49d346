use lagrangian::lagrangian;

#[lagrangian(
    coordinates(x, y),
    kinetic = 0.5 * m * (dt(x).powi(2) + dt(y).powi(2)),
    velocity_constraints = [dt(x) * dt(y) - 1.0],
)]
pub struct Skate {
    pub m: f64,
}

fn main() {}
