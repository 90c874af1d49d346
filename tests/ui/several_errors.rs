use lagrangian::lagrangian;

#[lagrangian(
    coordinates(theta),
    kinetic = 0.5 * ms * l * ll * dt(theta).powi(2),
    potential = -m * g * l * thta.cos(),
)]
pub struct Pendulum {
    pub m: f64,
    pub l: f64,
    pub g: f64,
}

fn main() {}
