//! Events of the runtime's stepping interface, against closed forms: a
//! bouncing ball's impact times, the brick-rod stopped when the brick
//! reaches its target, each rod's period from its zero crossings, and rods
//! striking end stops (the figures of `lagrangian_jobs::events`).
//!
//! `cargo run --release --example events`

use lagrangian_jobs::events;

fn main() -> Result<(), events::Error> {
    let e = 0.8;
    println!("bouncing ball from 1 m, restitution {e} (DOPRI5 rtol 1e-11, events to 1e-12 s):");
    println!("  impact   located t [s]        closed form [s]      |difference| [s]   speed [m/s]");
    for (k, i) in events::bouncing_ball(1.0, e, 8)?.iter().enumerate() {
        println!(
            "  {:>6}   {:<20.15} {:<20.15} {:<18.3e} {:.6}",
            k + 1,
            i.t,
            i.exact,
            (i.t - i.exact).abs(),
            i.speed
        );
    }

    let stop = events::brick_stop(lagrangian_jobs::brick_rod::DEFAULT_DISTANCE)?;
    println!(
        "\nbrick-rod, default bang-coast-bang: the brick reaches x = {} m at t = {:.12} s \
         (terminal event; x there {:.3e} m off), bisection on runs ending there: {:.12} s \
         (difference {:.2e} s); the profile ends at {} s",
        stop.target,
        stop.t_event,
        stop.x_event - stop.target,
        stop.t_bisection,
        (stop.t_event - stop.t_bisection).abs(),
        stop.planned
    );

    println!("\nrod periods from rising zero crossings (amplitude 1e-3 rad, 20 periods):");
    for (m, p) in events::rod_periods(1e-3, 20.0)?.iter().enumerate() {
        println!(
            "  mode {}: modal 2π/ω = {:.12} s; rod 1 {:.12} s ({} crossings, rel. {:.1e}), \
             rod 2 {:.12} s ({} crossings, rel. {:.1e})",
            m + 1,
            p.modal,
            p.measured[0],
            p.crossings[0],
            (p.measured[0] / p.modal - 1.0).abs(),
            p.measured[1],
            p.crossings[1],
            (p.measured[1] / p.modal - 1.0).abs()
        );
    }

    let e = 0.7;
    println!("\nrods swinging against end stops at the vertical from ±0.3 rad, restitution {e}:");
    println!(
        "  impact   t [s]        E before [J]     E after [J]      after/before   e² = {:.4}",
        e * e
    );
    for (k, i) in events::end_stop(0.3, e, 8.0)?.iter().enumerate() {
        println!(
            "  {:>6}   {:<12.6} {:<16.9e} {:<16.9e} {:.12}",
            k + 1,
            i.t,
            i.before,
            i.after,
            i.after / i.before
        );
    }
    Ok(())
}
