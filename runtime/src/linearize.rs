//! Linearization about any point (q0, q̇0, u0), at rest or moving, from the
//! Jacobians of [`System::jacobians`]: one [`Linearization`] holding the
//! second-order form that modal analysis reads ([`crate::modal`]) and the
//! state-space form that control design reads ([`crate::lqr`]).
//!
//! Differentiating M(q) q̈ = f(q, q̇, u) at (q0, q̇0, u0) with q̈0 = M0⁻¹ f0 gives
//!
//! ```text
//! M0 δq̈ + C δq̇ + K δq = B δu,
//! K = −∂f/∂q + Σ_k (∂M/∂q_k) q̈0 e_kᵀ,   C = −∂f/∂q̇,   B = ∂f/∂u,
//! ```
//!
//! (at an equilibrium f0 = 0, so q̈0 = 0 and K = −∂f/∂q), and for
//! x = (δq, δq̇)
//!
//! ```text
//! ẋ = A x + B_x δu,   A = | 0        I       |,   B_x = | 0       |
//!                         | −M0⁻¹ K  −M0⁻¹ C |          | M0⁻¹ B  |.
//! ```
//!
//! `#[lagrangian]` systems declared with `jacobians` provide symbolic
//! Jacobians; any other [`System`] falls back on
//! [`finite_difference_jacobians`] with the
//! [`DEFAULT_RELATIVE_STEP`](crate::modal::DEFAULT_RELATIVE_STEP), and
//! [`linearize_with_step`] takes finite differences with a step of choice.
//!
//! ```
//! use lagrangian_runtime::linearize::linearize;
//! use lagrangian_runtime::modal::ModeKind;
//! use lagrangian_runtime::System;
//! use nalgebra::{SMatrix, SVector};
//!
//! /// A unit mass on a spring of stiffness 4 (ω = 2) with a force input.
//! struct Spring;
//! impl System<1, 1> for Spring {
//!     const COORDINATES: [&'static str; 1] = ["x"];
//!     const INPUTS: [&'static str; 1] = ["f"];
//!     fn mass_matrix(&self, _: f64, _: &SVector<f64, 1>) -> SMatrix<f64, 1, 1> {
//!         SMatrix::identity()
//!     }
//!     fn forcing(&self, _: f64, q: &SVector<f64, 1>, _: &SVector<f64, 1>, u: &SVector<f64, 1>) -> SVector<f64, 1> {
//!         u - q * 4.0
//!     }
//!     fn kinetic_energy(&self, _: f64, _: &SVector<f64, 1>, v: &SVector<f64, 1>) -> f64 { 0.5 * v[0] * v[0] }
//!     fn potential_energy(&self, _: f64, q: &SVector<f64, 1>) -> f64 { 2.0 * q[0] * q[0] }
//!     fn generalized_forces(&self, _: f64, _: &SVector<f64, 1>, _: &SVector<f64, 1>, u: &SVector<f64, 1>) -> SVector<f64, 1> { *u }
//!     fn momenta(&self, _: f64, _: &SVector<f64, 1>, v: &SVector<f64, 1>) -> SVector<f64, 1> { *v }
//! }
//!
//! let z = SVector::zeros();
//! let lin = linearize(&Spring, 0.0, &z, &z, &z)?;
//! // The second-order form and the modes on it,
//! assert_eq!(lin.stiffness[(0, 0)], 4.0);
//! let modes = lin.modes()?;
//! assert_eq!(modes.modes[0].kind, ModeKind::Oscillatory);
//! assert!((modes.modes[0].omega - 2.0).abs() < 1e-12);
//! // and the state-space form of the same linearization.
//! assert_eq!(lin.a.as_slice(), [0.0, -4.0, 1.0, 0.0]); // column-major
//! assert_eq!(lin.b.as_slice(), [0.0, 1.0]);
//! # Ok::<(), lagrangian_runtime::linearize::ModalError>(())
//! ```

use nalgebra::{DMatrix, SMatrix, SVector};

use crate::{Jacobians, System};

