use lagrangian::lagrangian;

#[lagrangian(
    coordinates(theta),
    let r = [[cos(theta), -sin(theta), 0.0], [sin(theta), cos(theta), 0.0], [0.0, 0.0, 2.0]],
    kinetic = 0.5 * i * body_angular_velocity(r).norm_squared(),
)]
pub struct Spinner {
    pub i: f64,
}

fn main() {}
