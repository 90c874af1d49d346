use lagrangian::lagrangian;

// `r` has an error; its uses below, even as a divisor, report nothing more.
#[lagrangian(
    coordinates(x),
    let r = radius * 2.0,
    kinetic = 0.5 * m * dt(x).powi(2) / r,
    potential = k * x * x / (2.0 * r),
)]
pub struct Spring {
    pub m: f64,
    pub k: f64,
}

fn main() {}
