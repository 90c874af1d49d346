//! Reference models written by hand, against which the `#[lagrangian]`-generated
//! systems are verified, and the generated systems the tests and benchmarks
//! share.
//!
//! Each model implements [`System`](crate::System), so the runtime integrates it
//! exactly like a generated one.

pub mod brick_rod;
pub mod n_pendulum;
