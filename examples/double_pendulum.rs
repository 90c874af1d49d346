//! A double pendulum of two point masses on massless rods: chaotic at large
//! amplitude, and conservative, so the energy E = T + V is a check of the
//! integration. Integrates 100 s from θ1 = 2.0, θ2 = 2.5 rad at rest with
//! DOPRI5 at tight tolerance and with Gauss–Legendre (implicit, symplectic:
//! its energy error stays bounded instead of drifting), and reports the
//! energy kept, max |E − E0| over the output samples.
//!
//! Run with `cargo run --release --example double_pendulum`.

use lagrangian::nalgebra::Vector2;
use lagrangian::runtime::integrate::Solver;
use lagrangian_models::double_pendulum::*;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    println!("{}", DoublePendulum::EQUATIONS);
    println!(
        "double pendulum from theta = {INITIAL:?} rad at rest, {T_END} s, E0 = {:.6} J",
        DoublePendulum::default().potential_energy(0.0, &Vector2::from(INITIAL))
    );
    for (name, builder) in [
        ("DOPRI5 rtol 1e-12", Solver::builder().dopri5(1e-12, 1e-14)),
        ("DOPRI5 rtol 1e-10", Solver::builder().dopri5(1e-10, 1e-12)),
        (
            "Gauss-Legendre dt 1e-3",
            Solver::builder().gauss_legendre(1e-3),
        ),
        (
            "Gauss-Legendre dt 5e-3",
            Solver::builder().gauss_legendre(5e-3),
        ),
    ] {
        let r = energy_kept(builder, T_END)?;
        println!(
            "  {name:<24} max|E - E0| = {:.2e} J ({:.1e} relative), {} steps, final theta = ({:.4}, {:.4})",
            r.max_error,
            r.max_error / r.e0,
            r.stats.steps,
            r.final_q[0],
            r.final_q[1]
        );
    }
    println!("(chaotic: the final angles of different integrators disagree; the energy must not)");
    Ok(())
}
