use lagrangian::lagrangian;

#[lagrangian(
    coordinates(x, y),
    kinetic = 0.5 * m * (dt(x).powi(2) + dt(y).powi(2)),
    constraints = [x - 1.0, y - 2.0],
    velocity_constraints = [dt(x) + dt(y)],
)]
pub struct Stuck {
    pub m: f64,
}

fn main() {}
