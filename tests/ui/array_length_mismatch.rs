use lagrangian::lagrangian;

const N: usize = 4;

#[lagrangian(
    const N = 3,
    coordinates(theta[N]),
    kinetic = sum(0..N, |i| 0.5 * m[i] * dt(theta[i]).powi(2)),
)]
pub struct Chain {
    pub m: [f64; N],
}

fn main() {}
