use lagrangian::lagrangian;

#[lagrangian(
    coordinates(theta),
    let w = body_angular_velocity(rot_z(theta)),
    kinetic = 0.5 * w.dot(inertia * w),
)]
pub struct Spinner {
    pub inertia: [[f64; 2]; 3],
}

fn main() {}