/// Why a linearization (and the modal analysis on it) failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModalError {
    /// M(q0) is not symmetric positive definite.
    #[error("mass matrix at the linearization point is not positive definite: {mass}")]
    MassNotPositiveDefinite {
        /// The offending mass matrix, row-major.
        mass: String,
    },
    /// M0, K, C or B contains NaN or an infinity.
    #[error("linearization is not finite ({what} contains NaN or infinity)")]
    NonFinite {
        /// Which matrix.
        what: &'static str,
    },
}
// Defined beside `System::jacobians`, whose default it is.
pub use crate::system::finite_difference_jacobians;

/// The linear model of a system about (q0, q̇0, u0) at time `t`, in the
/// second-order form M0 δq̈ + C δq̇ + K δq = B δu and the state-space form
/// ẋ = A x + B_x δu with x = (q − q0, q̇ − q̇0) (see the
/// [module documentation](self)).
#[derive(Debug, Clone, PartialEq)]
pub struct Linearization<const N: usize, const M: usize> {
    /// Time of the linearization.
    pub t: f64,
    /// Coordinates of the linearization point.
    pub q0: SVector<f64, N>,
    /// Velocities of the linearization point.
    pub v0: SVector<f64, N>,
    /// Inputs at the linearization point.
    pub u0: SVector<f64, M>,
    /// M0 = M(q0), symmetric positive definite.
    pub mass: SMatrix<f64, N, N>,
    /// K = −∂f/∂q + Σ_k (∂M/∂q_k) q̈0 e_kᵀ; −∂f/∂q at an equilibrium.
    pub stiffness: SMatrix<f64, N, N>,
    /// C = −∂f/∂q̇.
    pub damping: SMatrix<f64, N, N>,
    /// B = ∂f/∂u: generalized force per unit input.
    pub input: SMatrix<f64, N, M>,
    /// f0 = f(q0, q̇0, u0); zero at an equilibrium.
    pub residual: SVector<f64, N>,
    /// q̈0 = M0⁻¹ f0, the acceleration at the point.
    pub acceleration: SVector<f64, N>,
    /// A = [[0, I], [−M0⁻¹ K, −M0⁻¹ C]], 2N × 2N.
    pub a: DMatrix<f64>,
    /// `B_x = [[0], [M0⁻¹ B]]`, 2N × M.
    pub b: DMatrix<f64>,
}

/// Linearizes `system` at time `t` about (q0, q̇0, u0) from
/// [`System::jacobians`]: symbolic for a `#[lagrangian]` system declared
/// with `jacobians`, central differences otherwise.
///
/// Errors when M(q0), f0 or the Jacobians are not finite, or M(q0) is not
/// positive definite.
pub fn linearize<S, const N: usize, const M: usize>(
    system: &S,
    t: f64,
    q0: &SVector<f64, N>,
    v0: &SVector<f64, N>,
    u0: &SVector<f64, M>,
) -> Result<Linearization<N, M>, ModalError>
where
    S: System<N, M> + ?Sized,
{
    from_jacobians(system, t, q0, v0, u0, system.jacobians(t, q0, v0, u0))
}

/// [`linearize`] with the Jacobians always taken by central differences of
/// component step `relative_step · max(1, |x_i|)`, whatever the system
/// provides.
pub fn linearize_with_step<S, const N: usize, const M: usize>(
    system: &S,
    t: f64,
    q0: &SVector<f64, N>,
    v0: &SVector<f64, N>,
    u0: &SVector<f64, M>,
    relative_step: f64,
) -> Result<Linearization<N, M>, ModalError>
where
    S: System<N, M> + ?Sized,
{
    let j = finite_difference_jacobians(system, t, q0, v0, u0, relative_step);
    from_jacobians(system, t, q0, v0, u0, j)
}

