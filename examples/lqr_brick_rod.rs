//! The brick-rod with LQR feedback added to the bang-coast-bang feed-forward,
//! damping the residual swing, plotted against the open loop.
//!
//! The code lives in `lagrangian_jobs::lqr_brick_rod`; this binary prints its
//! figures.
//!
//! Run with `cargo run --release --example lqr_brick_rod -- --out DIR`.

use lagrangian_jobs::brick_rod::{DEFAULT_BANG_BURN, DEFAULT_DISTANCE, DEFAULT_THRUST};
use lagrangian_jobs::lqr_brick_rod::{Error, SETTLE, T_END, plot, run};
use lagrangian_models::brick_rod::BrickRodParams;

fn main() -> Result<(), Error> {
    let out = lagrangian_jobs::out_dir("lqr_brick_rod")?;
    let p = BrickRodParams::default();
    let f = run(&p)?;
    println!(
        "brick-rod, bang-coast-bang {DEFAULT_THRUST} N per thruster, burn {DEFAULT_BANG_BURN} s, \
         {DEFAULT_DISTANCE} m, ends at {:.3} s; LQR Q = diag(10, 10, 10, 1, 1, 1), R = I:",
        f.profile_end
    );
    println!(
        "  Riccati residual {:.1e}; closed-loop eigenvalues {}",
        f.residual,
        f.eigenvalues
            .iter()
            .map(|z| format!("{:.3}{:+.3}i", z.re, z.im))
            .collect::<Vec<_>>()
            .join(", ")
    );
    println!(
        "  residual swing (max |θ1|, |θ2| from {SETTLE} s after the profile to {T_END} s): \
         open loop {:.3e} rad, with LQR {:.3e} rad, {:.0}× smaller; with LQR {:.3e} rad \
         from the end of the profile on",
        f.open_loop_swing,
        f.closed_loop_swing,
        f.open_loop_swing / f.closed_loop_swing,
        f.closed_loop_swing_at_end
    );
    println!(
        "  peak feedback thrust {:.4} N (feed-forward {DEFAULT_THRUST} N); x at {T_END} s: \
         open loop {:.6} m, with LQR {:.6} m",
        f.peak_feedback, f.final_x.0, f.final_x.1
    );
    let (png, svg) = (out.join("lqr-brick-rod.png"), out.join("lqr-brick-rod.svg"));
    plot(&f, &png, &svg)?;
    println!("  plotted to {} and {}", png.display(), svg.display());
    Ok(())
}
