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
//! - [`events`]: the runtime's events against closed forms (a bouncing
//!   ball, the brick stopped at its target, the rods' periods, end stops),
//!   behind `cargo run --release --example events`.
#![warn(missing_docs)]

pub mod brick_rod;
pub mod events;
pub mod lqr_brick_rod;
pub mod lqr_cart_pole;
pub mod quadrotor;
pub mod thrust_sweep;
pub mod ur5_pd;
