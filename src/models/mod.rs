//! Reference models written by hand, against which the `#[lagrangian]`-generated
//! systems are verified.
//!
//! Each model implements [`System`](crate::System), so the runtime integrates it
//! exactly like a generated one.

pub mod brick_rod;
