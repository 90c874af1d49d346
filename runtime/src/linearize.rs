//! Linearization about any point (q0, q̇0, u0), not only an equilibrium, from
//! the Jacobians of [`System::jacobians`].
//!
//! Differentiating M(q) q̈ = f(q, q̇, u) at (q0, q̇0, u0) with q̈0 = M0⁻¹ f0 gives
//!
//! ```text
//! M0 δq̈ + Σ_k (∂M/∂q_k) q̈0 δq_k = ∂f/∂q δq + ∂f/∂q̇ δq̇ + ∂f/∂u δu,
//! ```
//!
//! so for x = (δq, δq̇)
//!
//! ```text
//! A = | 0                                   I            |
//!     | M0⁻¹ (∂f/∂q − Σ_k (∂M/∂q_k) q̈0 e_kᵀ)   M0⁻¹ ∂f/∂q̇ |,
//! B = | 0 ; M0⁻¹ ∂f/∂u |.
//! ```
//!
//! `#[lagrangian]` systems provide symbolic Jacobians; any other [`System`]
//! falls back on [`finite_difference_jacobians`].

use nalgebra::{DMatrix, SVector};

use crate::System;
use crate::modal::{ModalError, StateSpace};
// Defined beside `System::jacobians`, whose default it is.
pub use crate::system::finite_difference_jacobians;

/// The state-space matrices ẋ = A x + B u of `system` about (q0, q̇0, u0) at
/// time `t`, for x = (δq, δq̇), from [`System::jacobians`].
///
/// Errors when M(q0) or the Jacobians are not finite, or M(q0) is not
/// positive definite.
pub fn linearize<S, const N: usize, const M: usize>(
    system: &S,
    t: f64,
    q0: &SVector<f64, N>,
    v0: &SVector<f64, N>,
    u0: &SVector<f64, M>,
) -> Result<StateSpace, ModalError>
where
    S: System<N, M> + ?Sized,
{
    let (mass, f0) = system.mass_matrix_and_forcing(t, q0, v0, u0);
    let j = system.jacobians(t, q0, v0, u0);
    let finite = |s: &[f64]| s.iter().all(|x| x.is_finite());
    for (what, ok) in [
        (
            "mass matrix",
            finite(mass.as_slice()) && finite(f0.as_slice()),
        ),
        ("∂f/∂q", finite(j.forcing_q.as_slice())),
        ("∂f/∂q̇", finite(j.forcing_v.as_slice())),
        ("∂f/∂u", finite(j.forcing_u.as_slice())),
        ("∂M/∂q", j.mass_q.iter().all(|m| finite(m.as_slice()))),
    ] {
        if !ok {
            return Err(ModalError::NonFinite { what });
        }
    }
    let chol =
        nalgebra::Cholesky::new(mass).ok_or_else(|| ModalError::MassNotPositiveDefinite {
            mass: format!("{:?}", mass.transpose().as_slice()),
        })?;
    let qdd0 = chol.solve(&f0);
    let mut stiffness = j.forcing_q;
    for (k, dm) in j.mass_q.iter().enumerate() {
        let col = stiffness.column(k) - dm * qdd0;
        stiffness.set_column(k, &col);
    }
    let aq = chol.solve(&stiffness);
    let av = chol.solve(&j.forcing_v);
    let bu = chol.solve(&j.forcing_u);
    let mut a = DMatrix::zeros(2 * N, 2 * N);
    let mut b = DMatrix::zeros(2 * N, M);
    for i in 0..N {
        a[(i, N + i)] = 1.0;
        for k in 0..N {
            a[(N + i, k)] = aq[(i, k)];
            a[(N + i, N + k)] = av[(i, k)];
        }
        for k in 0..M {
            b[(N + i, k)] = bu[(i, k)];
        }
    }
    Ok(StateSpace { a, b })
}
