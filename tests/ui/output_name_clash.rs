use lagrangian::lagrangian;

#[lagrangian(
    coordinates(x),
    let tip = [x, 0.0, 0.0],
    kinetic = 0.5 * m * dt(x).powi(2),
    outputs(tip, momenta = tip),
)]
pub struct Slider {
    pub m: f64,
}

fn main() {}
