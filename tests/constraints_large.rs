//! A constrained system past six coordinates with the written-out KKT
//! solve: nalgebra's `SVector::new` takes at most six entries, so the
//! generated `constrained_motion` must build its vectors another way (before
//! the fix a constrained system of seven or more coordinates did not
//! compile). Seven beads on a line, the first and the last tied by a rod
//! and the middle one held on a circle, against the runtime's `solve_kkt`
//! on the same M, f, J and γ at random states (1e-12 relative: both solve
//! the same 9 × 9 system, the written one in closed form).

mod support;

use lagrangian::lagrangian;
use lagrangian::nalgebra::{SVector, Vector1};
use lagrangian::runtime::constraint::{Constrained, solve_kkt};
use support::SplitMix64;

#[lagrangian(
    const N = 7,
    coordinates(x[N]),
    inputs(push),
    kinetic = sum(0..N, |i| 0.5 * m[i] * dt(x[i]).powi(2)),
    potential = sum(0..N, |i| 0.5 * k * x[i] * x[i]),
    forces = [push, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    constraints = [x[6] - x[0] - l, x[3] * x[3] + x[2] * x[2] - l * l],
)]
#[derive(Debug, Clone)]
pub struct Beads {
    pub m: [f64; 7],
    pub k: f64,
    pub l: f64,
}

#[test]
fn seven_coordinates_with_the_written_kkt_solve() {
    assert!(Beads::GENERATED_RUST.contains("'kkt_failed"));
    let p = Beads {
        m: [1.0, 1.5, 0.7, 2.0, 1.1, 0.9, 1.3],
        k: 3.0,
        l: 0.8,
    };
    let mut rng = SplitMix64(7);
    for _ in 0..25 {
        let q = SVector::<f64, 7>::from_fn(|_, _| rng.uniform(-1.0, 1.0));
        let v = SVector::<f64, 7>::from_fn(|_, _| rng.uniform(-2.0, 2.0));
        let u = Vector1::new(rng.uniform(-5.0, 5.0));
        let written = p.constrained_motion(0.0, &q, &v, &u).unwrap();
        let (m, f) = p.mass_matrix_and_forcing(0.0, &q, &v, &u);
        let runtime = solve_kkt(
            m,
            f,
            &p.constraint_jacobian(0.0, &q),
            &p.constraint_gamma(0.0, &q, &v),
        )
        .unwrap();
        let scale = 1.0 + runtime.accelerations.amax().max(runtime.multipliers.amax());
        assert!((written.accelerations - runtime.accelerations).amax() < 1e-12 * scale);
        assert!((written.multipliers - runtime.multipliers).amax() < 1e-12 * scale);
        assert!((written.reactions - runtime.reactions).amax() < 1e-12 * scale);
    }
}
