//! The hand-written equations of motion of the brick-rod system, exactly as in
//! `brick-rod.md`:
//!
//! ```text
//! J = mr (4 l² + 3 r²) / 12
//!
//! M = | mb + 2 mr          (l mr/2) cos θ1    (l mr/2) cos θ2 |
//!     | (l mr/2) cos θ1    J                  0               |
//!     | (l mr/2) cos θ2    0                  J               |
//!
//! f = | (l mr/2)(sin θ1 θ̇1² + sin θ2 θ̇2²) + f1 cos θ1 + f2 cos θ2 |
//!     | (l/2)(f1 − mr g sin θ1)                                   |
//!     | (l/2)(f2 − mr g sin θ2)                                   |
//! ```
//!
//! The free functions [`mass_matrix`], [`forcing`] and [`mass_matrix_and_forcing`]
//! are what an engineer would code by hand (each sine and cosine computed once);
//! they are the baseline the benchmarks compare the generated code with.

use lagrangian::nalgebra::{Matrix3, Vector2, Vector3};

use super::BrickRodParams;
use lagrangian::runtime::System;

/// The hand-written brick-rod model (see the [module docs](self)).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HandWritten(pub BrickRodParams);

/// The mass matrix M(q).
#[inline]
pub fn mass_matrix(p: &BrickRodParams, q: &Vector3<f64>) -> Matrix3<f64> {
    let c = 0.5 * p.l * p.mr;
    let m12 = c * q[1].cos();
    let m13 = c * q[2].cos();
    let j = p.mr * (4.0 * p.l * p.l + 3.0 * p.r * p.r) * (1.0 / 12.0);
    #[rustfmt::skip]
    let m = Matrix3::new(
        p.mb + 2.0 * p.mr, m12, m13,
        m12,               j,   0.0,
        m13,               0.0, j,
    );
    m
}

/// The right-hand side f(q, q̇, u).
#[inline]
pub fn forcing(
    p: &BrickRodParams,
    q: &Vector3<f64>,
    v: &Vector3<f64>,
    u: &Vector2<f64>,
) -> Vector3<f64> {
    let (s1, c1) = q[1].sin_cos();
    let (s2, c2) = q[2].sin_cos();
    forcing_from_trig(p, s1, c1, s2, c2, v, u)
}

/// M(q) and f(q, q̇, u) together, sharing the sines and cosines.
#[inline]
pub fn mass_matrix_and_forcing(
    p: &BrickRodParams,
    q: &Vector3<f64>,
    v: &Vector3<f64>,
    u: &Vector2<f64>,
) -> (Matrix3<f64>, Vector3<f64>) {
    let (s1, c1) = q[1].sin_cos();
    let (s2, c2) = q[2].sin_cos();
    let c = 0.5 * p.l * p.mr;
    let j = p.mr * (4.0 * p.l * p.l + 3.0 * p.r * p.r) * (1.0 / 12.0);
    #[rustfmt::skip]
    let m = Matrix3::new(
        p.mb + 2.0 * p.mr, c * c1, c * c2,
        c * c1,            j,      0.0,
        c * c2,            0.0,    j,
    );
    (m, forcing_from_trig(p, s1, c1, s2, c2, v, u))
}

#[inline(always)]
fn forcing_from_trig(
    p: &BrickRodParams,
    s1: f64,
    c1: f64,
    s2: f64,
    c2: f64,
    v: &Vector3<f64>,
    u: &Vector2<f64>,
) -> Vector3<f64> {
    let half_l = 0.5 * p.l;
    let mrg = p.mr * p.g;
    let (w1, w2) = (v[1], v[2]);
    let (f1, f2) = (u[0], u[1]);
    Vector3::new(
        half_l * p.mr * (s1 * w1 * w1 + s2 * w2 * w2) + f1 * c1 + f2 * c2,
        half_l * (f1 - mrg * s1),
        half_l * (f2 - mrg * s2),
    )
}

impl System<3, 2> for HandWritten {
    const COORDINATES: [&'static str; 3] = super::COORDINATES;
    const INPUTS: [&'static str; 2] = super::INPUTS;

    fn mass_matrix(&self, _t: f64, q: &Vector3<f64>) -> Matrix3<f64> {
        mass_matrix(&self.0, q)
    }

    fn forcing(
        &self,
        _t: f64,
        q: &Vector3<f64>,
        v: &Vector3<f64>,
        u: &Vector2<f64>,
    ) -> Vector3<f64> {
        forcing(&self.0, q, v, u)
    }

    fn mass_matrix_and_forcing(
        &self,
        _t: f64,
        q: &Vector3<f64>,
        v: &Vector3<f64>,
        u: &Vector2<f64>,
    ) -> (Matrix3<f64>, Vector3<f64>) {
        mass_matrix_and_forcing(&self.0, q, v, u)
    }

    /// T = ½ q̇ᵀ M(q) q̇ (T is a quadratic form in q̇ with Hessian M).
    fn kinetic_energy(&self, _t: f64, q: &Vector3<f64>, v: &Vector3<f64>) -> f64 {
        0.5 * v.dot(&(mass_matrix(&self.0, q) * v))
    }

    /// V = −mr g (l/2)(cos θ1 + cos θ2), zero with the rods' centres level with
    /// the pivots.
    fn potential_energy(&self, _t: f64, q: &Vector3<f64>) -> f64 {
        let p = &self.0;
        -p.mr * p.g * 0.5 * p.l * (q[1].cos() + q[2].cos())
    }

    /// Q = [f1 cos θ1 + f2 cos θ2, f1 l/2, f2 l/2].
    fn generalized_forces(
        &self,
        _t: f64,
        q: &Vector3<f64>,
        _v: &Vector3<f64>,
        u: &Vector2<f64>,
    ) -> Vector3<f64> {
        let half_l = 0.5 * self.0.l;
        Vector3::new(
            u[0] * q[1].cos() + u[1] * q[2].cos(),
            u[0] * half_l,
            u[1] * half_l,
        )
    }

    /// p = ∂L/∂q̇ = M(q) q̇: V does not depend on q̇ and T = ½ q̇ᵀ M q̇.
    fn momenta(&self, _t: f64, q: &Vector3<f64>, v: &Vector3<f64>) -> Vector3<f64> {
        mass_matrix(&self.0, q) * v
    }
}
