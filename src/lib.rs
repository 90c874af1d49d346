#![doc = include_str!("../README.md")]
#![cfg_attr(not(feature = "std"), no_std)]
#![warn(missing_docs)]

pub use lagrangian_derive::lagrangian;
pub use lagrangian_runtime as runtime;
pub use nalgebra;

/// Generated code's items that need the runtime's `std` modules (the
/// kinematics outputs): kept with the `std` feature, dropped without it.
#[cfg(feature = "std")]
#[doc(hidden)]
#[macro_export]
macro_rules! __lagrangian_if_std {
    ($($item:tt)*) => { $($item)* };
}

/// Without `std`: the items are dropped.
#[cfg(not(feature = "std"))]
#[doc(hidden)]
#[macro_export]
macro_rules! __lagrangian_if_std {
    ($($item:tt)*) => {};
}

#[doc(hidden)]
pub mod __private {
    pub use crate::__lagrangian_if_std as if_std;
    #[cfg(feature = "std")]
    pub use lagrangian_runtime::constraint::{Constrained, Motion, RANK_TOLERANCE, solve_kkt};
    #[cfg(feature = "std")]
    pub use lagrangian_runtime::kinematics;
    pub use lagrangian_runtime::math;
    pub use lagrangian_runtime::{
        Jacobians, MassMatrixError, Prepared, System, cold, solve_failure, solve_spd,
    };
    pub use nalgebra;
}
