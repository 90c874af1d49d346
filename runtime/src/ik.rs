//! Inverse kinematics by damped least squares (Levenberg–Marquardt) on a
//! position or a frame, within joint limits.
//!
//! The residual is e(q) = x* − x(q), the target minus the task coordinates:
//! a position difference ([`PositionTarget`]), or for a frame
//! ([`FrameTarget`]) the position difference and the rotation vector
//! log(R* R(q)ᵀ) in world axes ([`rotation_error`]), with the frame's 6 × N
//! Jacobian in world-aligned axes at its origin (linear rows first, then
//! angular: Pinocchio's LOCAL_WORLD_ALIGNED). Each iteration solves
//!
//! Δq = Jᵀ (J Jᵀ + λ I)⁻¹ e (R ≤ N) or (JᵀJ + λ I)⁻¹ Jᵀ e (R > N),
//!
//! with λ = μ ‖e‖², so that the damping vanishes as the residual does
//! (quadratic convergence at a regular solution) and is large far from it;
//! a step that does not reduce ‖e‖ is retried with μ ten times larger. Each
//! new configuration is clamped into the joint limits (`JOINT_LIMITS` of a
//! URDF robot), and a coordinate on a limit that the step would push past it
//! is held (its column of J dropped) while the others move. The result is `Ok` only when ‖e‖ ≤ the tolerance (1e-10 by
//! default); otherwise an [`IkError::Unreachable`] names the residual and
//! the closest configuration found. Never NaN: a non-finite target is
//! refused when the target is made, and kinematics that are not finite at
//! the start are an error.
//!
//! [`Ik::solve`] takes any residual closure; [`Ik::solve_frame`] and
//! [`Ik::solve_position`] solve for an output of a generated system by its
//! name (through [`Outputs`]: a URDF robot's `link_<name>` frames, a tool
//! frame, any declared point).
//!
//! ```
//! use lagrangian_runtime::ik::{Ik, PositionTarget};
//! use nalgebra::{Matrix2, Vector2};
//!
//! // A two-link planar arm, links 1 and 0.5.
//! let tip = |q: &Vector2<f64>| {
//!     let (a, b) = (q[0], q[0] + q[1]);
//!     let p = Vector2::new(a.cos() + 0.5 * b.cos(), a.sin() + 0.5 * b.sin());
//!     let j = Matrix2::new(
//!         -a.sin() - 0.5 * b.sin(), -0.5 * b.sin(),
//!         a.cos() + 0.5 * b.cos(), 0.5 * b.cos(),
//!     );
//!     (p, j)
//! };
//! let target = PositionTarget::new(Vector2::new(0.8, 0.9))?;
//! let solution = Ik::new().solve(Vector2::new(0.1, 0.5), |q| {
//!     let (p, j) = tip(q);
//!     target.residual(&p, &j)
//! })?;
//! assert!((tip(&solution.q).0 - Vector2::new(0.8, 0.9)).norm() <= 1e-10);
//! // Out of reach (1.5 is the longest): an error with the closest configuration.
//! let far = PositionTarget::new(Vector2::new(2.0, 0.0))?;
//! let err = Ik::new().solve(Vector2::new(0.1, 0.5), |q| {
//!     let (p, j) = tip(q);
//!     far.residual(&p, &j)
//! });
//! assert!(err.is_err());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

use crate::kinematics::{OutputError, Outputs, ReferenceFrame, Shape};

/// Why a target was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TargetError {
    /// A target holds NaN or an infinity.
    #[error("the target is not finite: {values:?}")]
    NonFinite {
        /// The target as given (a position, or a rotation's entries then a position).
        values: Vec<f64>,
    },
    /// A frame target's rotation is not a rotation.
    #[error(
        "the target rotation is not a rotation: |RᵀR − I| = {orthogonality:e}, det R = {determinant}"
    )]
    NotARotation {
        /// The largest entry of |RᵀR − I|.
        orthogonality: f64,
        /// det R (1 for a rotation).
        determinant: f64,
    },
}

