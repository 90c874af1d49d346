use lagrangian::lagrangian;

#[lagrangian(
    coordinates(r#type),
    kinetic = 0.5 * m * dt(r#type).powi(2),
)]
pub struct Point {
    pub m: f64,
}

fn main() {}
