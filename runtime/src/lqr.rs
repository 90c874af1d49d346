//! Linear-quadratic regulators: the continuous algebraic Riccati equation
//! and an LQR feedback [`Input`] from the linearization of any [`System`].
//!
//! # The Riccati equation
//!
//! [`solve_care`] finds the stabilizing solution X = Xᵀ of
//!
//! ```text
//! Aᵀ X + X A − X B R⁻¹ Bᵀ X + Q = 0
//! ```
//!
//! by the matrix sign function of the Hamiltonian
//! H = [A, −G; −Q, −Aᵀ] (G = B R⁻¹ Bᵀ): the Newton iteration
//! Z ← (Z/c + c Z⁻¹)/2 from Z = H, with the determinant scaling
//! c = |det Z|^(1/2n), converges quadratically to W = sign(H), and the
//! stable invariant subspace [I; X] of H solves (W + I)[I; X] = 0, i.e. the
//! least-squares system [W₁₂; W₂₂ + I] X = −[W₁₁ + I; W₂₁]
//! (J. D. Roberts, "Linear model reduction and solution of the algebraic
//! Riccati equation by use of the sign function", *Int. J. Control* 32, 1980;
//! R. Byers, "Solving the algebraic Riccati equation with the matrix sign
//! function", *Linear Algebra Appl.* 85, 1987, for the scaling; C. Kenney &
//! A. J. Laub, "The matrix sign function", *IEEE Trans. Autom. Control* 40,
//! 1995). Why this method: it needs only LU inverses, which nalgebra has,
//! where Laub's Schur method needs an ordered real Schur form (nalgebra has
//! no eigenvalue reordering), and Newton–Kleinman needs a stabilizing gain to
//! start from, which an unstable plant such as the upright cart-pole does not
//! offer. The result is checked, never trusted: the relative residual, and
//! the closed-loop eigenvalues of A − B K in the open left half plane.
//!
//! Before iterating, the inputs are checked: finite, of matching shapes,
//! Q symmetric positive semidefinite, R symmetric positive definite, and
//! (A, B) stabilizable by the Popov–Belevitch–Hautus test (every eigenvalue λ
//! of A with Re λ ≥ 0 has rank [A − λI, B] = n). A Hamiltonian with
//! eigenvalues on the imaginary axis (an undamped mode that Q does not see)
//! has no stabilizing solution: the iteration then fails to converge or meets
//! a singular iterate, and the error says so.
//!
//! # The controller
//!
//! [`Lqr::design`] linearizes a system about (q0, q̇0, u0) with
//! [`crate::linearize::linearize`] (symbolic Jacobians where the system
//! declares them), solves the Riccati equation for state weight Q (2N × 2N,
//! on x = (q − q0, q̇ − q̇0)) and input weight R (M × M), and is an [`Input`]:
//! u = u0 − K (x − x0) with K = R⁻¹ Bᵀ X.

use nalgebra::{Complex, DMatrix, SMatrix, SVector};

use crate::System;
use crate::input::Input;
use crate::linearize::ModalError;

/// Largest number of sign-function iterations.
pub const MAX_SIGN_ITERATIONS: usize = 100;
/// The sign iteration stops when ‖Z_{k+1} − Z_k‖₁ ≤ this · ‖Z_{k+1}‖₁.
const SIGN_TOLERANCE: f64 = 1e-13;
/// Once the relative change is below this, the iteration also stops as soon
/// as the change no longer decreases (round-off level reached).
const SIGN_STALL: f64 = 1e-8;
/// Largest accepted relative Riccati residual (see [`Care::residual`]).
pub const RESIDUAL_TOLERANCE: f64 = 1e-9;
/// Relative tolerance of the symmetry, definiteness and rank tests.
const STRUCTURE_TOLERANCE: f64 = 1e-10;

