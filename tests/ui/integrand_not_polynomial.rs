use lagrangian::lagrangian;

// `sin(s)` has no exact integral by polynomial rules: the error asks for
// the number of Gauss–Legendre points, at the integrand.
#[lagrangian(
    coordinates(x),
    kinetic = 0.5 * mu * integral(0.0..l, |s| (s / l).sin()) * dt(x).powi(2),
)]
pub struct Rod {
    pub mu: f64,
    pub l: f64,
}

fn main() {}
