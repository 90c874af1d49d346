//! Explicit steps for firmware: `no_std`, no allocation, generic over the
//! scalar (`f64` or `f32`), so a controller can advance a generated system
//! (or predict with it) one step at a time, in the precision of its FPU.
//!
//! The runs of [`crate::integrate`] (adaptive steps, events, dense output,
//! sinks, error values with the time and state) need `std`; these steps are
//! the fixed-step methods alone, written against any acceleration function
//! `a(t, q, q̇)`: the inherent `accelerations` of a generated system (of
//! either scalar), or [`System::accelerations`] through [`rk4_system`].
//!
//! Tableau of [`rk4`]: Kutta's classic method (Hairer, Nørsett & Wanner,
//! *Solving Ordinary Differential Equations I*, Sect. II.1), the one of
//! `integrate::Method::Rk4`, applied to the first-order system
//! (q, q̇)' = (q̇, a(t, q, q̇)).

use nalgebra::{RealField, SVector};

use crate::{MassMatrixError, System};

/// One classic Runge–Kutta step of order 4 of q̈ = a(t, q, q̇) from
/// (`t`, `q`, `v`) over `h`: (q, q̇) at t + h, or the first error of `a`.
///
/// ```
/// # use lagrangian_runtime::step::rk4;
/// # use nalgebra::SVector;
/// // q̈ = −q from q = 1 at rest, 100 steps of 0.01 s, in f32.
/// let (mut q, mut v) = (SVector::<f32, 1>::new(1.0), SVector::<f32, 1>::zeros());
/// for i in 0..100 {
///     (q, v) = rk4(i as f32 * 0.01, 0.01, &q, &v, |_, q, _| Ok::<_, ()>(-q))?;
/// }
/// assert!((q[0] - 1f32.cos()).abs() < 1e-5);
/// # Ok::<(), ()>(())
/// ```
#[allow(clippy::type_complexity)]
pub fn rk4<T, const N: usize, E>(
    t: T,
    h: T,
    q: &SVector<T, N>,
    v: &SVector<T, N>,
    mut a: impl FnMut(T, &SVector<T, N>, &SVector<T, N>) -> Result<SVector<T, N>, E>,
) -> Result<(SVector<T, N>, SVector<T, N>), E>
where
    T: RealField + Copy,
{
    let half = nalgebra::convert::<f64, T>(0.5) * h;
    let sixth = h / nalgebra::convert::<f64, T>(6.0);
    let two = nalgebra::convert::<f64, T>(2.0);
    let t_mid = t + half;
    let (q1, v1) = (*q, *v);
    let a1 = a(t, &q1, &v1)?;
    let (q2, v2) = (q + v1 * half, v + a1 * half);
    let a2 = a(t_mid, &q2, &v2)?;
    let (q3, v3) = (q + v2 * half, v + a2 * half);
    let a3 = a(t_mid, &q3, &v3)?;
    let (q4, v4) = (q + v3 * h, v + a3 * h);
    let a4 = a(t + h, &q4, &v4)?;
    Ok((
        q + (v1 + (v2 + v3) * two + v4) * sixth,
        v + (a1 + (a2 + a3) * two + a4) * sixth,
    ))
}

/// One explicit Euler step (order 1) of q̈ = a(t, q, q̇): (q + h q̇, q̇ + h a),
/// the cheapest prediction (one evaluation).
#[allow(clippy::type_complexity)]
pub fn euler<T, const N: usize, E>(
    t: T,
    h: T,
    q: &SVector<T, N>,
    v: &SVector<T, N>,
    mut a: impl FnMut(T, &SVector<T, N>, &SVector<T, N>) -> Result<SVector<T, N>, E>,
) -> Result<(SVector<T, N>, SVector<T, N>), E>
where
    T: RealField + Copy,
{
    let acc = a(t, q, v)?;
    Ok((q + v * h, v + acc * h))
}

/// [`rk4`] of a [`System`] under a constant input `u`, through
/// [`System::accelerations`].
#[allow(clippy::type_complexity)]
pub fn rk4_system<S, const N: usize, const M: usize>(
    system: &S,
    t: f64,
    h: f64,
    q: &SVector<f64, N>,
    v: &SVector<f64, N>,
    u: &SVector<f64, M>,
) -> Result<(SVector<f64, N>, SVector<f64, N>), MassMatrixError>
where
    S: System<N, M> + ?Sized,
{
    rk4(t, h, q, v, |t, q, v| system.accelerations(t, q, v, u))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// On q̈ = −q one RK4 step is the degree-4 Taylor polynomial of the
    /// exact flow (RK4 is exact to order 4 on linear systems): from (1, 0),
    /// q = 1 − h²/2 + h⁴/24 and q̇ = −h + h³/6, to rounding.
    #[test]
    fn rk4_is_the_taylor_polynomial_on_the_oscillator() {
        for &h in &[0.5, 0.1, 0.013] {
            let (q, v) = rk4(
                0.0,
                h,
                &SVector::<f64, 1>::new(1.0),
                &SVector::<f64, 1>::zeros(),
                |_, q, _| Ok::<_, ()>(-q),
            )
            .unwrap();
            let (h2, h3, h4) = (h * h, h * h * h, h * h * h * h);
            assert!((q[0] - (1.0 - h2 / 2.0 + h4 / 24.0)).abs() < 4.0 * f64::EPSILON);
            assert!((v[0] - (-h + h3 / 6.0)).abs() < 4.0 * f64::EPSILON);
            let (qe, ve) = euler(
                0.0,
                h,
                &SVector::<f64, 1>::new(1.0),
                &SVector::<f64, 1>::zeros(),
                |_, q, _| Ok::<_, ()>(-q),
            )
            .unwrap();
            assert_eq!((qe[0], ve[0]), (1.0, -h));
        }
    }

    /// The time argument reaches the stages: q̈ = t from rest is integrated
    /// exactly (q = t³/6 is a cubic), including from t ≠ 0.
    #[test]
    fn rk4_passes_the_stage_times() {
        let (t0, h) = (0.75, 0.25);
        let q0 = SVector::<f64, 1>::new(t0 * t0 * t0 / 6.0);
        let v0 = SVector::<f64, 1>::new(t0 * t0 / 2.0);
        let (q, v) = rk4(t0, h, &q0, &v0, |t, _, _| {
            Ok::<_, ()>(SVector::<f64, 1>::new(t))
        })
        .unwrap();
        let t1: f64 = t0 + h;
        assert!((q[0] - t1.powi(3) / 6.0).abs() < 1e-15);
        assert!((v[0] - t1 * t1 / 2.0).abs() < 1e-15);
    }

    /// An error of the acceleration function is the step's error.
    #[test]
    fn rk4_returns_the_first_error() {
        let mut calls = 0;
        let r = rk4(
            0.0,
            0.1,
            &SVector::<f32, 2>::zeros(),
            &SVector::<f32, 2>::zeros(),
            |_, _, _| {
                calls += 1;
                if calls == 2 {
                    Err(calls)
                } else {
                    Ok(SVector::zeros())
                }
            },
        );
        assert_eq!(r, Err(2));
    }
}