/// Why an LQR design or a Riccati solve failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LqrError {
    /// An input matrix, or the operating point, contains NaN or an infinity.
    #[error("{what} is not finite")]
    NonFinite {
        /// Which input (`A`, `B`, `Q`, `R`, `q0`, `v0`, `u0`).
        what: &'static str,
    },
    /// A matrix has the wrong shape.
    #[error("{what} is {rows}×{cols}, expected {expected_rows}×{expected_cols}")]
    Shape {
        /// Which matrix.
        what: &'static str,
        /// Its rows.
        rows: usize,
        /// Its columns.
        cols: usize,
        /// The rows it must have.
        expected_rows: usize,
        /// The columns it must have.
        expected_cols: usize,
    },
    /// R is not symmetric positive definite.
    #[error("R is not symmetric positive definite: {reason}")]
    RNotPositiveDefinite {
        /// What failed (symmetry or the Cholesky factorization).
        reason: String,
    },
    /// Q is not symmetric positive semidefinite.
    #[error("Q is not symmetric positive semidefinite: {reason}")]
    QNotPositiveSemidefinite {
        /// What failed (symmetry, or its smallest eigenvalue).
        reason: String,
    },
    /// A mode of A that does not decay is not controllable: no feedback
    /// stabilizes it.
    #[error(
        "(A, B) is not stabilizable: the mode with eigenvalue {re} + {im}i is not controllable \
         (smallest singular value of [A − λI, B] is {sigma:e})"
    )]
    Unstabilizable {
        /// Real part of the eigenvalue.
        re: f64,
        /// Imaginary part of the eigenvalue.
        im: f64,
        /// The smallest singular value of [A − λI, B].
        sigma: f64,
    },
    /// The Riccati equation has no stabilizing solution (the Hamiltonian
    /// has eigenvalues on the imaginary axis, typically an undamped mode
    /// that Q does not weigh).
    #[error("the Riccati equation has no stabilizing solution: {reason}")]
    NoStabilizingSolution {
        /// What showed it.
        reason: String,
    },
    /// The solution does not satisfy the equation to [`RESIDUAL_TOLERANCE`].
    #[error("Riccati residual {residual:e} exceeds {tolerance:e}")]
    Residual {
        /// The relative residual.
        residual: f64,
        /// The tolerance.
        tolerance: f64,
    },
    /// The linearization of the system failed.
    #[error("linearization failed: {0}")]
    Linearization(#[from] ModalError),
}

/// The stabilizing solution of a continuous algebraic Riccati equation.
#[derive(Debug, Clone, PartialEq)]
pub struct Care {
    /// X = Xᵀ, n × n.
    pub x: DMatrix<f64>,
    /// K = R⁻¹ Bᵀ X, m × n.
    pub gain: DMatrix<f64>,
    /// ‖Aᵀ X + X A − X G X + Q‖_F / (‖Aᵀ X‖_F + ‖X A‖_F + ‖X G X‖_F + ‖Q‖_F).
    pub residual: f64,
    /// Eigenvalues of A − B K, all with negative real parts.
    pub closed_loop_eigenvalues: Vec<Complex<f64>>,
    /// Sign-function iterations used.
    pub iterations: usize,
}

fn check_finite(what: &'static str, m: &DMatrix<f64>) -> Result<(), LqrError> {
    if m.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(LqrError::NonFinite { what })
    }
}

fn check_shape(
    what: &'static str,
    m: &DMatrix<f64>,
    rows: usize,
    cols: usize,
) -> Result<(), LqrError> {
    if m.nrows() == rows && m.ncols() == cols {
        Ok(())
    } else {
        Err(LqrError::Shape {
            what,
            rows: m.nrows(),
            cols: m.ncols(),
            expected_rows: rows,
            expected_cols: cols,
        })
    }
}

/// ‖M − Mᵀ‖_F relative to ‖M‖_F (0 for a zero matrix).
fn asymmetry(m: &DMatrix<f64>) -> f64 {
    let scale = m.norm();
    if scale == 0.0 {
        0.0
    } else {
        (m - m.transpose()).norm() / scale
    }
}

/// Popov–Belevitch–Hautus: every eigenvalue λ of A with Re λ ≥ 0 (within a
/// relative tolerance) has [A − λI, B] of full row rank. The complex matrix
/// C = P + iQ is embedded as the real [P, −Q; Q, P], whose singular values
/// are those of C, each twice.
fn check_stabilizable(a: &DMatrix<f64>, b: &DMatrix<f64>) -> Result<(), LqrError> {
    let n = a.nrows();
    let m = b.ncols();
    let scale = a.norm().max(b.norm()).max(1.0);
    for lambda in a.complex_eigenvalues().iter() {
        if lambda.re < -STRUCTURE_TOLERANCE * scale {
            continue;
        }
        let mut e = DMatrix::<f64>::zeros(2 * n, 2 * (n + m));
        for i in 0..n {
            for j in 0..n {
                let re = a[(i, j)] - if i == j { lambda.re } else { 0.0 };
                let im = if i == j { -lambda.im } else { 0.0 };
                e[(i, j)] = re;
                e[(i, n + m + j)] = -im;
                e[(n + i, j)] = im;
                e[(n + i, n + m + j)] = re;
            }
            for k in 0..m {
                e[(i, n + k)] = b[(i, k)];
                e[(n + i, n + m + n + k)] = b[(i, k)];
            }
        }
        let sigma = e
            .singular_values()
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min);
        if sigma <= STRUCTURE_TOLERANCE * scale {
            return Err(LqrError::Unstabilizable {
                re: lambda.re,
                im: lambda.im,
                sigma,
            });
        }
    }
    Ok(())
}

