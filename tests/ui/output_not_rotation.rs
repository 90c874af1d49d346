use lagrangian::lagrangian;

#[lagrangian(
    coordinates(x),
    kinetic = 0.5 * m * dt(x).powi(2),
    outputs(body = frame([[1.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 1.0]], [x, 0.0, 0.0])),
)]
pub struct Slider {
    pub m: f64,
}

fn main() {}
