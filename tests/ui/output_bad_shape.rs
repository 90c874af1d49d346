use lagrangian::lagrangian;

#[lagrangian(
    coordinates(x),
    kinetic = 0.5 * m * dt(x).powi(2),
    outputs(square = |s| s * s),
)]
pub struct Slider {
    pub m: f64,
}

fn main() {}
