//! The project's jobs as a library, so that the examples that run them stay
//! thin and the tests call them directly:
//!
//! - [`brick_rod`]: the main job (`cargo run --release --example brick_rod`),
//!   both thrust profiles or one scenario file, three models compared, CSVs,
//!   plots and a summary table;
//! - [`thrust_sweep`]: the thrust limits of the swing-free profile
//!   (`cargo run --release --example thrust_sweep`);
//! - [`lqr_cart_pole`] and [`lqr_brick_rod`]: the LQR examples, a cart-pole
//!   balanced upright and the brick-rod's residual swing damped by feedback;
//! - [`quadrotor`]: a quadrotor with a tethered load hovering, then moving
//!   under PD feedback, with plots (`cargo run --release --example quadrotor`);
//! - [`ur5_pd`]: the UR5, declared from its URDF, under joint-space PD control;
//! - [`ur5_circle`]: the UR5's tool frame tracking a circle under task-space
//!   control; [`panda_ik`]: the Panda arm's inverse kinematics to random poses;
//! - [`events`]: the runtime's events against closed forms (a bouncing
//!   ball, the brick stopped at its target, the rods' periods, end stops),
//!   behind `cargo run --release --example events`.
#![warn(missing_docs)]

pub mod brick_rod;
pub mod events;
pub mod lqr_brick_rod;
pub mod lqr_cart_pole;
pub mod panda_ik;
pub mod quadrotor;
pub mod thrust_sweep;
pub mod ur5_circle;
pub mod ur5_pd;

/// The output folder of an example that takes only `--out DIR` (default
/// `out/`), created if missing; any other argument is a usage error naming
/// the example.
pub fn out_dir(
    example: &str,
) -> Result<std::path::PathBuf, Box<dyn std::error::Error + Send + Sync>> {
    let mut args = std::env::args().skip(1);
    let mut out = std::path::PathBuf::from("out");
    while let Some(arg) = args.next() {
        match (arg.as_str(), args.next()) {
            ("--out", Some(dir)) => out = dir.into(),
            _ => return Err(format!("usage: {example} [--out DIR], got `{arg}`").into()),
        }
    }
    std::fs::create_dir_all(&out)?;
    Ok(out)
}
