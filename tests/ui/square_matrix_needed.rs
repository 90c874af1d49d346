use lagrangian::lagrangian;

#[lagrangian(
    coordinates(x),
    let a = [[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]],
    kinetic = 0.5 * m * a.trace() * dt(x).powi(2),
)]
pub struct Slider {
    pub m: f64,
}

fn main() {}
