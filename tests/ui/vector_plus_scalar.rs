use lagrangian::lagrangian;

#[lagrangian(
    coordinates(x, y),
    let p = [x, y],
    kinetic = 0.5 * m * dt(p).norm_squared(),
    potential = k * (p + x).norm_squared(),
)]
pub struct Point {
    pub m: f64,
    pub k: f64,
}

fn main() {}