fn from_jacobians<S, const N: usize, const M: usize>(
    system: &S,
    t: f64,
    q0: &SVector<f64, N>,
    v0: &SVector<f64, N>,
    u0: &SVector<f64, M>,
    j: Jacobians<N, M>,
) -> Result<Linearization<N, M>, ModalError>
where
    S: System<N, M> + ?Sized,
{
    let (mass, residual) = system.mass_matrix_and_forcing(t, q0, v0, u0);
    let finite = |s: &[f64]| s.iter().all(|x| x.is_finite());
    for (what, ok) in [
        ("mass matrix", finite(mass.as_slice())),
        ("f", finite(residual.as_slice())),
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
    let acceleration = chol.solve(&residual);
    let mut stiffness = -j.forcing_q;
    for (k, dm) in j.mass_q.iter().enumerate() {
        let col = stiffness.column(k) + dm * acceleration;
        stiffness.set_column(k, &col);
    }
    let damping = -j.forcing_v;
    let input = j.forcing_u;
    let (mk, mc, mb) = (
        chol.solve(&stiffness),
        chol.solve(&damping),
        chol.solve(&input),
    );
    let mut a = DMatrix::zeros(2 * N, 2 * N);
    let mut b = DMatrix::zeros(2 * N, M);
    for i in 0..N {
        a[(i, N + i)] = 1.0;
        for k in 0..N {
            a[(N + i, k)] = -mk[(i, k)];
            a[(N + i, N + k)] = -mc[(i, k)];
        }
        for k in 0..M {
            b[(N + i, k)] = mb[(i, k)];
        }
    }
    Ok(Linearization {
        t,
        q0: *q0,
        v0: *v0,
        u0: *u0,
        mass,
        stiffness,
        damping,
        input,
        residual,
        acceleration,
        a,
        b,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::system::DEFAULT_RELATIVE_STEP;
    use crate::test_systems::FnSystem;

    /// m(q) = 1 + q², F = −q (+ u): q̈ = (u − q)/(1 + q²), so
    /// ∂q̈/∂q = −(1 + 2 q q̈)/(1 + q²), and the (∂M/∂q) q̈0 term is 2 q0 q̈0.
    const SYSTEM: FnSystem = FnSystem {
        mass: |_, q| 1.0 + q * q,
        force: |_, q| -q,
    };

    #[test]
    fn a_moving_point_keeps_the_mass_matrix_term_in_both_forms() {
        let (q0, v0, u0) = (0.7, -1.3, 0.4);
        let s = |x: f64| SVector::<f64, 1>::new(x);
        let lin = linearize(&SYSTEM, 0.0, &s(q0), &s(v0), &s(u0)).unwrap();
        let m0 = 1.0 + q0 * q0;
        let qdd0 = (u0 - q0) / m0;
        let k = 1.0 + 2.0 * q0 * qdd0;
        // Central differences of a quadratic-in-h quotient: about 1e-10 relative.
        let close = |a: f64, b: f64| (a - b).abs() < 1e-9 * (1.0 + b.abs());
        assert!(close(lin.acceleration[0], qdd0));
        assert!(close(lin.stiffness[(0, 0)], k), "K = {}", lin.stiffness);
        assert!(lin.damping[(0, 0)].abs() < 1e-9);
        assert!(close(lin.input[(0, 0)], 1.0));
        assert_eq!(lin.a[(0, 1)], 1.0);
        assert!(close(lin.a[(1, 0)], -k / m0), "A = {}", lin.a);
        assert!(close(lin.b[(1, 0)], 1.0 / m0));
        let fd = linearize_with_step(&SYSTEM, 0.0, &s(q0), &s(v0), &s(u0), DEFAULT_RELATIVE_STEP)
            .unwrap();
        assert_eq!(
            fd, lin,
            "FnSystem has no symbolic Jacobians: the same differences"
        );
    }

    #[test]
    fn a_singular_or_non_finite_point_is_an_error_naming_it() {
        let s = |x: f64| SVector::<f64, 1>::new(x);
        let singular = FnSystem {
            mass: |_, q| q,
            force: |_, _| 0.0,
        };
        let e = linearize(&singular, 0.0, &s(-1.0), &s(0.0), &s(0.0)).unwrap_err();
        assert!(
            matches!(e, ModalError::MassNotPositiveDefinite { .. }),
            "{e}"
        );
        let e = linearize(&SYSTEM, 0.0, &s(f64::NAN), &s(0.0), &s(0.0)).unwrap_err();
        assert_eq!(
            e,
            ModalError::NonFinite {
                what: "mass matrix"
            }
        );
        let e = linearize(&SYSTEM, 0.0, &s(0.0), &s(0.0), &s(f64::INFINITY)).unwrap_err();
        assert_eq!(e, ModalError::NonFinite { what: "f" });
    }
}
