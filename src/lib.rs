#![doc = include_str!("../README.md")]
#![cfg_attr(not(feature = "std"), no_std)]
#![warn(missing_docs)]

pub use lagrangian_derive::lagrangian;
pub use lagrangian_runtime as runtime;
pub use nalgebra;

#[doc(hidden)]
pub mod __private {
    #[cfg(feature = "std")]
    pub use lagrangian_runtime::constraint::{Constrained, Motion, RANK_TOLERANCE, solve_kkt};
    pub use lagrangian_runtime::math;
    pub use lagrangian_runtime::{
        Jacobians, MassMatrixError, Prepared, System, cold, solve_failure, solve_spd,
    };
    pub use nalgebra;
}
