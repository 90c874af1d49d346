//! Constrained systems: closed chains and rolling contacts.
//!
//! A [`Constrained`] system adds to M(t, q) q̈ = f(t, q, q̇, u) C constraints,
//! stacked holonomic first:
//!
//! ```text
//! φ(t, q) = 0                      (the first HOLONOMIC rows)
//! A(t, q) q̇ + b(t, q) = 0          (velocity constraints, nonholonomic ones included)
//! ```
//!
//! At the velocity level every row reads J q̇ + c = 0 with J = [Φ_q; A] and
//! c = [φ_t; b]; at the acceleration level J q̈ = γ. `#[lagrangian]` derives
//! φ, J, c and γ symbolically from `constraints = [...]` and
//! `velocity_constraints = [...]`.
//!
//! The constrained motion solves
//!
//! ```text
//! [ M  Jᵀ ] [ q̈ ]   [ f ]
//! [ J  0  ] [ λ  ] = [ γ ]
//! ```
//!
//! by the Schur complement: q̈₀ = M⁻¹ f, X = M⁻¹ Jᵀ, S = J X (C × C,
//! symmetric positive definite while J has full rank), λ = S⁻¹ (J q̈₀ − γ),
//! q̈ = q̈₀ − X λ ([`solve_kkt`]). **Sign convention:** the generalized
//! reaction forces, the forces the constraints exert on the system, are
//! Q_c = −Jᵀ λ, so M q̈ = f + Q_c; [`Motion::reactions`] holds them.
//! Ideal constraints do no work on any motion they allow when c = 0
//! (Q_c · q̇ = −λ · J q̇ = λ · c), so for scleronomic constraints the energy
//! balance E − E₀ − W of the unconstrained forces holds. Where c may be
//! nonzero (a driven constraint φ(t, q), a velocity constraint with b ≠ 0:
//! [`Constrained::WORKLESS`] is false), the constraint forces do work, and
//! [`ConstrainedSystem`] counts it in W: the integrators integrate
//! (Q + Q_c) · q̇, so E − E₀ − W still closes.
//!
//! - [`ConstrainedSystem`] (`adapter.rs`) is a [`System`] whose
//!   accelerations are the constrained ones, so every integrator runs it;
//! - `project.rs`: the projection of a state onto the constraints;
//! - `assemble.rs`: consistent initial conditions from a guess;
//! - `run.rs`: [`solve_projected`], integration with a projection after
//!   every segment, and the per-sample diagnostics (|φ|, |J q̇ + c|, λ,
//!   Q_c), to memory and CSV.

mod adapter;
mod assemble;
mod project;
mod run;

use nalgebra::{SMatrix, SVector};

use crate::{MassMatrixError, System};

pub use adapter::ConstrainedSystem;
pub use assemble::{AssemblyError, assemble};
pub use project::{Projected, Projection, ProjectionError, project};
pub use run::{
    ConstrainedRow, ConstrainedRunError, ProjectedRun, RunSettings, solve_projected, write_csv,
};

/// The smallest relative pivot of S = J M⁻¹ Jᵀ accepted as full rank, in
/// two senses, both required: relative to its own diagonal entry, the squared
/// sine of the angle (in the M⁻¹ metric) between a row of J and the span of
/// the rows before it; and relative to the largest diagonal entry of S,
/// max_k J_k M⁻¹ J_kᵀ, which lies between ‖J M^{-1/2}‖²/C and
/// ‖J M^{-1/2}‖² (the size of J in M's metric: the norms of M and J
/// together), so that a row that has shrunk to round-off (a linkage at a
/// toggle point has a row of size 1e-16, which is parallel to nothing) is
/// caught too. Below 1e-12 either way (an angle under 1e-6 rad, or a row 10⁶
/// times shorter than the longest) the multipliers would lose about 12 of
/// their 16 digits. Rows that differ in size by more than 10⁶ by their
/// units alone are refused as well: scale such constraints.
pub const RANK_TOLERANCE: f64 = 1e-12;

