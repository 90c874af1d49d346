//! The hand-written side of a check: any [`System`], or two closures.

use nalgebra::{SMatrix, SVector};

use crate::System;

/// What the checker compares: M(t, q) and f(t, q, q̇, u) of a hand
/// derivation. Every [`System`] is one; [`equations`] makes one from two
/// closures.
pub trait Equations<const N: usize, const M: usize> {
    /// The mass matrix M(t, q).
    fn mass_matrix_at(&self, t: f64, q: &SVector<f64, N>) -> SMatrix<f64, N, N>;

    /// The forcing f(t, q, q̇, u).
    fn forcing_at(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        v: &SVector<f64, N>,
        u: &SVector<f64, M>,
    ) -> SVector<f64, N>;
}

impl<S, const N: usize, const M: usize> Equations<N, M> for S
where
    S: System<N, M> + ?Sized,
{
    fn mass_matrix_at(&self, t: f64, q: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        self.mass_matrix(t, q)
    }

    fn forcing_at(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        v: &SVector<f64, N>,
        u: &SVector<f64, M>,
    ) -> SVector<f64, N> {
        self.forcing(t, q, v, u)
    }
}

/// Hand-written M and f as two closures, from [`equations`].
#[derive(Debug, Clone, Copy)]
pub struct Closures<FM, FF> {
    mass: FM,
    forcing: FF,
}

/// Hand-written equations from `mass(t, q)` and `forcing(t, q, q̇, u)`.
pub fn equations<FM, FF, const N: usize, const M: usize>(mass: FM, forcing: FF) -> Closures<FM, FF>
where
    FM: Fn(f64, &SVector<f64, N>) -> SMatrix<f64, N, N>,
    FF: Fn(f64, &SVector<f64, N>, &SVector<f64, N>, &SVector<f64, M>) -> SVector<f64, N>,
{
    Closures { mass, forcing }
}

impl<FM, FF, const N: usize, const M: usize> Equations<N, M> for Closures<FM, FF>
where
    FM: Fn(f64, &SVector<f64, N>) -> SMatrix<f64, N, N>,
    FF: Fn(f64, &SVector<f64, N>, &SVector<f64, N>, &SVector<f64, M>) -> SVector<f64, N>,
{
    fn mass_matrix_at(&self, t: f64, q: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        (self.mass)(t, q)
    }

    fn forcing_at(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        v: &SVector<f64, N>,
        u: &SVector<f64, M>,
    ) -> SVector<f64, N> {
        (self.forcing)(t, q, v, u)
    }
}
