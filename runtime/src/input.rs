//! Inputs u(t, q, q̇): the trait, closures, and the thrust profiles.

use nalgebra::SVector;

/// An input law: time and state in, u out.
///
/// Piecewise inputs list their switch times so that integrators land on them
/// exactly instead of stepping over a discontinuity.
pub trait Input<const N: usize, const M: usize> {
    /// The input u at time `t` and state (q, q̇).
    fn input(&self, t: f64, q: &SVector<f64, N>, v: &SVector<f64, N>) -> SVector<f64, M>;

    /// Times where the input may jump, ascending. Integrators stop exactly there.
    fn switch_times(&self) -> Vec<f64> {
        Vec::new()
    }
}

impl<F, const N: usize, const M: usize> Input<N, M> for F
where
    F: Fn(f64, &SVector<f64, N>, &SVector<f64, N>) -> SVector<f64, M>,
{
    fn input(&self, t: f64, q: &SVector<f64, N>, v: &SVector<f64, N>) -> SVector<f64, M> {
        self(t, q, v)
    }
}
