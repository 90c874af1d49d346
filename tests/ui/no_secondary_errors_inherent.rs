use lagrangian::lagrangian;
use lagrangian::nalgebra::Vector1;

// The derivation fails (T is not quadratic in the velocities); the inherent
// methods and constants, used without the `System` trait in scope, must not
// add any error.
#[lagrangian(
    coordinates(x),
    kinetic = 0.5 * m * dt(x).powi(4),
    potential = 0.5 * k * x * x,
)]
pub struct Spring {
    pub m: f64,
    pub k: f64,
}

fn main() {
    let s = Spring { m: 1.0, k: 2.0 };
    let q = Vector1::new(1.0);
    let m = s.mass_matrix(0.0, &q);
    // No inputs: the inherent methods take no `u`.
    let (_, f) = s.mass_matrix_and_forcing(0.0, &q, &q);
    let a = s.accelerations(0.0, &q, &q).unwrap();
    println!(
        "{} {m} {f} {a} {} {}",
        Spring::EQUATIONS,
        Spring::COORDINATES[0],
        Spring::MASS_MATRIX_TEXT[0][0]
    );
}