/// Why inverse kinematics gave no configuration.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IkError<const N: usize, const R: usize> {
    /// The output to solve for could not be evaluated (unknown, of the
    /// wrong shape, depending on q̇).
    #[error(transparent)]
    Output(#[from] OutputError),
    /// The settings or the limits are not usable.
    #[error("invalid inverse-kinematics settings: {0}")]
    Invalid(String),
    /// The initial configuration, or the residual or Jacobian there, is not finite.
    #[error("the kinematics are not finite at the initial configuration q = {q:?}")]
    NonFinite {
        /// The initial configuration (clamped into the limits).
        q: SVector<f64, N>,
    },
    /// The target was not reached within the tolerance: out of reach, out
    /// of the joint limits, or not within the iterations.
    #[error(
        "target not reached: residual {norm:e} (tolerance {tolerance:e}) after {iterations} \
         iterations; closest configuration q = {closest:?}, residual there {residual:?}"
    )]
    Unreachable {
        /// ‖e‖ at the closest configuration.
        norm: f64,
        /// e there (target minus task coordinates).
        residual: SVector<f64, R>,
        /// The configuration of smallest ‖e‖ found, within the limits.
        closest: SVector<f64, N>,
        /// Iterations made.
        iterations: usize,
        /// The tolerance asked.
        tolerance: f64,
    },
}

/// The residual e = x* − x(q) and the Jacobian J = ∂x/∂q (for a frame, the
/// geometric Jacobian in world-aligned axes) at one configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Residual<const N: usize, const R: usize> {
    /// e = x* − x(q).
    pub error: SVector<f64, R>,
    /// J, with ė = −J q̇.
    pub jacobian: SMatrix<f64, R, N>,
}

/// A target position (any dimension R), finite.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PositionTarget<const R: usize> {
    position: SVector<f64, R>,
}

impl<const R: usize> PositionTarget<R> {
    /// The target, refused when not finite.
    pub fn new(position: SVector<f64, R>) -> Result<Self, TargetError> {
        if !finite_slice(position.as_slice()) {
            return Err(TargetError::NonFinite {
                values: position.iter().copied().collect(),
            });
        }
        Ok(PositionTarget { position })
    }

    /// The target position.
    pub fn position(&self) -> &SVector<f64, R> {
        &self.position
    }

    /// The residual at a configuration whose point is at `position` with
    /// Jacobian `jacobian`.
    pub fn residual<const N: usize>(
        &self,
        position: &SVector<f64, R>,
        jacobian: &SMatrix<f64, R, N>,
    ) -> Residual<N, R> {
        Residual {
            error: self.position - position,
            jacobian: *jacobian,
        }
    }
}

/// A target frame: a rotation (world from frame) and a position, finite and
/// a proper rotation to 1e-12.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameTarget {
    rotation: Matrix3<f64>,
    position: Vector3<f64>,
}

impl FrameTarget {
    /// The target, refused when not finite or when `rotation` is not a
    /// rotation (|RᵀR − I| > 1e-12 or det R < 0: 1e-12 passes a rotation
    /// computed by products of a few rotations in f64, a few roundings).
    pub fn new(rotation: Matrix3<f64>, position: Vector3<f64>) -> Result<Self, TargetError> {
        if !(finite_slice(rotation.as_slice()) && finite_slice(position.as_slice())) {
            return Err(TargetError::NonFinite {
                values: rotation.iter().chain(position.iter()).copied().collect(),
            });
        }
        let orthogonality = (rotation.transpose() * rotation - Matrix3::identity()).amax();
        let determinant = rotation.determinant();
        if orthogonality > 1e-12 || determinant < 0.0 {
            return Err(TargetError::NotARotation {
                orthogonality,
                determinant,
            });
        }
        Ok(FrameTarget { rotation, position })
    }

    /// The target rotation.
    pub fn rotation(&self) -> &Matrix3<f64> {
        &self.rotation
    }

    /// The target position.
    pub fn position(&self) -> &Vector3<f64> {
        &self.position
    }