/// Solves Aᵀ X + X A − X B R⁻¹ Bᵀ X + Q = 0 for its stabilizing solution
/// (see the [module documentation](self) for the method and the checks).
///
/// ```
/// use lagrangian_runtime::lqr::solve_care;
/// use nalgebra::DMatrix;
///
/// // The double integrator with Q = I, R = 1: K = [1, √3].
/// let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
/// let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
/// let care = solve_care(&a, &b, &DMatrix::identity(2, 2), &DMatrix::identity(1, 1))?;
/// assert!((care.gain[(0, 0)] - 1.0).abs() < 1e-12);
/// assert!((care.gain[(0, 1)] - 3f64.sqrt()).abs() < 1e-12);
/// # Ok::<(), lagrangian_runtime::lqr::LqrError>(())
/// ```
pub fn solve_care(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<Care, LqrError> {
    let n = a.nrows();
    let m = b.ncols();
    check_shape("A", a, n, n)?;
    check_shape("B", b, n, m)?;
    check_shape("Q", q, n, n)?;
    check_shape("R", r, m, m)?;
    for (what, mat) in [("A", a), ("B", b), ("Q", q), ("R", r)] {
        check_finite(what, mat)?;
    }
    if asymmetry(r) > STRUCTURE_TOLERANCE {
        return Err(LqrError::RNotPositiveDefinite {
            reason: format!("relative asymmetry {:e}", asymmetry(r)),
        });
    }
    let r_chol =
        nalgebra::Cholesky::new(r.clone()).ok_or_else(|| LqrError::RNotPositiveDefinite {
            reason: "its Cholesky factorization failed (a pivot is not positive)".into(),
        })?;
    if asymmetry(q) > STRUCTURE_TOLERANCE {
        return Err(LqrError::QNotPositiveSemidefinite {
            reason: format!("relative asymmetry {:e}", asymmetry(q)),
        });
    }
    let q_min = q.clone().symmetric_eigenvalues().min();
    if q_min < -STRUCTURE_TOLERANCE * q.norm().max(f64::MIN_POSITIVE) {
        return Err(LqrError::QNotPositiveSemidefinite {
            reason: format!("smallest eigenvalue {q_min:e}"),
        });
    }
    check_stabilizable(a, b)?;

    let g = b * r_chol.solve(&b.transpose());
    let mut z = DMatrix::<f64>::zeros(2 * n, 2 * n);
    z.view_mut((0, 0), (n, n)).copy_from(a);
    z.view_mut((0, n), (n, n)).copy_from(&(-&g));
    z.view_mut((n, 0), (n, n)).copy_from(&(-q));
    z.view_mut((n, n), (n, n)).copy_from(&(-a.transpose()));
    let no_solution = |reason: String| LqrError::NoStabilizingSolution { reason };
    let mut iterations = 0;
    let mut last_change = f64::INFINITY;
    loop {
        if iterations == MAX_SIGN_ITERATIONS {
            return Err(no_solution(format!(
                "the sign iteration on the Hamiltonian did not converge in {MAX_SIGN_ITERATIONS} \
                 iterations (relative change {last_change:e}): eigenvalues on or near the imaginary axis"
            )));
        }
        iterations += 1;
        let lu = z.clone().lu();
        let log_det: f64 = lu.u().diagonal().iter().map(|u| u.abs().ln()).sum();
        let inverse = lu.try_inverse().filter(|z| z.iter().all(|x| x.is_finite()));
        let Some(inverse) = inverse.filter(|_| log_det.is_finite()) else {
            return Err(no_solution(format!(
                "sign iterate {iterations} is singular: the Hamiltonian has an eigenvalue on the imaginary axis"
            )));
        };
        let c = (log_det / (2 * n) as f64).exp();
        let next = (&z / c + inverse * c) * 0.5;
        let change = (&next - &z).lp_norm(1) / next.lp_norm(1);
        z = next;
        if change <= SIGN_TOLERANCE || (change < SIGN_STALL && change >= last_change) {
            break;
        }
        last_change = change;
    }
    // (W + I) [I; X] = 0: [W12; W22 + I] X = −[W11 + I; W21].
    let mut lhs = DMatrix::<f64>::zeros(2 * n, n);
    let mut rhs = DMatrix::<f64>::zeros(2 * n, n);
    lhs.view_mut((0, 0), (n, n))
        .copy_from(&z.view((0, n), (n, n)));
    lhs.view_mut((n, 0), (n, n))
        .copy_from(&(z.view((n, n), (n, n)) + DMatrix::identity(n, n)));
    rhs.view_mut((0, 0), (n, n))
        .copy_from(&(-(z.view((0, 0), (n, n)) + DMatrix::identity(n, n))));
    rhs.view_mut((n, 0), (n, n))
        .copy_from(&(-z.view((n, 0), (n, n))));
    let x = lhs
        .svd(true, true)
        .solve(&rhs, f64::EPSILON)
        .map_err(|e| no_solution(format!("the stable subspace is not a graph [I; X] ({e})")))?;
    let x = (&x + x.transpose()) * 0.5;
    if !x.iter().all(|v| v.is_finite()) {
        return Err(no_solution("X is not finite".into()));
    }
    let xgx = &x * &g * &x;
    let atx = a.transpose() * &x;
    let xa = &x * a;
    let scale = atx.norm() + xa.norm() + xgx.norm() + q.norm();
    let residual = (&atx + &xa - &xgx + q).norm() / scale.max(f64::MIN_POSITIVE);
    let gain = r_chol.solve(&(b.transpose() * &x));
    let closed = a - b * &gain;
    let eigenvalues: Vec<Complex<f64>> = closed.complex_eigenvalues().iter().copied().collect();
    if let Some(bad) = eigenvalues.iter().find(|l| l.re.is_nan() || l.re >= 0.0) {
        return Err(no_solution(format!(
            "A − B K has the eigenvalue {} + {}i, not in the open left half plane",
            bad.re, bad.im
        )));
    }
    if residual.is_nan() || residual > RESIDUAL_TOLERANCE {
        return Err(LqrError::Residual {
            residual,
            tolerance: RESIDUAL_TOLERANCE,
        });
    }
    Ok(Care {
        x,
        gain,
        residual,
        closed_loop_eigenvalues: eigenvalues,
        iterations,
    })
}

/// An LQR state feedback about an operating point, as an [`Input`]:
/// u = u0 − K_q (q − q0) − K_v (q̇ − q̇0).
#[derive(Debug, Clone, PartialEq)]
pub struct Lqr<const N: usize, const M: usize> {
    q0: SVector<f64, N>,
    v0: SVector<f64, N>,
    u0: SVector<f64, M>,
    kq: SMatrix<f64, M, N>,
    kv: SMatrix<f64, M, N>,
    care: Care,
}

impl<const N: usize, const M: usize> Lqr<N, M> {
    /// The LQR controller of `system` linearized at time `t` about
    /// (q0, q̇0, u0), for the cost ∫ xᵀ Q x + δuᵀ R δu dt with
    /// x = (q − q0, q̇ − q̇0): Q is 2N × 2N, R is M × M.
    pub fn design<S>(
        system: &S,
        t: f64,
        q0: SVector<f64, N>,
        v0: SVector<f64, N>,
        u0: SVector<f64, M>,
        q: &DMatrix<f64>,
        r: &DMatrix<f64>,
    ) -> Result<Self, LqrError>
    where
        S: System<N, M> + ?Sized,
    {
        for (what, ok) in [
            ("t", t.is_finite()),
            ("q0", q0.iter().all(|x| x.is_finite())),
            ("v0", v0.iter().all(|x| x.is_finite())),
            ("u0", u0.iter().all(|x| x.is_finite())),
        ] {
            if !ok {
                return Err(LqrError::NonFinite { what });
            }
        }
        let ss = crate::linearize::linearize(system, t, &q0, &v0, &u0)?;
        let care = solve_care(&ss.a, &ss.b, q, r)?;
        let kq = SMatrix::<f64, M, N>::from_fn(|i, j| care.gain[(i, j)]);
        let kv = SMatrix::<f64, M, N>::from_fn(|i, j| care.gain[(i, N + j)]);
        Ok(Lqr {
            q0,
            v0,
            u0,
            kq,
            kv,
            care,
        })
    }

    /// K = R⁻¹ Bᵀ X, M × 2N: the columns on q, then on q̇.
    pub fn gain(&self) -> &DMatrix<f64> {
        &self.care.gain
    }

    /// The Riccati solution with its residual and closed-loop eigenvalues.
    pub fn care(&self) -> &Care {
        &self.care
    }
}

impl<const N: usize, const M: usize> Input<N, M> for Lqr<N, M> {
    fn input(&self, _t: f64, q: &SVector<f64, N>, v: &SVector<f64, N>) -> SVector<f64, M> {
        self.u0 - self.kq * (q - self.q0) - self.kv * (v - self.v0)
    }
}
