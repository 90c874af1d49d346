//! The systems the project's tests, examples and benchmarks share, kept out
//! of the `lagrangian` facade so that its users never compile them (the
//! 20-link pendulum alone costs about a second in release):
//!
//! - [`brick_rod`]: the generated [`BrickRods`](brick_rod::BrickRods) and the
//!   reference models written by hand against which it is verified
//!   ([`HandWritten`](brick_rod::HandWritten), the equations of
//!   `brick-rod.md`, and [`NewtonEuler`](brick_rod::NewtonEuler)), with the
//!   damped and burning variants;
//! - [`flexible`]: the flexible brick-rod, each rod an Euler–Bernoulli beam
//!   of N = 1 … 6 assumed modes, its energies integrated by hand;
//! - [`n_pendulum`]: the N-link pendulums (N = 2, 3, 5, 10, 20);
//! - [`robots`]: the UR5 and the Panda arm, declared from their URDF files;
//! - [`linkages`]: closed chains declared with `constraints = [...]` (a
//!   Cartesian pendulum, a slider-crank, a four-bar) and the independent
//!   models they are checked against;
//! - [`double_pendulum`], [`cart_pole`], [`elastic_pendulum`]: the systems of
//!   the examples of the same names, with the runs they print;
//! - [`top`], [`free_body`], [`quadrotor`], [`double_pendulum_3d`]: the 3D
//!   rigid bodies (the heavy top, the intermediate-axis flip, a quadrotor
//!   with a tethered load, rods on universal joints) and their closed forms.
//!
//! Each model implements [`System`](lagrangian::runtime::System), so the runtime
//! integrates it exactly like a generated one.
#![warn(missing_docs)]

pub mod brick_rod;
pub mod cart_pole;
pub mod double_pendulum;
pub mod double_pendulum_3d;
pub mod elastic_pendulum;
pub mod flexible;
pub mod free_body;
pub mod linkages;
pub mod n_pendulum;
pub mod quadrotor;
pub mod robots;
pub mod top;
