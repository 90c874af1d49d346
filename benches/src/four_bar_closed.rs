//! The four-bar of `lagrangian_models::linkages::FourBar` written out by
//! hand in closed form: M, f, J and γ of the absolute-angle chain, solved
//! by the same Schur complement ([`solve_kkt`]) as the generated code, the
//! baseline of the constraint benchmark (`src/bin/constraints.rs`).
//!
//! With the centres g₁ = (a/2)e₁, g₂ = a e₁ + (b/2)e₂, g₃ = a e₁ + b e₂ +
//! (c/2)e₃ and bar inertias mL²/12: M_ii = m₁a²/3 + (m₂ + m₃)a², m₂b²/3 +
//! m₃b², m₃c²/3; M_ij = k_ij cos(θᵢ − θⱼ) with k₁₂ = (m₂/2 + m₃)ab,
//! k₁₃ = m₃ac/2, k₂₃ = m₃bc/2; fᵢ = Qᵢ − ∂V/∂θᵢ − Σⱼ k_ij sin(θᵢ − θⱼ) θ̇ⱼ²;
//! J = [[−a s₁, −b s₂, −c s₃], [a c₁, b c₂, c c₃]] and γ = −J̇ q̇ =
//! [Σ Lᵢ cᵢ θ̇ᵢ², Σ Lᵢ sᵢ θ̇ᵢ²].

use lagrangian::nalgebra::{Matrix2x3, Matrix3, Vector2, Vector3};
use lagrangian::runtime::MassMatrixError;
use lagrangian::runtime::constraint::{Motion, solve_kkt};
use lagrangian_models::linkages::FourBar;

/// The closed-form four-bar.
#[derive(Debug, Clone, Copy)]
pub struct FourBarClosed(pub FourBar);

impl FourBarClosed {
    /// q̈, λ and the reactions at (q, q̇) with crank torque `torque`.
    #[inline]
    pub fn motion(
        &self,
        q: &Vector3<f64>,
        v: &Vector3<f64>,
        torque: f64,
    ) -> Result<Motion<3, 2>, MassMatrixError> {
        let FourBar {
            a,
            b,
            c,
            d: _,
            m1,
            m2,
            m3,
            g,
        } = self.0;
        let (s1, c1) = q[0].sin_cos();
        let (s2, c2) = q[1].sin_cos();
        let (s3, c3) = q[2].sin_cos();
        // cos(θi − θj) and sin(θi − θj) from the angles' sines and cosines.
        let (c12, s12) = (c1 * c2 + s1 * s2, s1 * c2 - c1 * s2);
        let (c13, s13) = (c1 * c3 + s1 * s3, s1 * c3 - c1 * s3);
        let (c23, s23) = (c2 * c3 + s2 * s3, s2 * c3 - c2 * s3);
        let k12 = (0.5 * m2 + m3) * a * b;
        let k13 = 0.5 * m3 * a * c;
        let k23 = 0.5 * m3 * b * c;
        let (m12, m13, m23) = (k12 * c12, k13 * c13, k23 * c23);
        let m = Matrix3::new(
            m1 * a * a / 3.0 + (m2 + m3) * a * a,
            m12,
            m13,
            m12,
            m2 * b * b / 3.0 + m3 * b * b,
            m23,
            m13,
            m23,
            m3 * c * c / 3.0,
        );
        let (w1, w2, w3) = (v[0] * v[0], v[1] * v[1], v[2] * v[2]);
        let f = Vector3::new(
            torque - g * a * c1 * (0.5 * m1 + m2 + m3) - k12 * s12 * w2 - k13 * s13 * w3,
            -g * b * c2 * (0.5 * m2 + m3) + k12 * s12 * w1 - k23 * s23 * w3,
            -g * c * c3 * 0.5 * m3 + k13 * s13 * w1 + k23 * s23 * w2,
        );
        let j = Matrix2x3::new(-a * s1, -b * s2, -c * s3, a * c1, b * c2, c * c3);
        let gamma = Vector2::new(
            a * c1 * w1 + b * c2 * w2 + c * c3 * w3,
            a * s1 * w1 + b * s2 * w2 + c * s3 * w3,
        );
        solve_kkt(m, f, &j, &gamma)
    }
}