    /// The residual [p* − p; log(R* Rᵀ)] at a configuration whose frame is
    /// (`rotation`, `position`) with the 6 × N Jacobian `jacobian` in
    /// world-aligned axes at the frame's origin (linear rows, then angular).
    pub fn residual<const N: usize>(
        &self,
        rotation: &Matrix3<f64>,
        position: &Vector3<f64>,
        jacobian: &SMatrix<f64, 6, N>,
    ) -> Residual<N, 6> {
        let dp = self.position - position;
        let dr = rotation_error(&self.rotation, rotation);
        Residual {
            error: SVector::<f64, 6>::from([dp[0], dp[1], dp[2], dr[0], dr[1], dr[2]]),
            jacobian: *jacobian,
        }
    }

    /// The position and orientation errors at (`rotation`, `position`):
    /// ‖p* − p‖ and the angle of R* Rᵀ.
    pub fn errors(&self, rotation: &Matrix3<f64>, position: &Vector3<f64>) -> (f64, f64) {
        (
            (self.position - position).norm(),
            rotation_error(&self.rotation, rotation).norm(),
        )
    }
}

/// The rotation vector log(R_target R_currentᵀ) in world axes: the axis
/// times the angle (in [0, π]) that turns the current orientation onto the
/// target. Accurate to rounding at small angles (from the skew part, not
/// from an arc cosine of the trace) and near π (from the symmetric part).
pub fn rotation_error(target: &Matrix3<f64>, current: &Matrix3<f64>) -> Vector3<f64> {
    rotation_log(&(target * current.transpose()))
}

/// The rotation vector (axis × angle, angle in [0, π]) of a rotation matrix.
pub fn rotation_log(r: &Matrix3<f64>) -> Vector3<f64> {
    // sin θ · axis from the skew part, cos θ from the trace.
    let s = 0.5
        * Vector3::new(
            r[(2, 1)] - r[(1, 2)],
            r[(0, 2)] - r[(2, 0)],
            r[(1, 0)] - r[(0, 1)],
        );
    let c = 0.5 * (r.trace() - 1.0);
    let sin = s.norm();
    let angle = sin.atan2(c);
    if c >= 0.0 {
        // θ ≤ π/2: θ / sin θ is well conditioned (1 at θ = 0).
        if sin == 0.0 { s } else { s * (angle / sin) }
    } else {
        // θ > π/2: the axis from the symmetric part (R + Rᵀ)/2 − c I =
        // (1 − c) a aᵀ, its largest column, signed by the skew part.
        let b = 0.5 * (r + r.transpose()) - Matrix3::identity() * c;
        let k = (0..3)
            .max_by(|&i, &j| b[(i, i)].total_cmp(&b[(j, j)]))
            .unwrap_or(0);
        let mut axis = b.column(k).into_owned();
        let n = axis.norm();
        if n > 0.0 {
            axis /= n;
        }
        if axis.dot(&s) < 0.0 {
            axis = -axis;
        }
        axis * angle
    }
}

/// A solution of [`Ik::solve`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkSolution<const N: usize, const R: usize> {
    /// The configuration, within the limits.
    pub q: SVector<f64, N>,
    /// The residual there, ‖e‖ ≤ the tolerance.
    pub residual: SVector<f64, R>,
    /// Iterations made (Jacobians evaluated beyond the first).
    pub iterations: usize,
}

/// Damped-least-squares inverse kinematics; see the [module](self).
#[derive(Debug, Clone, PartialEq)]
pub struct Ik<const N: usize> {
    tolerance: f64,
    max_iterations: usize,
    limits: Option<[[f64; 2]; N]>,
}

impl<const N: usize> Default for Ik<N> {
    fn default() -> Self {
        Self::new()
    }
}

/// Past this μ (λ = μ ‖e‖²) no step reduces the residual: a local minimum.
const MAX_MU: f64 = 1e12;

impl<const N: usize> Ik<N> {
    /// Tolerance 1e-10 on ‖e‖, at most 50 iterations, no joint limits.
    pub fn new() -> Self {
        Ik {
            tolerance: 1e-10,
            max_iterations: 50,
            limits: None,
        }
    }

    /// Converged when ‖e‖ ≤ `tolerance` (positive).
    pub fn tolerance(mut self, tolerance: f64) -> Self {
        self.tolerance = tolerance;
        self
    }

