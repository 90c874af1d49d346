//! The cart-pole balanced upright by LQR from a 0.3 rad tilt.
//!
//! The code lives in `lagrangian_jobs::lqr_cart_pole`; this binary prints its
//! figures.
//!
//! Run with `cargo run --release --example lqr_cart_pole`.

use lagrangian_jobs::lqr_cart_pole::{ANGLE_BAND, CART_BAND, T_END, TILT, run};
use lagrangian_models::cart_pole::CartPole;

fn main() -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
    let system = CartPole::default();
    let f = run(&system)?;
    println!(
        "cart-pole (mc {} kg, mp {} kg, l {} m) upright from a {TILT} rad tilt, LQR with \
         Q = diag(1, 10, 1, 1), R = 1:",
        system.mc, system.mp, system.l
    );
    println!(
        "  K = [{:.4}, {:.4}, {:.4}, {:.4}] on (x, θ − π, ẋ, θ̇); Riccati residual {:.1e}",
        f.gain[0], f.gain[1], f.gain[2], f.gain[3], f.residual
    );
    let eig: Vec<String> = f
        .eigenvalues
        .iter()
        .map(|z| format!("{:.3}{:+.3}i", z.re, z.im))
        .collect();
    println!("  closed-loop eigenvalues {}", eig.join(", "));
    println!(
        "  pole within {:.1} % of the tilt ({:.0e} rad) after {:.2} s; cart within {CART_BAND} m \
         after {:.2} s",
        100.0 * ANGLE_BAND,
        ANGLE_BAND * TILT,
        f.angle_settling,
        f.cart_settling
    );
    println!(
        "  max lean {:.4} rad, max cart travel {:.4} m, peak force {:.3} N at t = {:.3} s",
        f.max_lean, f.max_travel, f.peak_force.0, f.peak_force.1
    );
    println!(
        "  at {T_END} s: x = {:.1e} m, θ − π = {:.1e} rad, ẋ = {:.1e} m/s, θ̇ = {:.1e} rad/s \
         ({} steps, {} right-hand-side evaluations)",
        f.end[0], f.end[1], f.end[2], f.end[3], f.stats.steps, f.stats.rhs_evaluations
    );
    Ok(())
}
