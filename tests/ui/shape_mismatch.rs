use lagrangian::lagrangian;

#[lagrangian(
    coordinates(theta),
    let r = rot_z(theta),
    kinetic = 0.5 * m * (r * [dt(theta), 0.0]).norm_squared(),
)]
pub struct Spinner {
    pub m: f64,
}

fn main() {}