    /// At most `n` iterations.
    pub fn max_iterations(mut self, n: usize) -> Self {
        self.max_iterations = n;
        self
    }

    /// Each coordinate kept in `[lower, upper]` (infinite bounds for none),
    /// e.g. a URDF robot's `JOINT_LIMITS`.
    pub fn limits(mut self, limits: [[f64; 2]; N]) -> Self {
        self.limits = Some(limits);
        self
    }

    /// The damped step at `q`, with the coordinates that sit on a limit and
    /// that the step would push past it held (their columns of J dropped,
    /// the step taken again), so that the others slide along the limit
    /// rather than the clamp undoing the step.
    fn limited_step<const R: usize>(
        &self,
        q: &SVector<f64, N>,
        r: &Residual<N, R>,
        lambda: f64,
    ) -> Option<SVector<f64, N>> {
        let step = damped_step(r, lambda)?;
        let Some(limits) = &self.limits else {
            return Some(step);
        };
        let mut held = *r;
        let mut any = false;
        for (k, [lo, hi]) in limits.iter().enumerate() {
            if (q[k] <= *lo && step[k] < 0.0) || (q[k] >= *hi && step[k] > 0.0) {
                held.jacobian.column_mut(k).fill(0.0);
                any = true;
            }
        }
        if any {
            damped_step(&held, lambda)
        } else {
            Some(step)
        }
    }

    fn clamp(&self, mut q: SVector<f64, N>) -> SVector<f64, N> {
        if let Some(limits) = &self.limits {
            for (x, [lo, hi]) in q.iter_mut().zip(limits) {
                *x = x.clamp(*lo, *hi);
            }
        }
        q
    }

    /// Solves e(q) = 0 from `q0` (first clamped into the limits), where
    /// `residual(q)` gives e and J at q.
    pub fn solve<const R: usize, F>(
        &self,
        q0: SVector<f64, N>,
        mut residual: F,
    ) -> Result<IkSolution<N, R>, IkError<N, R>>
    where
        F: FnMut(&SVector<f64, N>) -> Residual<N, R>,
    {
        if !(self.tolerance > 0.0 && self.tolerance.is_finite()) {
            return Err(IkError::Invalid(format!(
                "the tolerance must be positive and finite, got {}",
                self.tolerance
            )));
        }
        if let Some((k, [lo, hi])) =
            self.limits
                .iter()
                .flatten()
                .enumerate()
                .find(|(_, [lo, hi])| {
                    lo.partial_cmp(hi)
                        .is_none_or(|o| o == std::cmp::Ordering::Greater)
                })
        {
            return Err(IkError::Invalid(format!(
                "limit {k} is [{lo}, {hi}]: lower must not exceed upper, and neither be NaN"
            )));
        }
        let finite = |r: &Residual<N, R>| {
            finite_slice(r.error.as_slice()) && finite_slice(r.jacobian.as_slice())
        };
        let mut q = self.clamp(q0);
        let mut r = residual(&q);
        if !(finite_slice(q.as_slice()) && finite(&r)) {
            return Err(IkError::NonFinite { q });
        }
        let mut norm = r.error.norm();
        let mut mu = 1.0;
        let mut iterations = 0;
        while norm > self.tolerance && iterations < self.max_iterations {
            iterations += 1;
            let mut accepted = false;
            while mu <= MAX_MU {
                let lambda = mu * norm * norm;
                let Some(step) = self.limited_step(&q, &r, lambda) else {
                    mu *= 10.0;
                    continue;
                };
                let trial_q = self.clamp(q + step);
                let trial = residual(&trial_q);
                let trial_norm = trial.error.norm();
                if finite(&trial) && trial_norm < norm {
                    (q, r, norm) = (trial_q, trial, trial_norm);
                    mu = (mu * 0.1).max(1e-6);
                    accepted = true;
                    break;
                }
                mu *= 10.0;
            }
            if !accepted {
                break;
            }
        }
        if norm <= self.tolerance {
            Ok(IkSolution {
                q,
                residual: r.error,
                iterations,
            })
        } else {
            Err(IkError::Unreachable {
                norm,
                residual: r.error,
                closest: q,
                iterations,
                tolerance: self.tolerance,
            })
        }
    }
}

