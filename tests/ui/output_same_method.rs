use lagrangian::lagrangian;

#[lagrangian(
    coordinates(x),
    kinetic = 0.5 * m * dt(x).powi(2),
    outputs(a = x, a_jacobian = 2.0 * x),
)]
pub struct Slider {
    pub m: f64,
}

fn main() {}
