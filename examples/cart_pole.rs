//! A cart-pole (a point mass on a massless pole, hinged on a cart on a
//! frictionless rail) given an open-loop push: `PUSH` N on the cart for
//! `PUSH_TIME` s from rest with the pole hanging, then free motion. Prints the
//! trajectory summary: peak pole angle, cart travel, the horizontal momentum
//! (which must equal the impulse once the push ends, x being cyclic) and the
//! energy balance E − E0 − ∫ Q·q̇ dt.
//!
//! Run with `cargo run --release --example cart_pole`.

use lagrangian_models::cart_pole::*;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let s = CartPole::default();
    println!("{}", CartPole::EQUATIONS);
    let r = run(&s)?;
    let total = s.mc + s.mp;
    println!("push {PUSH} N for {PUSH_TIME} s, then free, until {T_END} s:");
    println!(
        "  peak |theta| {:.4} rad at t = {:.2} s",
        r.peak_angle.0, r.peak_angle.1
    );
    println!(
        "  cart at {:.4} m (centre of mass drifts at impulse / (mc + mp) = {:.4} m/s)",
        r.final_x,
        PUSH * PUSH_TIME / total
    );
    println!(
        "  max |p_x - impulse| after the push {:.2e} N s (impulse {} N s)",
        r.momentum_error,
        PUSH * PUSH_TIME
    );
    println!(
        "  max |E - E0 - W| {:.2e} J against max |E - E0| {:.3} J",
        r.energy_balance, r.energy_change
    );
    Ok(())
}
