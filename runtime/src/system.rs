//! The contract between generated code and the runtime.
//!
//! Every `#[lagrangian]` struct implements [`System`]; everything else in this
//! crate (integrators, inputs, trajectories, checks) is written against it, so
//! any generated system can be simulated without glue code. Hand-written and
//! independent reference models implement it too.

use nalgebra::{SMatrix, SVector};

/// Why the accelerations q̈ could not be computed from M(q) q̈ = f.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum MassMatrixError {
    /// The mass matrix is singular or indefinite, so its Cholesky factorization failed.
    #[error("mass matrix is not positive definite")]
    NotPositiveDefinite,
    /// The mass matrix or the forcing contains NaN or an infinity.
    #[error("mass matrix or forcing is not finite")]
    NonFinite,
}

/// A mechanical system with `N` generalized coordinates and `M` inputs,
/// written as M(t, q) q̈ = f(t, q, q̇, u).
///
/// `q` are the coordinates, `v` = q̇ the generalized velocities, `u` the inputs.
pub trait System<const N: usize, const M: usize> {
    /// Names of the generalized coordinates, in declaration order.
    const COORDINATES: [&'static str; N];
    /// Names of the inputs, in declaration order.
    const INPUTS: [&'static str; M];

    /// The mass matrix M = ∂²L/∂q̇∂q̇ (symmetric).
    fn mass_matrix(&self, t: f64, q: &SVector<f64, N>) -> SMatrix<f64, N, N>;

    /// The right-hand side f with M q̈ = f.
    fn forcing(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        v: &SVector<f64, N>,
        u: &SVector<f64, M>,
    ) -> SVector<f64, N>;

    /// M and f together; generated systems share subexpressions between the two.
    fn mass_matrix_and_forcing(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        v: &SVector<f64, N>,
        u: &SVector<f64, M>,
    ) -> (SMatrix<f64, N, N>, SVector<f64, N>) {
        (self.mass_matrix(t, q), self.forcing(t, q, v, u))
    }

    /// Kinetic energy T.
    fn kinetic_energy(&self, t: f64, q: &SVector<f64, N>, v: &SVector<f64, N>) -> f64;

    /// Potential energy V.
    fn potential_energy(&self, t: f64, q: &SVector<f64, N>) -> f64;

    /// Generalized (non-conservative) forces Q, so that the input power is Q·q̇.
    fn generalized_forces(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        v: &SVector<f64, N>,
        u: &SVector<f64, M>,
    ) -> SVector<f64, N>;

    /// Generalized momenta p = ∂L/∂q̇.
    fn momenta(&self, t: f64, q: &SVector<f64, N>, v: &SVector<f64, N>) -> SVector<f64, N>;

    /// The accelerations q̈ = M⁻¹ f, by Cholesky factorization.
    ///
    /// Returns an error, never NaN, when M is not positive definite or M, f are
    /// not finite.
    fn accelerations(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        v: &SVector<f64, N>,
        u: &SVector<f64, M>,
    ) -> Result<SVector<f64, N>, MassMatrixError> {
        let (m, f) = self.mass_matrix_and_forcing(t, q, v, u);
        solve_spd(m, f)
    }

    /// The Jacobians ∂f/∂q, ∂f/∂q̇, ∂f/∂u and ∂M/∂q_k at (t, q, q̇, u).
    ///
    /// The default takes central finite differences
    /// ([`crate::linearize::finite_difference_jacobians`]); `#[lagrangian]`
    /// systems override it with symbolically derived Jacobians.
    fn jacobians(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        v: &SVector<f64, N>,
        u: &SVector<f64, M>,
    ) -> Jacobians<N, M> {
        crate::linearize::finite_difference_jacobians(
            self,
            t,
            q,
            v,
            u,
            crate::modal::DEFAULT_RELATIVE_STEP,
        )
    }
}

/// The Jacobians of M(t, q) q̈ = f(t, q, q̇, u) at one point.
#[derive(Debug, Clone, PartialEq)]
pub struct Jacobians<const N: usize, const M: usize> {
    /// ∂f/∂q: entry (i, k) is ∂fᵢ/∂q_k.
    pub forcing_q: SMatrix<f64, N, N>,
    /// ∂f/∂q̇: entry (i, k) is ∂fᵢ/∂q̇_k.
    pub forcing_v: SMatrix<f64, N, N>,
    /// ∂f/∂u: entry (i, k) is ∂fᵢ/∂u_k.
    pub forcing_u: SMatrix<f64, N, M>,
    /// ∂M/∂q_k for k = 0..N.
    pub mass_q: [SMatrix<f64, N, N>; N],
}

/// Solves M a = f for a symmetric positive definite M.
///
/// Errors when M or f is not finite or M is not positive definite.
pub fn solve_spd<const N: usize>(
    m: SMatrix<f64, N, N>,
    f: SVector<f64, N>,
) -> Result<SVector<f64, N>, MassMatrixError> {
    if !m.iter().chain(f.iter()).all(|x| x.is_finite()) {
        return Err(MassMatrixError::NonFinite);
    }
    let chol = nalgebra::Cholesky::new(m).ok_or(MassMatrixError::NotPositiveDefinite)?;
    let a = chol.solve(&f);
    if a.iter().all(|x| x.is_finite()) {
        Ok(a)
    } else {
        Err(MassMatrixError::NotPositiveDefinite)
    }
}
