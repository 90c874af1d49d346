//! Assembly: consistent initial conditions of a constrained system from a
//! guess, with the coordinates (and velocities) the user fixes held.

use nalgebra::SVector;

use super::project::max_abs;
use super::{Constrained, min_norm};
use crate::MassMatrixError;

/// Why a linkage cannot be assembled at the requested configuration.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AssemblyError {
    /// The loop does not close: the least-squares fit of the free
    /// coordinates leaves max |φᵢ| = `residual`.
    #[error(
        "cannot assemble at t = {t} s: the constraints do not close, max |φ| = {residual:e} at \
         best (constraint {worst}, tolerance {tolerance:e}; closest q {q:?})"
    )]
    NotClosed {
        /// Time.
        t: f64,
        /// The closest configuration found.
        q: Vec<f64>,
        /// max |φᵢ| there.
        residual: f64,
        /// The constraint with the largest |φᵢ|.
        worst: usize,
        /// The tolerance.
        tolerance: f64,
    },
    /// The free velocities cannot satisfy J q̇ + c = 0 (too many velocities
    /// fixed, or J lost rank on the free columns).
    #[error(
        "cannot assemble the velocities at t = {t} s: {source} on the free coordinates \
         (q {q:?})"
    )]
    Velocities {
        /// Time.
        t: f64,
        /// The assembled configuration.
        q: Vec<f64>,
        /// What the factorization reported.
        source: MassMatrixError,
    },
    /// The tolerance is not a finite positive number (a NaN or +∞ would
    /// accept any configuration, 0 or a negative one none).
    #[error(
        "cannot assemble: the tolerance on max |φ| must be finite and positive, not {tolerance}"
    )]
    BadTolerance {
        /// The tolerance given.
        tolerance: f64,
    },
    /// An argument (`"t"`, `"q_guess"` or `"v_guess"`) has an entry that is
    /// NaN or infinite.
    #[error("cannot assemble: {argument}[{index}] = {value} is not finite")]
    NotFinite {
        /// The argument's name.
        argument: &'static str,
        /// The entry (0 for `t`).
        index: usize,
        /// Its value.
        value: f64,
    },
    /// A fixed index is not a coordinate.
    #[error("fixed coordinate {index} is out of range: there are {n} coordinates")]
    BadIndex {
        /// The index.
        index: usize,
        /// The number of coordinates.
        n: usize,
    },
}

/// Finds q near `q_guess` with φ(t, q) = 0, holding the coordinates listed
/// in `fixed` at their guessed values, then q̇ with J q̇ + c = 0 holding the
/// velocities of `fixed` at `v_guess`'s (the others start from `v_guess`
/// and take the minimum-norm correction).
///
/// Positions: Levenberg–Marquardt on the free coordinates, which is
/// Newton's method where the loop closes and converges to the closest
/// configuration in the least-squares sense where it cannot; then an error
/// says by how much. `tolerance` bounds max |φᵢ|; it must be finite and
/// positive ([`AssemblyError::BadTolerance`]), and `t` and the guesses finite
/// ([`AssemblyError::NotFinite`] names the entry).
pub fn assemble<S, const N: usize, const M: usize, const C: usize>(
    system: &S,
    t: f64,
    q_guess: &SVector<f64, N>,
    v_guess: &SVector<f64, N>,
    fixed: &[usize],
    tolerance: f64,
) -> Result<(SVector<f64, N>, SVector<f64, N>), AssemblyError>
where
    S: Constrained<N, M, C> + ?Sized,
{
    if let Some(&index) = fixed.iter().find(|&&i| i >= N) {
        return Err(AssemblyError::BadIndex { index, n: N });
    }
    if !(tolerance.is_finite() && tolerance > 0.0) {
        return Err(AssemblyError::BadTolerance { tolerance });
    }
    let arguments = [
        ("t", std::slice::from_ref(&t)),
        ("q_guess", q_guess.as_slice()),
        ("v_guess", v_guess.as_slice()),
    ];
    for (argument, values) in arguments {
        if let Some((index, &value)) = values.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            return Err(AssemblyError::NotFinite {
                argument,
                index,
                value,
            });
        }
    }
    let h = S::HOLONOMIC;
    let free_columns = |mut j: nalgebra::SMatrix<f64, C, N>| {
        for &k in fixed {
            j.column_mut(k).fill(0.0);
        }
        j
    };
    let mut q = *q_guess;
    let norm2 = |phi: &SVector<f64, C>| phi.iter().take(h).map(|x| x * x).sum::<f64>();
    let mut phi = system.constraint_residual(t, &q);
    let mut cost = norm2(&phi);
    // Levenberg–Marquardt: a step that lowers |φ|₂ is taken and the damping
    // falls (Gauss–Newton, quadratic, where the loop closes); one that does
    // not is retried with more damping, so the iteration settles at the
    // least-squares configuration when the loop cannot close, however
    // singular J is there (a chain stretched straight).
    let mut mu = 1e-6;
    let mut iterations = 0;
    while max_abs(&phi, h) > tolerance && iterations < 500 && cost.is_finite() {
        iterations += 1;
        let j = free_columns(system.constraint_jacobian(t, &q));
        let scale = 1.0 + j.norm_squared();
        let mut r = -phi;
        for k in h..C {
            r[k] = 0.0;
        }
        let step = min_norm(&j, &r, mu * scale)
            .ok()
            .filter(|d| d.iter().all(|x| x.is_finite()));
        let trial = step.map(|d| (q + d, d));
        match trial {
            Some((qt, d)) => {
                let pt = system.constraint_residual(t, &qt);
                let ct = norm2(&pt);
                if ct < cost {
                    (q, phi, cost) = (qt, pt, ct);
                    mu = (mu / 3.0).max(1e-15);
                    if d.norm() <= 1e-15 * (1.0 + q.norm()) {
                        break;
                    }
                } else {
                    mu *= 4.0;
                }
            }
            None => mu *= 4.0,
        }
        if mu > 1e12 {
            break;
        }
    }
    let best = (max_abs(&phi, h), q);
    let (residual, q) = best;
    if residual > tolerance || residual.is_nan() {
        let phi = system.constraint_residual(t, &q);
        let worst = (0..h)
            .max_by(|&a, &b| phi[a].abs().total_cmp(&phi[b].abs()))
            .unwrap_or(0);
        return Err(AssemblyError::NotClosed {
            t,
            q: q.iter().copied().collect(),
            residual,
            worst,
            tolerance,
        });
    }
    let j = free_columns(system.constraint_jacobian(t, &q));
    let w = system.velocity_residual(t, &q, v_guess);
    let v = v_guess
        + min_norm(&j, &(-w), 0.0).map_err(|source| AssemblyError::Velocities {
            t,
            q: q.iter().copied().collect(),
            source,
        })?;
    Ok((q, v))
}
