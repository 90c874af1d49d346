use lagrangian::lagrangian;

#[lagrangian(
    coordinates(x),
    kinetic = {
        let x = dt(x);
        0.5 * m * x * x
    },
)]
pub struct Cart {
    pub m: f64,
}

fn main() {}
