use lagrangian::lagrangian;
use lagrangian::nalgebra::Vector1;

// An output of q̇ has a value only: no `speed_jacobian` is generated.
#[lagrangian(
    coordinates(x),
    kinetic = 0.5 * m * dt(x).powi(2),
    outputs(speed = dt(x) * dt(x)),
)]
pub struct Slider {
    pub m: f64,
}

fn main() {
    let s = Slider { m: 1.0 };
    let q = Vector1::new(0.5);
    let _ = s.speed(0.0, &q, &q);
    let _ = s.speed_jacobian(0.0, &q);
}
