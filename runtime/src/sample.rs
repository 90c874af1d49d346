//! One point of a solution, as integrators hand it out.

use nalgebra::SVector;

/// The state of a system at time `t`, with the work done on it so far.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample<const N: usize> {
    /// Time.
    pub t: f64,
    /// Generalized coordinates q.
    pub q: SVector<f64, N>,
    /// Generalized velocities q̇.
    pub v: SVector<f64, N>,
    /// Work of the generalized forces since the start, ∫ Q·q̇ dt, integrated with the state.
    pub work: f64,
}
