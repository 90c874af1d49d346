//! A 3D double pendulum of two rods on universal joints (two angles per
//! joint): the small-oscillation frequencies about hanging straight down
//! (modal analysis of the generated equations) against the closed form of
//! the planar double pendulum of the same rods, twice (the x–z and y–z
//! planes), and the energy kept over 100 s of a large 3D motion.
//!
//! The code lives in `lagrangian_models::double_pendulum_3d`;
//! `tests/three_d_examples.rs` checks the figures.
//!
//! Run with `cargo run --release --example double_pendulum_3d`.

use lagrangian::nalgebra::SVector;
use lagrangian_models::double_pendulum_3d::*;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let s = DoublePendulum3d::default();
    const RTOL: f64 = 1e-11;
    let planar = s.planar_frequencies();
    let modal = s.modal_frequencies()?;
    println!("3D double pendulum of rods on universal joints {s:?}:");
    println!(
        "  small oscillations {:.9?} rad/s; planar double pendulum (closed form) {:.9?} rad/s, each twice",
        modal, planar
    );
    let r = energy_run(&s, SVector::from(INITIAL), T_END, RTOL)?;
    println!(
        "  from {INITIAL:?} rad at rest, {T_END} s, DOPRI5 rtol {RTOL:e}: max |E - E0| {:.2e} J \
         ({:.1e} of E0 - V_rest = {:.4} J), max |b1|, |b2| = {:.3}, {:.3} rad ({} steps)",
        r.max_error,
        r.max_error / r.scale,
        r.scale,
        r.max_b[0],
        r.max_b[1],
        r.stats.steps
    );
    Ok(())
}
