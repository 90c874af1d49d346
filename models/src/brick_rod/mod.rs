//! The brick-rod system: a brick sliding on a frictionless horizontal rail, with
//! two identical uniform rods hanging from pivots on it, each pushed by a thruster
//! at its centre of mass, perpendicular to the rod.
//!
//! Generalized coordinates `q = [x, theta1, theta2]`: the brick position (m) and
//! the rod angles from the downward vertical (rad, counter-clockwise positive, so
//! a positive angle swings the rod's lower end towards +x). Inputs
//! `u = [f1, f2]`: the thrust of each rod (N), along `[cos θj, sin θj]`. Gravity
//! acts along −y.
//!
//! Two reference models, built in different ways:
//!
//! - [`HandWritten`]: the equations of motion M(q) q̈ = f(q, q̇, u) from Lagrange's
//!   equations, typed in by hand (the baseline the generated code must match);
//! - [`NewtonEuler`]: Newton's and Euler's laws for each rigid body, with the pin
//!   forces at the pivots and the rail's normal force as unknowns, solved as one
//!   linear system at every evaluation. It never uses the Lagrangian.
//!
//! ```
//! use lagrangian_models::brick_rod::{BrickRodParams, HandWritten, NewtonEuler};
//! use lagrangian::nalgebra::{Vector2, Vector3};
//! use lagrangian::runtime::System;
//!
//! let p = BrickRodParams::default();
//! let q = Vector3::new(0.0, 0.3, -0.2);
//! let v = Vector3::new(0.5, 1.0, 2.0);
//! let u = Vector2::new(1.0, 1.0);
//! let a = HandWritten(p).accelerations(0.0, &q, &v, &u).unwrap();
//! let b = NewtonEuler(p).accelerations(0.0, &q, &v, &u).unwrap();
//! assert!((a - b).norm() < 1e-12 * a.norm());
//! ```

pub mod generated;
pub mod hand_written;
pub mod newton_euler;
pub mod variants;
pub use generated::BrickRods;
pub use variants::{BurningBrickRods, DampedBrickRods};

use std::fmt;

pub use hand_written::HandWritten;
pub use newton_euler::{NewtonEuler, NewtonEulerSolution};

/// Names of the generalized coordinates, in order.
pub const COORDINATES: [&str; 3] = ["x", "theta1", "theta2"];
/// Names of the inputs, in order.
pub const INPUTS: [&str; 2] = ["f1", "f2"];

/// Physical parameters of the brick-rod system, in SI units.
///
/// The [`Default`] is the table of `brick-rod.md`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BrickRodParams {
    /// Brick mass `mb` (kg). Default 2.0.
    pub mb: f64,
    /// Brick width `w` (m): the rods hang at ±w/2 along z, out of the plane of
    /// motion, so it enters no equation of the planar motion. Default 0.3.
    pub w: f64,
    /// Rod length `l` (m). Default 1.0.
    pub l: f64,
    /// Rod radius `r` (m). Default 0.025.
    pub r: f64,
    /// Mass of one rod `mr` (kg). Default 0.5.
    pub mr: f64,
    /// Gravitational acceleration `g` (m/s²), acting along −y. Default 9.81.
    pub g: f64,
}

impl Default for BrickRodParams {
    fn default() -> Self {
        Self {
            mb: 2.0,
            w: 0.3,
            l: 1.0,
            r: 0.025,
            mr: 0.5,
            g: 9.81,
        }
    }
}

impl BrickRodParams {
    /// The fields in declaration order, with their names.
    pub fn fields(&self) -> [(&'static str, f64); 6] {
        [
            ("mb", self.mb),
            ("w", self.w),
            ("l", self.l),
            ("r", self.r),
            ("mr", self.mr),
            ("g", self.g),
        ]
    }

    /// Checks that every field is finite, that the masses, lengths and radius
    /// are positive, and that gravity is not negative (zero gravity is allowed).
    ///
    /// The error names the first offending field.
    pub fn validate(&self) -> Result<(), ParamError> {
        for (field, value) in self.fields() {
            let reason = if !value.is_finite() {
                Some("must be finite")
            } else if field == "g" {
                (value < 0.0).then_some("must not be negative")
            } else {
                (value <= 0.0).then_some("must be positive")
            };
            if let Some(reason) = reason {
                return Err(ParamError {
                    field,
                    value,
                    reason,
                });
            }
        }
        Ok(())
    }

    /// Moment of inertia of one rod about its centre of mass, for the in-plane
    /// swing (solid cylinder about a transverse axis): `mr (3 r² + l²) / 12` (kg m²).
    pub fn rod_inertia_cm(&self) -> f64 {
        self.mr * (3.0 * self.r * self.r + self.l * self.l) / 12.0
    }

    /// Moment of inertia of one rod about its pivot: `J = mr (4 l² + 3 r²) / 12` (kg m²).
    pub fn rod_inertia_pivot(&self) -> f64 {
        self.mr * (4.0 * self.l * self.l + 3.0 * self.r * self.r) / 12.0
    }
}

/// A [`BrickRodParams`] field with a value outside its physical range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParamError {
    /// The name of the field, as in [`BrickRodParams`] (`"mb"`, `"l"`, ...).
    pub field: &'static str,
    /// The rejected value.
    pub value: f64,
    /// What the value must be, e.g. `"must be positive"`.
    pub reason: &'static str,
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "`{}` {}, got {}", self.field, self.reason, self.value)
    }
}

impl std::error::Error for ParamError {}
