use lagrangian::lagrangian;

// `w` fails (`r` is not a rotation): one error, at `r`. Its uses below, as a
// vector (`w[2]`, `w.dot(...)`), and through another `let` (`spin`), report
// nothing more.
#[lagrangian(
    coordinates(theta),
    let r = [[cos(theta), -sin(theta), 0.0], [sin(theta), cos(theta), 0.0], [0.0, 0.0, 2.0]],
    let w = body_angular_velocity(r),
    let spin = w[2] * 2.0,
    kinetic = 0.5 * i * w.dot(diag(1.0, 1.0, 1.0) * w) + spin.powi(2) + (skew(w) * w)[0],
)]
pub struct Spinner {
    pub i: f64,
}

fn main() {}
