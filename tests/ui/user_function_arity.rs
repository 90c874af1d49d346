use lagrangian::lagrangian;

#[lagrangian(
    const N = 2,
    coordinates(a[N]),
    let phi = |k, s| (s / l).powi(k + 2),
    kinetic = 0.5 * mu * integral(0.0..l, |s| sum(0..N, |k| dt(a[k]) * phi(s)).powi(2)),
)]
pub struct Beam {
    pub mu: f64,
    pub l: f64,
}

fn main() {}
