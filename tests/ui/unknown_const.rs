use lagrangian::lagrangian;

#[lagrangian(
    const N = 3,
    coordinates(theta[M]),
    kinetic = sum(0..N, |i| 0.5 * dt(theta[i]).powi(2)),
)]
pub struct Chain {}

fn main() {}