impl<const N: usize> Ik<N> {
    /// Solves for the frame output named `frame` of `system` (a URDF link
    /// `link_<name>`, a tool frame, any `frame(R, p)`) to reach `target` at
    /// time `t`, from `q0`: the residual [p* − p; log(R* Rᵀ)] with the
    /// frame's Jacobian in world-aligned axes at its origin.
    pub fn solve_frame<S: Outputs<N> + ?Sized>(
        &self,
        system: &S,
        frame: &str,
        target: &FrameTarget,
        t: f64,
        q0: SVector<f64, N>,
    ) -> Result<IkSolution<N, 6>, IkError<N, 6>> {
        let index = frame_index(system, frame)?;
        self.solve(q0, |q| {
            let world = ReferenceFrame::LocalWorldAligned;
            match (
                system.frame_pose(index, t, q),
                system.frame_jacobian(index, t, q, world),
            ) {
                (Ok(pose), Ok(j)) => target.residual(&pose.rotation, &pose.position, &j),
                // Not finite there: a rejected trial, or NonFinite at the start.
                _ => not_finite(),
            }
        })
    }

    /// Solves for the output named `output` of `system` to reach the
    /// position `target` at time `t`, from `q0`: a vector output of R
    /// entries (a point), or for R = 3 the origin of a frame output.
    pub fn solve_position<S: Outputs<N> + ?Sized, const R: usize>(
        &self,
        system: &S,
        output: &str,
        target: &PositionTarget<R>,
        t: f64,
        q0: SVector<f64, N>,
    ) -> Result<IkSolution<N, R>, IkError<N, R>> {
        let index = S::output_index(output)?;
        let spec = S::output_spec(index)?;
        let frame = match spec.shape {
            Shape::Vector(n) if n == R => false,
            Shape::Frame if R == 3 => true,
            shape => {
                return Err(IkError::Invalid(format!(
                    "output `{output}` is a {shape:?}: a position of {R} entries needs a vector of \
                     {R} entries{}",
                    if R == 3 { " or a frame" } else { "" }
                )));
            }
        };
        if spec.depends_on_velocity {
            return Err(OutputError::DependsOnVelocity {
                name: spec.name,
                quantity: "Jacobian",
            }
            .into());
        }
        self.solve(q0, |q| {
            let zero = SVector::<f64, N>::zeros();
            let (mut p, mut j) = (SVector::<f64, R>::zeros(), SMatrix::<f64, R, N>::zeros());
            let ok = if frame {
                let world = ReferenceFrame::LocalWorldAligned;
                match (
                    system.frame_pose(index, t, q),
                    system.frame_jacobian(index, t, q, world),
                ) {
                    (Ok(pose), Ok(jf)) => {
                        p.copy_from_slice(&pose.position.as_slice()[..R]);
                        j.copy_from(&jf.fixed_rows::<R>(0));
                        true
                    }
                    _ => false,
                }
            } else {
                system
                    .output_into(
                        index,
                        crate::kinematics::Quantity::Value,
                        t,
                        q,
                        &zero,
                        p.as_mut_slice(),
                    )
                    .and_then(|()| {
                        system.output_into(
                            index,
                            crate::kinematics::Quantity::Jacobian,
                            t,
                            q,
                            &zero,
                            j.as_mut_slice(),
                        )
                    })
                    .is_ok()
            };
            if ok {
                target.residual(&p, &j)
            } else {
                not_finite()
            }
        })
    }
}

/// The index of the frame output `frame`, or why it is none.
fn frame_index<const N: usize, S: Outputs<N> + ?Sized>(
    _system: &S,
    frame: &str,
) -> Result<usize, OutputError> {
    let index = S::output_index(frame)?;
    let spec = S::output_spec(index)?;
    if spec.shape == Shape::Frame {
        Ok(index)
    } else {
        Err(OutputError::NotAFrame {
            name: spec.name,
            shape: spec.shape,
        })
    }
}

