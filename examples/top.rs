//! The heavy symmetric top about its fixed tip (Z-X-Z Euler angles): the
//! two steady precession rates from the closed-form quadratic, a run started
//! on each (θ and ψ̇ stay put), and a run nudged off the slow one, whose
//! nutation period is measured from the zero crossings of θ̇ against the
//! small-nutation formula; p_ψ, p_φ and the energy kept over 100 s.
//!
//! The code lives in `lagrangian_models::top`; `tests/three_d_examples.rs`
//! checks the figures.
//!
//! Run with `cargo run --release --example top`.

use lagrangian_models::top::*;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let top = Top::default();
    const RTOL: f64 = 1e-11;
    let rates = top
        .precession_rates(THETA0, SPIN)
        .ok_or("spin too slow for steady precession")?;
    println!(
        "heavy top m = {} kg, l = {} m, I1 = {:e}, I3 = {:e} kg m², theta0 = {THETA0} rad, \
         spin w3 = {SPIN} rad/s, {T_END} s, DOPRI5 rtol {RTOL:e}:",
        top.m, top.l, top.i1, top.i3
    );
    for (name, omega) in [("slow", rates[0]), ("fast", rates[1])] {
        let (q0, v0) = steady_precession(THETA0, SPIN, omega);
        let r = run(&top, q0, v0, T_END, RTOL, 0.01)?;
        println!(
            "  {name} steady precession Omega = {omega:.6} rad/s: max |theta - theta0| {:.1e} rad, \
             max |psi_dot - Omega| {:.1e} rad/s; drift p_psi {:.1e}, p_phi {:.1e}, E {:.1e} \
             ({} steps)",
            r.theta_excursion,
            r.precession_excursion,
            r.drift[0],
            r.drift[1],
            r.drift[2],
            r.stats.steps
        );
    }
    let omega = rates[0];
    let wn = top.nutation_frequency(THETA0, SPIN, omega);
    let (q0, mut v0) = steady_precession(THETA0, SPIN, omega);
    v0[1] = NUTATION_AMPLITUDE * wn;
    let r = run(&top, q0, v0, T_END, RTOL, 1e-4)?;
    let (period, crossings) = r.nutation_period.ok_or("theta did not oscillate")?;
    let want = std::f64::consts::TAU / wn;
    println!(
        "  nudged off the slow precession (theta_dot0 = {:.1e} rad/s): nutation period {period:.9} s \
         from {crossings} zero crossings of theta_dot, small-nutation formula {want:.9} s \
         (relative {:.1e}); amplitude {:.2e} rad; drift p_psi {:.1e}, p_phi {:.1e}, E {:.1e}",
        v0[1],
        (period - want).abs() / want,
        r.theta_excursion,
        r.drift[0],
        r.drift[1],
        r.drift[2]
    );
    Ok(())
}
