//! Symbolic engine behind `#[lagrangian]`.
//!
//! A plain library, so the derivation can be unit-, property- and
//! benchmark-tested without going through rustc:
//!
//! - [`expr`]: the hash-consed expression DAG with canonicalizing constructors;
//! - [`diff`]: forward-mode symbolic differentiation with memoization;
//! - [`lagrange`]: Lagrange's equation, giving M(t, q) and f(t, q, q̇, u);
//! - [`factor`]: common factors pulled out of sums before emission;
//! - [`emit`]: straight-line programs (CSE) and their Rust rendering;
//! - [`mod@print`]: the equations as readable text and as LaTeX;
//! - [`solve`]: the solve M q̈ = f written out for one sparsity pattern;
//! - [`parse`], [`lower`], [`mod@expand`]: the `#[lagrangian]` attribute, from
//!   tokens to a model to generated code.
#![warn(missing_docs)]

pub mod constraint;
pub mod diff;
pub mod emit;
pub mod expand;
pub mod expr;
pub mod factor;
pub mod kane;
pub mod lagrange;
pub mod lower;
pub mod parse;
pub mod print;
pub mod solve;
pub mod urdf;
#[doc(hidden)]
pub mod work;

pub use expand::{Derived, expand, expand_checked};
