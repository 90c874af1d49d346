//! A constrained system as a [`System`] whose accelerations are the
//! constrained ones, so every integrator of [`crate::integrate`] runs it
//! unchanged.

use nalgebra::{SMatrix, SVector};

use super::Constrained;
use crate::{Jacobians, MassMatrixError, System};

/// `system` with its accelerations from [`Constrained::constrained_motion`].
///
/// Everything else (M, f, energies, forces, momenta) is the underlying
/// system's, but for the forces the integrators integrate into the work W
/// ([`System::accelerations_and_forces`]): where the constraints are not
/// [`WORKLESS`](Constrained::WORKLESS) (c = [φ_t; b] may be nonzero: a
/// driven constraint), the reaction forces Q_c = −Jᵀ λ are added to Q, so W
/// is the work of the generalized forces and of the constraint forces, and
/// the energy balance E − E₀ − W of a run closes; for workless ones Q alone
/// (their Q_c · q̇ = λ · c is zero). Its [`System::jacobians`] are the unconstrained system's finite
/// differences of f and M, not of the constrained accelerations: an
/// implicit integrator that needs them (Radau IIA) converges more slowly on
/// it, the explicit ones do not read them.
#[derive(Debug)]
pub struct ConstrainedSystem<'a, S: ?Sized, const C: usize> {
    /// The constrained system.
    pub system: &'a S,
}

impl<'a, S: ?Sized, const C: usize> ConstrainedSystem<'a, S, C> {
    /// Wraps `system`.
    pub fn new(system: &'a S) -> Self {
        ConstrainedSystem { system }
    }
}

impl<S, const N: usize, const M: usize, const C: usize> System<N, M> for ConstrainedSystem<'_, S, C>
where
    S: Constrained<N, M, C> + ?Sized,
{
    const COORDINATES: [&'static str; N] = S::COORDINATES;
    const INPUTS: [&'static str; M] = S::INPUTS;

    fn mass_matrix(&self, t: f64, q: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        self.system.mass_matrix(t, q)
    }

    fn forcing(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        v: &SVector<f64, N>,
        u: &SVector<f64, M>,
    ) -> SVector<f64, N> {
        self.system.forcing(t, q, v, u)
    }

    fn mass_matrix_and_forcing(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        v: &SVector<f64, N>,
        u: &SVector<f64, M>,
    ) -> (SMatrix<f64, N, N>, SVector<f64, N>) {
        self.system.mass_matrix_and_forcing(t, q, v, u)
    }

    fn kinetic_energy(&self, t: f64, q: &SVector<f64, N>, v: &SVector<f64, N>) -> f64 {
        self.system.kinetic_energy(t, q, v)
    }

    fn potential_energy(&self, t: f64, q: &SVector<f64, N>) -> f64 {
        self.system.potential_energy(t, q)
    }

    fn generalized_forces(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        v: &SVector<f64, N>,
        u: &SVector<f64, M>,
    ) -> SVector<f64, N> {
        self.system.generalized_forces(t, q, v, u)
    }

    fn momenta(&self, t: f64, q: &SVector<f64, N>, v: &SVector<f64, N>) -> SVector<f64, N> {
        self.system.momenta(t, q, v)
    }

    /// The constrained accelerations; an error, never NaN, when M is not
    /// positive definite, a value is not finite, or J lost rank.
    fn accelerations(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        v: &SVector<f64, N>,
        u: &SVector<f64, M>,
    ) -> Result<SVector<f64, N>, MassMatrixError> {
        self.system
            .constrained_motion(t, q, v, u)
            .map(|m| m.accelerations)
    }

    /// q̈ and the forces whose power the integrators integrate into W: Q,
    /// plus Q_c = −Jᵀ λ unless the constraints are
    /// [`WORKLESS`](Constrained::WORKLESS).
    fn accelerations_and_forces(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        v: &SVector<f64, N>,
        u: &SVector<f64, M>,
    ) -> Result<(SVector<f64, N>, SVector<f64, N>), MassMatrixError> {
        let motion = self.system.constrained_motion(t, q, v, u)?;
        let forces = self.system.generalized_forces(t, q, v, u);
        if S::WORKLESS {
            Ok((motion.accelerations, forces))
        } else {
            Ok((motion.accelerations, forces + motion.reactions))
        }
    }

    fn jacobians(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        v: &SVector<f64, N>,
        u: &SVector<f64, M>,
    ) -> Jacobians<N, M> {
        self.system.jacobians(t, q, v, u)
    }
}
