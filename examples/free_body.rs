//! A free rigid body with principal moments 1 : 2 : 3 spun about its
//! intermediate axis with a 1e-3 perturbation: the spin flips periodically
//! (the Dzhanibekov effect). Prints the measured flip period against the
//! closed form 4 K(k) / λ of Euler's equations, the growth rate against the
//! linearized one, and the conservation of the angular momentum in space
//! axes (L = R I ω) and of the energy.
//!
//! The code lives in `lagrangian_models::free_body`; `tests/three_d_examples.rs`
//! checks the figures.
//!
//! Run with `cargo run --release --example free_body`.

use lagrangian_models::free_body::*;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let body = FreeBody::default();
    const RTOL: f64 = 1e-11;
    let i = [body.i1, body.i2, body.i3];
    let (q0, v0) = body.initial(SPIN, PERTURBATION);
    let w0 = body_omega(&q0, &v0);
    let want = flip_period(i, w0).ok_or("on the separatrix")?;
    let r = run(&body, q0, v0, T_END, RTOL, 1e-3)?;
    println!(
        "free body I = {i:?} kg m², spin {SPIN} rad/s about the intermediate axis, \
         perturbation {PERTURBATION:e}, {T_END} s, DOPRI5 rtol {RTOL:e}:"
    );
    let got = r.period().ok_or("fewer than three flips")?;
    println!(
        "  {} flips; period of omega_2 {got:.9} s, closed form 4K(k)/lambda {want:.9} s (relative {:.1e})",
        r.flips.len(),
        (got - want).abs() / want
    );
    println!(
        "  growth of the perturbation {:.5} 1/s, linearized rate {:.5} 1/s",
        r.measured_growth.unwrap_or(f64::NAN),
        growth_rate(i, SPIN)
    );
    println!(
        "  max |L_space - L0| / |L0| {:.1e}, max relative energy change {:.1e}; theta in [{:.4}, {:.4}] rad ({} steps)",
        r.momentum_drift, r.energy_drift, r.theta_range.0, r.theta_range.1, r.stats.steps
    );
    Ok(())
}
