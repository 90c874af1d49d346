use lagrangian::runtime::System;
use lagrangian::lagrangian;
use lagrangian::nalgebra::{SVector, Vector1};

// The declaration has an error; the code below, which uses the struct through
// the `System` trait, must not add any.
#[lagrangian(
    coordinates(x),
    inputs(f),
    kinetic = 0.5 * m * dt(x).powi(2),
    potential = 0.5 * k * xx * x,
    power = f * dt(x),
)]
#[derive(Debug, Clone, Copy)]
pub struct Spring {
    pub m: f64,
    pub k: f64,
}

fn simulate<S: System<1, 1>>(s: &S) -> SVector<f64, 1> {
    let q = Vector1::new(1.0);
    let m = s.mass_matrix(0.0, &q);
    let (_, f) = s.mass_matrix_and_forcing(0.0, &q, &q, &q);
    let _ = s.accelerations(0.0, &q, &q, &q);
    m * f
}

fn main() {
    let s = Spring { m: 1.0, k: 2.0 };
    assert_eq!(<Spring as System<1, 1>>::COORDINATES, ["x"]);
    assert_eq!(Spring::INPUTS, ["f"]);
    let energy = s.kinetic_energy(0.0, &Vector1::zeros(), &Vector1::zeros());
    println!("{:?} {energy}", simulate(&s));
}
