//! Projection of a state onto the constraints: q onto φ(t, q) = 0 by
//! Newton's method with the generated Jacobian and minimum-norm
//! corrections, then q̇ onto J q̇ + c = 0, also in minimum norm.
//!
//! Why projection and not coordinate partitioning: it needs no choice of
//! independent coordinates (which a four-bar must change near its toggle
//! points), keeps the integrator's state N-dimensional, and each
//! correction is the smallest that restores the constraints, so it moves
//! the state by no more than the integrator's error. The position
//! correction δq solves J δq = −[φ; 0]: it restores the holonomic
//! constraints and moves only along directions the velocity constraints
//! allow.

use nalgebra::SVector;

use super::{Constrained, min_norm};
use crate::MassMatrixError;

/// Settings of [`project`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Projection {
    /// Newton stops once max |φᵢ| ≤ this (absolute, in the units of φ).
    pub position_tolerance: f64,
    /// Most Newton iterations.
    pub max_iterations: u32,
}

impl Default for Projection {
    /// 1e-13 (a few hundred roundings of a coordinate of order 1) and 20
    /// iterations (Newton from an integrator's drift takes one or two).
    fn default() -> Self {
        Projection {
            position_tolerance: 1e-13,
            max_iterations: 20,
        }
    }
}

/// Why a projection failed, with the time and the state it started from.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ProjectionError {
    /// Newton did not bring max |φᵢ| under the tolerance.
    #[error(
        "the projection onto the constraints did not converge at t = {t} s: max |φ| = {residual:e} \
         after {iterations} iterations (tolerance {tolerance:e}; state {state:?})"
    )]
    NotConverged {
        /// Time.
        t: f64,
        /// The state before the projection, q then q̇.
        state: Vec<f64>,
        /// max |φᵢ| after the last iteration.
        residual: f64,
        /// Iterations done.
        iterations: u32,
        /// The tolerance.
        tolerance: f64,
    },
    /// J lost rank (a toggle point) or is not finite.
    #[error("the projection onto the constraints failed at t = {t} s: {source} (state {state:?})")]
    Jacobian {
        /// Time.
        t: f64,
        /// The state where J failed, q then q̇.
        state: Vec<f64>,
        /// What the factorization reported.
        source: MassMatrixError,
    },
}

/// A projected state and what the projection did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Projected<const N: usize> {
    /// q with φ(t, q) = 0.
    pub q: SVector<f64, N>,
    /// q̇ with J q̇ + c = 0.
    pub v: SVector<f64, N>,
    /// max |φᵢ| before the projection (the drift it removed).
    pub drift: f64,
    /// max |(J q̇ + c)ᵢ| before the projection.
    pub velocity_drift: f64,
    /// Newton iterations.
    pub iterations: u32,
}

/// max |xᵢ| over the first `rows` entries.
pub(super) fn max_abs<const C: usize>(x: &SVector<f64, C>, rows: usize) -> f64 {
    x.iter().take(rows).fold(0.0, |m, a| m.max(a.abs()))
}

/// Projects (q, q̇) at time t onto the constraints of `system`.
pub fn project<S, const N: usize, const M: usize, const C: usize>(
    system: &S,
    t: f64,
    q: &SVector<f64, N>,
    v: &SVector<f64, N>,
    settings: &Projection,
) -> Result<Projected<N>, ProjectionError>
where
    S: Constrained<N, M, C> + ?Sized,
{
    let h = S::HOLONOMIC;
    let state = || q.iter().chain(v.iter()).copied().collect::<Vec<f64>>();
    let jacobian_error = |source| ProjectionError::Jacobian {
        t,
        state: state(),
        source,
    };
    let mut qn = *q;
    let mut phi = system.constraint_residual(t, &qn);
    let drift = max_abs(&phi, h);
    let mut residual = drift;
    let mut iterations = 0;
    while residual > settings.position_tolerance || residual.is_nan() {
        if iterations == settings.max_iterations || !residual.is_finite() {
            return Err(ProjectionError::NotConverged {
                t,
                state: state(),
                residual,
                iterations,
                tolerance: settings.position_tolerance,
            });
        }
        let j = system.constraint_jacobian(t, &qn);
        let mut r = -phi;
        for k in h..C {
            r[k] = 0.0;
        }
        qn += min_norm(&j, &r, 0.0).map_err(jacobian_error)?;
        iterations += 1;
        phi = system.constraint_residual(t, &qn);
        residual = max_abs(&phi, h);
    }
    let j = system.constraint_jacobian(t, &qn);
    let w = j * v + system.constraint_bias(t, &qn);
    let velocity_drift = max_abs(&w, C);
    let vn = v + min_norm(&j, &(-w), 0.0).map_err(jacobian_error)?;
    Ok(Projected {
        q: qn,
        v: vn,
        drift,
        velocity_drift,
        iterations,
    })
}
