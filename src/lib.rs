#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

pub use lagrangian_derive::lagrangian;
pub use lagrangian_runtime as runtime;
pub use nalgebra;

#[doc(hidden)]
pub mod __private {
    pub use lagrangian_runtime::constraint::{Constrained, Motion, RANK_TOLERANCE, solve_kkt};
    pub use lagrangian_runtime::kinematics;
    pub use lagrangian_runtime::{
        Jacobians, MassMatrixError, Prepared, System, cold, solve_failure, solve_spd,
    };
    pub use nalgebra;
}
