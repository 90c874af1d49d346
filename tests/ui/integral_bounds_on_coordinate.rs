use lagrangian::lagrangian;

// The length of a rod cannot be a coordinate: an integral's bounds are fixed.
#[lagrangian(
    coordinates(x),
    kinetic = 0.5 * mu * integral(0.0..x, |s| s) * dt(x).powi(2),
)]
pub struct Rod {
    pub mu: f64,
}

fn main() {}