/// A system with C constraints on its motion; see the [module](self).
pub trait Constrained<const N: usize, const M: usize, const C: usize>: System<N, M> {
    /// Each constraint as text, holonomic ones first.
    const CONSTRAINTS: [&'static str; C];
    /// How many of the constraints (the first rows) are holonomic.
    const HOLONOMIC: usize;
    /// Whether c = [φ_t; b] is identically zero, so that the constraint
    /// forces do no work on any allowed motion (Q_c · q̇ = λ · c = 0). The
    /// generated impl sets it from the derived c; the default, `false`,
    /// makes [`ConstrainedSystem`] count the constraint forces' work in W
    /// (see the [module documentation](self)), which is right for any c.
    const WORKLESS: bool = false;

    /// φ(t, q) for the holonomic rows; 0 for the velocity rows.
    fn constraint_residual(&self, t: f64, q: &SVector<f64, N>) -> SVector<f64, C>;

    /// J(t, q) = [Φ_q; A].
    fn constraint_jacobian(&self, t: f64, q: &SVector<f64, N>) -> SMatrix<f64, C, N>;

    /// c(t, q) = [φ_t; b], so that the velocity-level rows read J q̇ + c = 0.
    fn constraint_bias(&self, t: f64, q: &SVector<f64, N>) -> SVector<f64, C>;

    /// γ(t, q, q̇) with J q̈ = γ.
    fn constraint_gamma(&self, t: f64, q: &SVector<f64, N>, v: &SVector<f64, N>)
    -> SVector<f64, C>;

    /// The velocity-level residual J q̇ + c.
    fn velocity_residual(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        v: &SVector<f64, N>,
    ) -> SVector<f64, C> {
        self.constraint_jacobian(t, q) * v + self.constraint_bias(t, q)
    }

    /// The constrained accelerations, multipliers and reaction forces at
    /// (t, q, q̇, u), by [`solve_kkt`].
    fn constrained_motion(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        v: &SVector<f64, N>,
        u: &SVector<f64, M>,
    ) -> Result<Motion<N, C>, MassMatrixError> {
        let (m, f) = self.mass_matrix_and_forcing(t, q, v, u);
        let j = self.constraint_jacobian(t, q);
        let gamma = self.constraint_gamma(t, q, v);
        solve_kkt(m, f, &j, &gamma)
    }
}

/// The solution of the constrained equations of motion at one point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Motion<const N: usize, const C: usize> {
    /// q̈.
    pub accelerations: SVector<f64, N>,
    /// λ, with M q̈ + Jᵀ λ = f.
    pub multipliers: SVector<f64, C>,
    /// The generalized reaction forces Q_c = −Jᵀ λ (M q̈ = f + Q_c).
    pub reactions: SVector<f64, N>,
}

/// Solves [[M, Jᵀ], [J, 0]] [q̈; λ] = [f; γ] by the Schur complement
/// through Cholesky factorizations of M and of S = J M⁻¹ Jᵀ.
///
/// Errors, never NaN: [`MassMatrixError::NotPositiveDefinite`] or
/// [`MassMatrixError::NonFinite`] from M and f, and
/// [`MassMatrixError::ConstraintRankDeficient`] when a pivot of S falls
/// below [`RANK_TOLERANCE`] times its diagonal entry or times S's largest
/// diagonal entry (the scale of J in M's metric; see [`RANK_TOLERANCE`]).
pub fn solve_kkt<const N: usize, const C: usize>(
    m: SMatrix<f64, N, N>,
    f: SVector<f64, N>,
    j: &SMatrix<f64, C, N>,
    gamma: &SVector<f64, C>,
) -> Result<Motion<N, C>, MassMatrixError> {
    // A NaN or infinity anywhere reaches a pivot (M's, caught by `cholesky`;
    // S's, by `solve_schur`) or the result (checked last), so no entry is
    // checked up front.
    let l = cholesky(&m).ok_or_else(|| crate::solve_failure((m, f)))?;
    let mut free = f;
    forward_back(&l, free.as_mut_slice());
    let mut x: SMatrix<f64, N, C> = j.transpose();
    for mut col in x.column_iter_mut() {
        forward_back(&l, col.as_mut_slice());
    }
    let s: SMatrix<f64, C, C> = j * x;
    let rhs = j * free - gamma;
    let lambda = solve_schur(s, rhs)?;
    let accelerations = free - x * lambda;
    let reactions = -(j.transpose() * lambda);
    if !(accelerations.iter().all(|a| a.is_finite()) && lambda.iter().all(|x| x.is_finite())) {
        return Err(MassMatrixError::NonFinite);
    }
    Ok(Motion {
        accelerations,
        multipliers: lambda,
        reactions,
    })
}

