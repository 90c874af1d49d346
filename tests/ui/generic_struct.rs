use lagrangian::lagrangian;

#[lagrangian(
    coordinates(x),
    kinetic = 0.5 * m * dt(x).powi(2),
)]
pub struct Cart<const N: usize> {
    pub m: f64,
}

fn main() {}
