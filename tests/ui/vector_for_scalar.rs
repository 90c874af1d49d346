use lagrangian::lagrangian;

#[lagrangian(
    coordinates(x, y),
    let p = [x, y],
    kinetic = 0.5 * m * dt(p),
)]
pub struct Point {
    pub m: f64,
}

fn main() {}