/// The lower Cholesky factor L of M = L Lᵀ, with 1/Lᵢᵢ on its diagonal (so
/// the solves multiply instead of dividing), or `None` when a pivot is not
/// positive and finite (M not positive definite, NaN or infinite).
fn cholesky<const N: usize>(m: &SMatrix<f64, N, N>) -> Option<SMatrix<f64, N, N>> {
    let mut l = SMatrix::<f64, N, N>::zeros();
    for k in 0..N {
        let mut d = m[(k, k)];
        for p in 0..k {
            d -= l[(k, p)] * l[(k, p)];
        }
        if !(d > 0.0 && d < f64::INFINITY) {
            return None;
        }
        let inv = 1.0 / d.sqrt();
        l[(k, k)] = inv;
        for i in k + 1..N {
            let mut x = m[(i, k)];
            for p in 0..k {
                x -= l[(i, p)] * l[(k, p)];
            }
            l[(i, k)] = x * inv;
        }
    }
    Some(l)
}

/// Overwrites b with (L Lᵀ)⁻¹ b, for L from [`cholesky`].
fn forward_back<const N: usize>(l: &SMatrix<f64, N, N>, b: &mut [f64]) {
    for i in 0..N {
        for p in 0..i {
            b[i] -= l[(i, p)] * b[p];
        }
        b[i] *= l[(i, i)];
    }
    for i in (0..N).rev() {
        for p in i + 1..N {
            b[i] -= l[(p, i)] * b[p];
        }
        b[i] *= l[(i, i)];
    }
}

/// S λ = r for the Schur complement S = J M⁻¹ Jᵀ, with the rank check.
fn solve_schur<const C: usize>(
    s: SMatrix<f64, C, C>,
    r: SVector<f64, C>,
) -> Result<SVector<f64, C>, MassMatrixError> {
    let rank = |row: usize, pivot: f64| MassMatrixError::ConstraintRankDeficient { row, pivot };
    // The scale of S: its largest diagonal entry (NaN propagates through
    // `max` only as the other operand, so a NaN diagonal is caught below at
    // its own row).
    let scale = (0..C).fold(0.0f64, |m, k| m.max(s[(k, k)]));
    // The rank check reads the pivots, so the factorization is written out
    // (left-looking Cholesky, C is small).
    let mut l = SMatrix::<f64, C, C>::zeros();
    for k in 0..C {
        let mut d = s[(k, k)];
        for p in 0..k {
            d -= l[(k, p)] * l[(k, p)];
        }
        let diag = s[(k, k)];
        if !(d.is_finite() && diag.is_finite()) {
            return Err(MassMatrixError::NonFinite);
        }
        // The pivot relative to its own diagonal entry and to S's largest,
        // the smaller of the two (see RANK_TOLERANCE).
        let relative = if diag > 0.0 { d / diag.max(scale) } else { 0.0 };
        if relative.partial_cmp(&RANK_TOLERANCE) != Some(std::cmp::Ordering::Greater) {
            return Err(rank(k, relative));
        }
        let lkk = d.sqrt();
        l[(k, k)] = lkk;
        for i in k + 1..C {
            let mut x = s[(i, k)];
            for p in 0..k {
                x -= l[(i, p)] * l[(k, p)];
            }
            l[(i, k)] = x / lkk;
        }
    }
    // L Lᵀ λ = r.
    let mut y = r;
    for i in 0..C {
        for p in 0..i {
            y[i] -= l[(i, p)] * y[p];
        }
        y[i] /= l[(i, i)];
    }
    for i in (0..C).rev() {
        for p in i + 1..C {
            y[i] -= l[(p, i)] * y[p];
        }
        y[i] /= l[(i, i)];
    }
    Ok(y)
}

/// The minimum-norm solution of J x = r for a J of full row rank,
/// x = Jᵀ (J Jᵀ + μ I)⁻¹ r (μ = 0: exact; μ > 0: damped least squares),
/// with the rank check of [`solve_kkt`] on J Jᵀ + μ I.
pub(crate) fn min_norm<const R: usize, const N: usize>(
    j: &SMatrix<f64, R, N>,
    r: &SVector<f64, R>,
    mu: f64,
) -> Result<SVector<f64, N>, MassMatrixError> {
    let mut s = j * j.transpose();
    for k in 0..R {
        s[(k, k)] += mu;
    }
    let y = solve_schur(s, *r)?;
    Ok(j.transpose() * y)
}
