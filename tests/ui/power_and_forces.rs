use lagrangian::lagrangian;

#[lagrangian(
    coordinates(x),
    inputs(f),
    kinetic = 0.5 * m * dt(x).powi(2),
    power = f * dt(x),
    forces = [f],
)]
pub struct Cart {
    pub m: f64,
}

fn main() {}
