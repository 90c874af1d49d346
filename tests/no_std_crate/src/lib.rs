//! A firmware-style crate: `#![no_std]`, no allocator, a generated system
//! and one explicit step.
#![no_std]

use lagrangian::lagrangian;
use lagrangian::nalgebra::{SMatrix, SVector};
use lagrangian::runtime::{MassMatrixError, System, step};

/// A cart-pole with a pushing force, over trigonometric functions, a square
/// root and powers, so every kind of math call is generated.
#[lagrangian(
    coordinates(x, theta),
    inputs(force),
    let bob = [x + l * theta.sin(), -l * theta.cos()],
    kinetic = 0.5 * mc * dt(x).powi(2) + 0.5 * mp * dt(bob).norm_squared(),
    potential = mp * g * bob[1] + 0.5 * k * (x.powi(2) + 1.0).sqrt() * x.powi(4),
    power = force * dt(x),
)]
pub struct CartPole {
    /// Cart mass.
    pub mc: f64,
    /// Tip mass.
    pub mp: f64,
    /// Pole length.
    pub l: f64,
    /// Gravity.
    pub g: f64,
    /// A stiff rail spring.
    pub k: f64,
}

/// The same cart-pole in single precision, for an f32 FPU: the inherent
/// methods alone (the runtime's `System` is f64).
#[lagrangian(
    coordinates(x, theta),
    inputs(force),
    let bob = [x + l * theta.sin(), -l * theta.cos()],
    kinetic = 0.5 * mc * dt(x).powi(2) + 0.5 * mp * dt(bob).norm_squared(),
    potential = mp * g * bob[1] + 0.5 * k * (x.powi(2) + 1.0).sqrt() * x.powi(4),
    power = force * dt(x),
    scalar = f32,
)]
pub struct CartPole32 {
    /// Cart mass.
    pub mc: f32,
    /// Tip mass.
    pub mp: f32,
    /// Pole length.
    pub l: f32,
    /// Gravity.
    pub g: f32,
    /// A stiff rail spring.
    pub k: f32,
}

/// The f32 system.
pub const CART_POLE_32: CartPole32 = CartPole32 {
    mc: 1.0,
    mp: 0.3,
    l: 0.8,
    g: 9.81,
    k: 2.0,
};

/// One f32 RK4 step of the f32 system under a constant push.
#[allow(clippy::type_complexity)]
pub fn rk4_32(
    t: f32,
    h: f32,
    q: &SVector<f32, 2>,
    v: &SVector<f32, 2>,
    u: f32,
) -> Result<(SVector<f32, 2>, SVector<f32, 2>), MassMatrixError> {
    let u = SVector::<f32, 1>::new(u);
    step::rk4(t, h, q, v, |t, q, v| {
        CART_POLE_32.accelerations(t, q, v, &u)
    })
}

/// The system a controller holds.
pub const CART_POLE: CartPole = CartPole {
    mc: 1.0,
    mp: 0.3,
    l: 0.8,
    g: 9.81,
    k: 2.0,
};

/// M(q) of the generated code.
pub fn mass(q: &SVector<f64, 2>) -> SMatrix<f64, 2, 2> {
    CART_POLE.mass_matrix(0.0, q)
}

/// f(q, q̇, u).
pub fn forcing(q: &SVector<f64, 2>, v: &SVector<f64, 2>, u: f64) -> SVector<f64, 2> {
    CART_POLE.forcing(0.0, q, v, &SVector::<f64, 1>::new(u))
}

/// q̈ through the written-out solve.
pub fn accelerations(
    q: &SVector<f64, 2>,
    v: &SVector<f64, 2>,
    u: f64,
) -> Result<SVector<f64, 2>, MassMatrixError> {
    CART_POLE.accelerations(0.0, q, v, &SVector::<f64, 1>::new(u))
}

/// One RK4 step of the `System` under a constant push.
#[allow(clippy::type_complexity)]
pub fn rk4(
    t: f64,
    h: f64,
    q: &SVector<f64, 2>,
    v: &SVector<f64, 2>,
    u: f64,
) -> Result<(SVector<f64, 2>, SVector<f64, 2>), MassMatrixError> {
    step::rk4_system(&CART_POLE, t, h, q, v, &SVector::<f64, 1>::new(u))
}

/// The total energy, through the `System` trait.
pub fn energy(q: &SVector<f64, 2>, v: &SVector<f64, 2>) -> f64 {
    System::kinetic_energy(&CART_POLE, 0.0, q, v) + System::potential_energy(&CART_POLE, 0.0, q)
}

