use lagrangian::lagrangian;

#[lagrangian(
    coordinates(x),
    kinetic = 0.5 * m * dt(x).powi(2),
)]
pub struct Cart {
    pub m: f32,
}

fn main() {}
