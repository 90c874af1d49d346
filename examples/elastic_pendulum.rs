//! An elastic pendulum (a mass on a spring that can swing) tuned to the 1:2
//! resonance, spring frequency √(k/m) twice the pendulum frequency
//! √(g/r_eq) at the stretched rest length r_eq = r0 + m g / k. Started with the
//! spring stretched and a tiny swing, the energy flows from the spring into
//! the swing and back. Prints the spring and swing energies over time and the
//! largest fraction of the energy the swing takes.
//!
//! Run with `cargo run --release --example elastic_pendulum`.

use lagrangian_models::elastic_pendulum::*;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let s = ElasticPendulum::resonant();
    println!("{}", ElasticPendulum::EQUATIONS);
    println!(
        "k = {:.3} N/m, r0 = {:.3} m, r_eq = {:.3} m: spring {:.4} rad/s, pendulum {:.4} rad/s",
        s.k,
        s.r0,
        s.r_eq(),
        (s.k / s.m).sqrt(),
        (s.g / s.r_eq()).sqrt()
    );
    let rows = exchange(&s, 0.05, 0.01, 60.0)?;
    println!("{:>6} {:>12} {:>12}", "t [s]", "spring [J]", "swing [J]");
    for (t, spring, swing) in rows.iter().step_by(40) {
        println!("{t:>6.1} {spring:>12.6} {swing:>12.6}");
    }
    let (t, fraction) = rows
        .iter()
        .map(|&(t, a, b)| (t, b / (a + b)))
        .fold((0.0, 0.0), |m, x| if x.1 > m.1 { x } else { m });
    println!(
        "the swing takes up to {:.1} % of the mode energy (t = {t:.1} s)",
        100.0 * fraction
    );
    Ok(())
}
