use lagrangian::lagrangian;

#[lagrangian(
    coordinates(),
    kinetic = 0.5 * m,
)]
pub struct Nothing {
    pub m: f64,
}

fn main() {}
