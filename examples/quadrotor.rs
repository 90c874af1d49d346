//! A quadrotor with a point load on a tether (a spherical pendulum), four
//! rotor thrusts as inputs: it hovers at the weight / 4 per rotor, then
//! moves to a target under a simple PD feedback. Prints the hover
//! accelerations, the momentum check (change against the net external
//! impulse), the energy balance with the work of the thrusts, and plots the
//! run to `DIR/quadrotor.png` and `.svg` (default `out/`).
//!
//! The code lives in `lagrangian_models::quadrotor` and
//! `lagrangian_jobs::quadrotor`; `tests/three_d_examples.rs` checks the
//! figures.
//!
//! Run with `cargo run --release --example quadrotor -- --out DIR`.

use lagrangian::nalgebra::{SVector, Vector4};
use lagrangian_jobs::quadrotor::{Error, MOVE_START, MOVE_TIME, T_END, TARGET, plot, run};
use lagrangian_models::quadrotor::Quadrotor;

fn main() -> Result<(), Error> {
    let out = lagrangian_jobs::out_dir("quadrotor")?;
    let s = Quadrotor::default();
    let hover = Vector4::repeat(s.hover_thrust());
    let z = SVector::<f64, 8>::zeros();
    let a = s.accelerations(0.0, &z, &z, &hover)?;
    println!("quadrotor {s:?}:");
    println!(
        "  hover at {:.6} N per rotor: max |q_ddot| {:.1e}",
        s.hover_thrust(),
        a.amax()
    );
    let m = run(&s)?;
    println!(
        "  move to {TARGET:?} m from t = {MOVE_START} s over {MOVE_TIME} s, held to {T_END} s: \
         miss {:.2e} m, largest tether swing {:.4} rad, thrusts in [{:.4}, {:.4}] N ({} steps)",
        m.final_miss, m.max_swing, m.thrust_range.0, m.thrust_range.1, m.stats.steps
    );
    println!(
        "  momentum: max |P - P0 - impulse| {:.1e} N s against max |P - P0| {:.3} N s",
        m.momentum_error, m.momentum_change
    );
    println!(
        "  energy: max |E - E0 - W| {:.1e} J against max |E - E0| {:.3} J",
        m.energy_balance, m.energy_change
    );
    let (png, svg) = (out.join("quadrotor.png"), out.join("quadrotor.svg"));
    plot(&m, &png, &svg)?;
    println!("  plotted to {} and {}", png.display(), svg.display());
    Ok(())
}
