//! Coulomb friction on the brick-rod's rail, as a smooth generalized force.
//!
//! Dry friction opposes the sliding velocity with a magnitude μN that does
//! not depend on the speed: Q_x = −μN sign(ẋ). It cannot be written as a
//! Rayleigh dissipation function. A Rayleigh function D(q̇) gives Q = −∂D/∂q̇;
//! for Q_x = −μN sign(ẋ) that needs D = μN |ẋ|, which is not differentiable at
//! ẋ = 0 and, above all, is homogeneous of degree 1 rather than 2: the power
//! it dissipates is μN |ẋ| = D, not the 2D that the Rayleigh formalism (and
//! its energy balance dE/dt = −2D) assumes for viscous, quadratic D. Coulomb
//! friction is a force law, not a quadratic form in the velocities, so it is
//! declared directly through `forces = [...]`, smoothed as
//! −μN tanh(ẋ/ε) so that the equations stay differentiable (ε sets the
//! velocity below which the friction is viscous-like, slope μN/ε).
//!
//! N is the normal force of the rail on the brick at rest, (mb + 2 mr) g;
//! the rods' swinging changes the true normal force, which this example
//! ignores. The brick is pushed by both thrusters for 0.5 s; the rods are
//! set swinging and drag the brick back and forth afterwards, and the
//! friction keeps its magnitude μN ≈ 2.94 N while flipping sign with ẋ (the
//! Q_x column), unlike a viscous force, which would fade with the speed.
//!
//! Run with `cargo run --example coulomb_friction`.

use lagrangian::lagrangian;
use lagrangian::nalgebra::{SVector, Vector3};
use lagrangian::runtime::{input::BangCoastBang, integrate::Solver};

/// The brick-rod with smoothed Coulomb friction on the rail.
#[lagrangian(
    coordinates(x, theta1, theta2),
    inputs(f1, f2),
    let rod1 = [x + l / 2.0 * theta1.sin(), -l / 2.0 * theta1.cos(), w / 2.0],
    let rod2 = [x + l / 2.0 * theta2.sin(), -l / 2.0 * theta2.cos(), -w / 2.0],
    let j = mr * (3.0 * r * r + l * l) / 12.0,
    let friction = -mu * (mb + 2.0 * mr) * g * (dt(x) / eps).tanh(),
    kinetic = 0.5 * mb * dt(x).powi(2)
        + 0.5 * mr * (dt(rod1).norm_squared() + dt(rod2).norm_squared())
        + 0.5 * j * (dt(theta1).powi(2) + dt(theta2).powi(2)),
    potential = -mr * g * l / 2.0 * (theta1.cos() + theta2.cos()),
    forces = [
        f1 * theta1.cos() + f2 * theta2.cos() + friction,
        f1 * l / 2.0,
        f2 * l / 2.0
    ],
)]
#[derive(Debug, Clone, Copy)]
struct CoulombBrickRods {
    mb: f64,
    /// Brick width (m); only in the rods' constant z offset, which drops out.
    #[allow(dead_code)]
    w: f64,
    l: f64,
    r: f64,
    mr: f64,
    g: f64,
    /// Friction coefficient of the rail.
    mu: f64,
    /// Smoothing velocity of tanh (m/s).
    eps: f64,
}

fn main() {
    let sys = CoulombBrickRods {
        mb: 2.0,
        w: 0.3,
        l: 1.0,
        r: 0.025,
        mr: 0.5,
        g: 9.81,
        mu: 0.1,
        eps: 1e-3,
    };
    // Thrust 2 × 4 N for 0.5 s; the friction is 0.1 · 3 kg · 9.81 ≈ 2.9 N.
    let input = BangCoastBang::<2>::new(4.0, 0.5, 1e9).unwrap();
    let solver = Solver::builder()
        .dopri5(1e-9, 1e-12)
        .t_span(0.0, 4.0)
        .output_dt(0.25)
        .build()
        .unwrap();
    let (samples, stats) = solver
        .solve_collect(&sys, &input, Vector3::zeros(), Vector3::zeros())
        .unwrap();
    println!(
        "smoothed Coulomb friction, μ = {}, ε = {} m/s",
        sys.mu, sys.eps
    );
    println!("   t (s)    x (m)    ẋ (m/s)   θ1 (rad)   Q_x (N)");
    for s in &samples {
        let u = SVector::<f64, 2>::from([input.level(s.t), input.level(s.t)]);
        let qx = sys.generalized_forces(s.t, &s.q, &s.v, &u)[0];
        println!(
            "{:8.2} {:8.4} {:10.5} {:10.5} {:9.4}",
            s.t, s.q[0], s.v[0], s.q[1], qx
        );
    }
    println!("{} steps, {} rejected", stats.steps, stats.rejected_steps);
}
