use lagrangian::lagrangian;

#[lagrangian(
    const N = 3,
    coordinates(theta[N]),
    kinetic = sum(0..N, |i| 0.5 * m[i] * l[i - 1] * dt(theta[i]).powi(2)),
)]
pub struct Chain {
    pub m: [f64; 3],
    pub l: [f64; 3],
}

fn main() {}
