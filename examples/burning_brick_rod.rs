//! The brick-rod whose thrusters burn the rods' own mass: mr(t) = mr0 − rate·t,
//! declared with `let` and the time `t`, so the Lagrangian depends on time
//! explicitly and f gains the term −∂p/∂t = −(∂M/∂t) q̇.
//!
//! Both thrusters fire for 2 s (bang), coast 2 s, then brake for 2 s. The
//! table shows the rod mass, the brick and the swing, and the momentum of
//! the rail coordinate p_x = ∂L/∂ẋ. The rail coordinate is cyclic, so
//! dp_x/dt = Q_x: p_x stays constant while coasting even though the mass
//! changes (the burnt mass leaves with the velocity of the rod, carrying its
//! share of momentum away), and the velocities change instead.
//!
//! Run with `cargo run --example burning_brick_rod`.

use lagrangian::nalgebra::Vector3;
use lagrangian::runtime::{input::BangCoastBang, integrate::Solver};
use lagrangian_models::brick_rod::BurningBrickRods;

fn main() {
    let sys = BurningBrickRods {
        mb: 2.0,
        w: 0.3,
        l: 1.0,
        r: 0.025,
        mr0: 0.5,
        rate: 0.03,
        g: 9.81,
    };
    let input = BangCoastBang::<2>::new(0.25, 2.0, 2.0).unwrap();
    let solver = Solver::builder()
        .dopri5(1e-10, 1e-12)
        .t_span(0.0, 8.0)
        .output_dt(0.5)
        .build()
        .unwrap();
    let (samples, _) = solver
        .solve_collect(&sys, &input, Vector3::zeros(), Vector3::zeros())
        .unwrap();
    println!("{}", BurningBrickRods::EQUATIONS);
    println!("\n  t (s)  mr (kg)    x (m)   θ1 (rad)   p_x (kg m/s)");
    for s in &samples {
        let p = sys.momenta(s.t, &s.q, &s.v);
        println!(
            "{:7.2} {:8.4} {:8.4} {:+10.5} {:+12.6}",
            s.t,
            sys.mr0 - sys.rate * s.t,
            s.q[0],
            s.q[1],
            p[0]
        );
    }
}
