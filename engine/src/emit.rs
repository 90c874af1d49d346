//! Straight-line programs: common-subexpression elimination and Rust emission.
//!
//! Three passes, one file each:
//!
//! - `cse.rs`: a [`Program`] holds one `let` for every distinct non-leaf node
//!   reachable from its outputs, in id order (children first), so every
//!   subexpression is computed once; a `sin` and a `cos` of the same argument
//!   become one `sin_cos`. The program can be interpreted (for tests) and
//!   restricted to some of its outputs;
//! - `paar.rs`: [`Program::share_pairs`], pairs of terms shared by several
//!   sums (and of factors by several products) become locals (Paar's greedy
//!   algorithm), so prefix sums run in O(N);
//! - `render.rs`: the [`Renderer`] writes a program as Rust tokens; rendering
//!   inlines locals used exactly once, which changes the text but not the
//!   operations.

mod cse;
mod hoist;
mod paar;
mod render;
pub mod scalar;

pub use cse::{Let, Op, Operand, Program};
pub use hoist::Hoisted;
pub use render::{Renderer, number};
