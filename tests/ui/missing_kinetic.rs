use lagrangian::lagrangian;

#[lagrangian(
    coordinates(x),
    potential = 0.5 * k * x * x,
)]
pub struct Spring {
    pub k: f64,
}

fn main() {}