/// A residual that [`Ik::solve`] rejects as a trial (and refuses at the start).
fn not_finite<const N: usize, const R: usize>() -> Residual<N, R> {
    Residual {
        error: SVector::repeat(f64::NAN),
        jacobian: SMatrix::repeat(f64::NAN),
    }
}

/// The damped least-squares step for `r` with damping λ, by Cholesky; `None`
/// when the damped normal matrix is not numerically positive definite.
fn damped_step<const N: usize, const R: usize>(
    r: &Residual<N, R>,
    lambda: f64,
) -> Option<SVector<f64, N>> {
    let j = &r.jacobian;
    if R <= N {
        let a = j * j.transpose() + SMatrix::<f64, R, R>::identity() * lambda;
        let y = a.cholesky()?.solve(&r.error);
        Some(j.transpose() * y)
    } else {
        let a = j.transpose() * j + SMatrix::<f64, N, N>::identity() * lambda;
        Some(a.cholesky()?.solve(&(j.transpose() * r.error)))
    }
}

/// Whether every entry is finite.
fn finite_slice(values: &[f64]) -> bool {
    values.iter().all(|x| x.is_finite())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::Outputs;
    use crate::task_space::planar_arm::Arm;
    use nalgebra::{Rotation3, SMatrix, Vector2, Vector3};

    fn arm3() -> Arm<3> {
        Arm {
            l: [0.6, 0.5, 0.3],
            m: [1.0, 1.0, 1.0],
            g: 0.0,
        }
    }

    /// A deterministic generator in [0, 1) (a 64-bit LCG's top bits).
    struct Lcg(u64);
    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
        fn range(&mut self, lo: f64, hi: f64) -> f64 {
            lo + (hi - lo) * self.next()
        }
    }

    /// The planar arm's tip as a "frame" (x, y, heading φ = θ1 + θ2 + θ3),
    /// solved to 1e-10 for 50 targets made by forward kinematics of random
    /// configurations, from one fixed start, within the default 50 iterations.
    #[test]
    fn planar_poses_from_forward_kinematics_are_reached() {
        let arm = arm3();
        let mut rng = Lcg(7);
        let pose = |q: &Vector3<f64>| {
            let p = arm.tip(q);
            Vector3::new(p.x, p.y, q.sum())
        };
        let jac = |q: &Vector3<f64>| {
            let j = arm.tip_jacobian(q);
            SMatrix::<f64, 3, 3>::new(
                j[(0, 0)],
                j[(0, 1)],
                j[(0, 2)],
                j[(1, 0)],
                j[(1, 1)],
                j[(1, 2)],
                1.0,
                1.0,
                1.0,
            )
        };
        for _ in 0..50 {
            let truth = Vector3::new(
                rng.range(-3.0, 3.0),
                rng.range(0.3, 2.8),
                rng.range(-2.8, -0.3),
            );
            let target = PositionTarget::new(pose(&truth)).unwrap();
            let s = Ik::new()
                .solve(Vector3::new(0.0, 1.0, -1.0), |q| {
                    target.residual(&pose(q), &jac(q))
                })
                .unwrap_or_else(|e| panic!("{truth}: {e}"));
            assert!((pose(&s.q) - pose(&truth)).norm() <= 1e-10);
            assert!(s.residual.norm() <= 1e-10);
        }
    }

    /// The redundant arm's tip position (2 rows, 3 joints) within joint
    /// limits: solutions respect the limits; a target reachable only past a
    /// limit is reported with the closest configuration, which sits on it.
    #[test]
    fn limits_are_respected_and_a_target_beyond_them_is_unreachable() {
        let arm = arm3();
        let limits = [[-1.0, 1.0], [0.0, 1.5], [0.0, 1.5]];
        let ik = Ik::new().limits(limits).max_iterations(200);
        let tip = |target: &PositionTarget<2>, q: &Vector3<f64>| {
            target.residual(&arm.tip(q), &arm.tip_jacobian(q))
        };
        let reachable = PositionTarget::new(arm.tip(&Vector3::new(0.5, 1.0, 0.7))).unwrap();
        let s = ik
            .solve(Vector3::new(0.0, 0.2, 0.2), |q| tip(&reachable, q))
            .unwrap();
        for (x, [lo, hi]) in s.q.iter().zip(&limits) {
            assert!(lo <= x && x <= hi, "{}", s.q);
        }
        assert!((arm.tip(&s.q) - reachable.position()).norm() <= 1e-10);
        // Straight down needs θ1 ≈ −π/2: beyond [−1, 1] with the others bent
        // the same way.
        let below = PositionTarget::new(Vector2::new(0.0, -1.2)).unwrap();
        match ik.solve(Vector3::new(0.0, 0.2, 0.2), |q| tip(&below, q)) {
            Err(IkError::Unreachable {
                norm,
                closest,
                residual,
                ..
            }) => {
                assert!(norm > 0.1, "{norm}");
                assert!((residual.norm() - norm).abs() < 1e-15);
                assert_eq!(closest[0], -1.0, "{closest}");
                assert!((below.position() - arm.tip(&closest)).norm() == norm);
            }
            other => panic!("{other:?}"),
        }
    }

    /// Beyond the arm's reach (1.4 m): an error whose closest configuration
    /// is stretched toward the target, at the distance 2 − 1.4 = 0.6 m to
    /// 1e-6 (the damped steps approach the boundary linearly), never NaN.
    #[test]
    fn a_target_out_of_reach_reports_the_residual_and_the_closest_configuration() {
        let arm = arm3();
        let far = PositionTarget::new(Vector2::new(0.0, 2.0)).unwrap();
        let err = Ik::new()
            .solve(Vector3::new(0.3, 0.4, 0.2), |q| {
                far.residual(&arm.tip(q), &arm.tip_jacobian(q))
            })
            .unwrap_err();
        match &err {
            IkError::Unreachable {
                norm,
                closest,
                iterations,
                ..
            } => {
                assert!((norm - 0.6).abs() < 1e-6, "{norm}");
                assert!(finite_slice(closest.as_slice()));
                assert_eq!(*iterations, 50);
                assert!((arm.tip(closest).norm() - 1.4).abs() < 1e-6);
            }
            other => panic!("{other}"),
        }
        assert!(
            err.to_string().contains("target not reached: residual 6"),
            "{err}"
        );
    }

    /// Through the arm's hand-written outputs: a frame target (6 rows for 3
    /// joints, the R > N form of the step) and the positions of a vector
    /// output and of a frame's origin, each reached to 1e-10; outputs of
    /// the wrong shape or depending on q̇ are refused.
    #[test]
    fn frame_and_position_outputs_are_solved_by_name() {
        let arm = arm3();
        let truth = Vector3::new(0.4, 1.1, -0.7);
        let mut truth_frame = [0.0; 12];
        arm.write_output(
            0,
            crate::kinematics::Quantity::Value,
            0.0,
            &truth,
            &Vector3::zeros(),
            &mut truth_frame,
        );
        let pose = crate::kinematics::Pose::from_flat(&truth_frame);
        let target = FrameTarget::new(pose.rotation, pose.position).unwrap();
        let q0 = Vector3::new(0.0, 0.5, 0.5);
        let s = Ik::new()
            .solve_frame(&arm, "tool", &target, 0.0, q0)
            .unwrap();
        let (dp, dr) = target.errors(
            &Rotation3::from_axis_angle(&Vector3::z_axis(), s.q.sum()).into_inner(),
            &Vector3::new(arm.tip(&s.q).x, arm.tip(&s.q).y, 0.0),
        );
        assert!(dp <= 1e-10 && dr <= 1e-10, "{dp} {dr}");
        assert!((s.q - truth).amax() < 1e-8, "{} vs {truth}", s.q);

        let elbow = PositionTarget::new(arm.point(0, &truth)).unwrap();
        let s = Ik::new()
            .solve_position(&arm, "elbow", &elbow, 0.0, q0)
            .unwrap();
        assert!((arm.point(0, &s.q) - elbow.position()).norm() <= 1e-10);

        let origin = PositionTarget::new(pose.position).unwrap();
        let s = Ik::new()
            .solve_position(&arm, "tool", &origin, 0.0, q0)
            .unwrap();
        assert!((arm.tip(&s.q) - arm.tip(&truth)).norm() <= 1e-10);

        assert!(matches!(
            Ik::new().solve_frame(&arm, "elbow", &target, 0.0, q0),
            Err(IkError::Output(OutputError::NotAFrame { .. }))
        ));
        let scalar = PositionTarget::new(SVector::<f64, 1>::from([1.0])).unwrap();
        assert!(matches!(
            Ik::new().solve_position(&arm, "speed", &scalar, 0.0, q0),
            Err(IkError::Invalid(_))
        ));
        assert!(matches!(
            Ik::new().solve_position(&arm, "wrist", &elbow, 0.0, q0),
            Err(IkError::Output(OutputError::UnknownName { .. }))
        ));
    }

    #[test]
    fn non_finite_targets_and_rotations_that_are_not_are_refused() {
        assert!(matches!(
            PositionTarget::new(Vector2::new(f64::NAN, 0.0)),
            Err(TargetError::NonFinite { .. })
        ));
        assert!(matches!(
            FrameTarget::new(Matrix3::identity(), Vector3::new(0.0, f64::INFINITY, 0.0)),
            Err(TargetError::NonFinite { .. })
        ));
        assert!(matches!(
            FrameTarget::new(Matrix3::identity() * 1.01, Vector3::zeros()),
            Err(TargetError::NotARotation { .. })
        ));
        assert!(matches!(
            FrameTarget::new(-Matrix3::identity(), Vector3::zeros()),
            Err(TargetError::NotARotation { .. })
        ));
        // Kinematics undefined at the start (ln 0).
        let err = Ik::new()
            .solve(
                Vector2::new(1.0, 0.0),
                |q: &Vector2<f64>| Residual::<2, 1> {
                    error: SVector::from([q[1].ln()]),
                    jacobian: SMatrix::from([[1.0], [1.0 / q[1]]]),
                },
            )
            .unwrap_err();
        assert!(matches!(err, IkError::NonFinite { .. }), "{err}");
        let bad = Ik::<2>::new().limits([[1.0, 0.0], [0.0, 1.0]]);
        assert!(matches!(
            bad.solve(Vector2::zeros(), |_q| Residual::<2, 1> {
                error: SVector::zeros(),
                jacobian: SMatrix::zeros(),
            }),
            Err(IkError::Invalid(_))
        ));
    }

    /// The log map against rotations of known axis and angle, from 1e-12 rad
    /// (where an arc cosine of the trace would give 0 or 1.5e-8) to π − 1e-9,
    /// to 1e-15 relative in the rotation vector (2e-9 relative at π − 1e-9,
    /// where the symmetric part fixes the axis to about the square root of
    /// rounding over the distance to π: still 1e-9 of the angle).
    #[test]
    fn the_rotation_log_is_accurate_from_zero_to_pi() {
        let axes = [
            Vector3::new(1.0, 2.0, -0.5).normalize(),
            Vector3::new(0.0, 0.0, 1.0),
            Vector3::new(-0.3, 0.1, 0.9).normalize(),
        ];
        for axis in axes {
            for angle in [1e-12, 1e-6, 0.3, 1.5, 2.0, 3.0, std::f64::consts::PI - 1e-9] {
                let w = axis * angle;
                let r = *Rotation3::new(w).matrix();
                let log = rotation_log(&r);
                let tol = if angle > 3.1 { 2e-9 } else { 1e-15 };
                assert!(
                    (log - w).norm() <= tol * angle.max(1e-300) * 4.0,
                    "{angle}: {log} vs {w}"
                );
                // rotation_error is the log of R* Rᵀ.
                let base = *Rotation3::new(Vector3::new(0.2, -0.4, 0.1)).matrix();
                let e = rotation_error(&(r * base), &base);
                assert!((e - w).norm() <= 1e-9 * angle.max(1e-6), "{angle}: {e}");
            }
        }
        assert_eq!(rotation_log(&Matrix3::identity()), Vector3::zeros());
    }
}