/// The generated code, through libm, against the cart-pole's closed form:
/// M = [[mc + mp, mp l cos θ], [mp l cos θ, mp l²]], f = (u + mp l sin θ θ̇²
/// − V′(x), −mp g l sin θ) with V′ of the rail spring ½ k √(x² + 1) x⁴.
/// The test harness links std; the library itself does not.
#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;

    /// Relative error of two equal values in different operation orders:
    /// a few ulps of the largest term.
    const TOLERANCE: f64 = 1e-13;

    fn close(a: f64, b: f64, scale: f64) {
        assert!((a - b).abs() <= TOLERANCE * scale.max(1.0), "{a} vs {b}");
    }

    #[test]
    fn matches_the_closed_form() {
        let CartPole { mc, mp, l, g, k } = CART_POLE;
        for i in 0..50 {
            let s = f64::from(i);
            let (x, th) = (0.37 * s - 9.0, 0.71 * s - 17.0);
            let (xd, thd, u) = (0.3 * s.cos(), 2.0 * (0.4 * s).sin(), 5.0 - 0.2 * s);
            let q = SVector::<f64, 2>::new(x, th);
            let v = SVector::<f64, 2>::new(xd, thd);
            let m = mass(&q);
            let c = mp * l * th.cos();
            close(m[(0, 0)], mc + mp, 1.0);
            close(m[(0, 1)], c, 1.0);
            close(m[(1, 0)], c, 1.0);
            close(m[(1, 1)], mp * l * l, 1.0);
            let r = (x * x + 1.0).sqrt();
            let dv = 0.5 * k * (x / r * x.powi(4) + r * 4.0 * x.powi(3));
            let f = forcing(&q, &v, u);
            let expected = [
                u + mp * l * th.sin() * thd * thd - dv,
                -mp * g * l * th.sin(),
            ];
            close(f[0], expected[0], dv.abs() + u.abs());
            close(f[1], expected[1], mp * g * l);
            let a = accelerations(&q, &v, u).unwrap();
            let residual = m * a - f;
            close(residual.norm(), 0.0, f.norm());
        }
    }

    /// The f32 system against the f64 one at the same (f32) inputs: M and f
    /// to a few f32 ulps of their scale (1e-6 relative), q̈ to κ(M)·1e-6
    /// (κ below 20 here), and 100 f32 RK4 steps against 100 f64 ones.
    #[test]
    fn f32_agrees_with_f64() {
        let wide = |x: &SVector<f32, 2>| x.map(f64::from);
        for i in 0..50 {
            let s = i as f32;
            let q = SVector::<f32, 2>::new(0.05 * s - 1.2, 0.31 * s - 7.0);
            let v = SVector::<f32, 2>::new(0.5 - 0.02 * s, 1.5 - 0.06 * s);
            let u = 3.0 - 0.1 * s;
            let (m32, f32v) =
                CART_POLE_32.mass_matrix_and_forcing(0.0, &q, &v, &SVector::<f32, 1>::new(u));
            let (m64, f64v) = (mass(&wide(&q)), forcing(&wide(&q), &wide(&v), u.into()));
            assert!((m32.map(f64::from) - m64).norm() <= 1e-6 * m64.norm());
            assert!((wide(&f32v) - f64v).norm() <= 1e-6 * f64v.norm().max(1.0));
            let a32 = CART_POLE_32
                .accelerations(0.0, &q, &v, &SVector::<f32, 1>::new(u))
                .unwrap();
            let a64 = accelerations(&wide(&q), &wide(&v), u.into()).unwrap();
            assert!(
                (wide(&a32) - a64).norm() <= 2e-5 * a64.norm().max(1.0),
                "{a32} {a64}"
            );
        }
        let (mut q32, mut v32) = (SVector::<f32, 2>::new(0.1, 2.5), SVector::<f32, 2>::zeros());
        let (mut q64, mut v64) = (wide(&q32), wide(&v32));
        for i in 0..100 {
            (q32, v32) = rk4_32(i as f32 * 1e-2, 1e-2, &q32, &v32, 1.0).unwrap();
            (q64, v64) = rk4(f64::from(i) * 1e-2, 1e-2, &q64, &v64, 1.0).unwrap();
        }
        let err = (wide(&q32) - q64).norm() / q64.norm();
        std::println!("f32 RK4 after 1 s: relative error of q {err:e}");
        assert!(err < 1e-4, "{err:e}");
        let _ = v64;
    }

    /// 2,000 RK4 steps of 1 ms without a push keep the energy: RK4's error
    /// is O(h⁴) per unit time, about 1e-12 of E here; the bound is 1e-9 of E.
    #[test]
    fn rk4_keeps_the_energy() {
        let (mut q, mut v) = (
            SVector::<f64, 2>::new(0.1, 2.5),
            SVector::<f64, 2>::new(0.0, 0.0),
        );
        let e0 = energy(&q, &v);
        let h = 1e-3;
        for i in 0..2000 {
            (q, v) = rk4(f64::from(i) * h, h, &q, &v, 0.0).unwrap();
        }
        let drift = (energy(&q, &v) - e0).abs();
        std::println!("energy drift {drift:e} of {e0}");
        assert!(drift < 1e-9 * e0.abs(), "drift {drift:e}");
        assert!(
            q.iter().all(|x| x.is_finite()) && (q[1] - 2.5).abs() > 1e-3,
            "it moved"
        );
    }
}
