//! Operational-space (task-space) quantities of a system and a task-space
//! controller on them.
//!
//! A task is R coordinates x of the configuration (a point's position, a
//! frame's position and orientation) with velocity ẋ = J(q) q̇ and
//! acceleration ẍ = J q̈ + b(q, q̇), b the bias acceleration J̇ q̇. With the
//! mass matrix M:
//!
//! - the task-space inertia Λ = (J M⁻¹ Jᵀ)⁻¹, the inertia the task "feels"
//!   (a force F at the task moves it as Λ ẍ = F when nothing else acts);
//! - the dynamically consistent generalized inverse J̄ = M⁻¹ Jᵀ Λ: J J̄ = I,
//!   and torques of the form (I − Jᵀ J̄ᵀ) τ₀ leave the task's acceleration
//!   unchanged (J M⁻¹ (I − Jᵀ J̄ᵀ) = 0);
//!
//! both by [`task_space`], from a Cholesky factorization of M (no inverse
//! of M is formed), with an error value, not a huge or NaN Λ, where J M⁻¹ Jᵀ
//! is singular (an arm stretched straight, a wrist at gimbal lock).
//!
//! [`TaskSpacePd`] is a task-space PD controller with gravity compensation,
//! an [`Input`] for a system whose inputs are its generalized forces, on any
//! [`Task`]: a closure, or [`FrameTask`], a frame output of a generated
//! system (through [`Outputs`]) following a reference pose.
//!
//! ```
//! use lagrangian_runtime::task_space::task_space;
//! use nalgebra::{Matrix2, Matrix2x3, Matrix3};
//!
//! let m = Matrix3::new(3.0, 1.0, 0.0, 1.0, 2.0, 0.5, 0.0, 0.5, 1.0);
//! let j = Matrix2x3::new(1.0, 0.5, 0.0, 0.0, 1.0, 1.0);
//! let ts = task_space(&m, &j)?;
//! // J J̄ = I and Λ (J M⁻¹ Jᵀ) = I.
//! assert!((j * ts.inverse - Matrix2::identity()).amax() < 1e-14);
//! assert!((ts.inertia * ts.mobility - Matrix2::identity()).amax() < 1e-14);
//! // A stretched arm: the two rows of J are parallel.
//! let stretched = Matrix2x3::new(1.0, 2.0, 0.0, 2.0, 4.0, 0.0);
//! assert!(task_space(&m, &stretched).is_err());
//! # Ok::<(), lagrangian_runtime::task_space::TaskSpaceError>(())
//! ```

use std::sync::Mutex;

use nalgebra::{SMatrix, SVector};

use crate::System;
use crate::input::Input;
use crate::kinematics::{OutputError, Outputs, Pose, Quantity, Shape};

/// The smallest relative pivot of J M⁻¹ Jᵀ accepted as a task of full rank,
/// the rule of [`crate::constraint::RANK_TOLERANCE`]: the pivot over its
/// diagonal entry is the squared sine of the angle (in the M⁻¹ metric)
/// between a row of J and the span of the rows before it. Below 1e-12 (an
/// angle under 1e-6 rad) Λ would lose about 12 of its 16 digits and the
/// forces a controller asks along the lost direction would grow without
/// bound; an arm at a singular configuration has 0 (to rounding).
pub const SINGULARITY_TOLERANCE: f64 = 1e-12;

/// Why the task-space quantities could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TaskSpaceError {
    /// M is not positive definite (its Cholesky factorization failed).
    #[error("the mass matrix is not positive definite")]
    MassNotPositiveDefinite,
    /// M or J holds NaN or an infinity.
    #[error("the mass matrix or the task Jacobian is not finite")]
    NonFinite,
    /// J M⁻¹ Jᵀ is singular: row `row` of J is, within
    /// [`SINGULARITY_TOLERANCE`], zero or a combination of the rows before it.
    #[error(
        "the task is singular: row {row} of its Jacobian is zero or depends on the rows before it \
         (relative pivot {pivot:e} of J M⁻¹ Jᵀ, at most {SINGULARITY_TOLERANCE:e})"
    )]
    Singular {
        /// The first dependent row of J.
        row: usize,
        /// Its pivot in the Cholesky factorization of J M⁻¹ Jᵀ over its
        /// diagonal entry (1 for a row M⁻¹-orthogonal to the others, 0 for
        /// a dependent one).
        pivot: f64,
    },
    /// The controller's system does not take its generalized forces as
    /// inputs: ∂f/∂u is not the identity ([`TaskSpacePd::new`]).
    #[error(
        "the inputs are not the generalized forces: ∂f{row}/∂u{column} = {value} \
         (the identity is needed)"
    )]
    InputsNotForces {
        /// Row of ∂f/∂u (a coordinate).
        row: usize,
        /// Column (an input).
        column: usize,
        /// The entry found.
        value: f64,
    },
    /// A task's output could not be evaluated (unknown, not a frame, not
    /// finite).
    #[error(transparent)]
    Output(#[from] OutputError),
    /// A gain is NaN, infinite or negative.
    #[error("the {name} gain {index} must be finite and non-negative, got {value}")]
    InvalidGain {
        /// `kp`, `kd` or `null-space damping`.
        name: &'static str,
        /// Which entry.
        index: usize,
        /// Its value.
        value: f64,
    },
}

/// The task-space quantities at one configuration, from [`task_space`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TaskSpace<const N: usize, const R: usize> {
    /// The task Jacobian J.
    pub jacobian: SMatrix<f64, R, N>,
    /// J M⁻¹ Jᵀ, the task-space mobility (Λ⁻¹).
    pub mobility: SMatrix<f64, R, R>,
    /// Λ = (J M⁻¹ Jᵀ)⁻¹, the task-space inertia (symmetric positive definite).
    pub inertia: SMatrix<f64, R, R>,
    /// J̄ = M⁻¹ Jᵀ Λ, the dynamically consistent generalized inverse of J.
    pub inverse: SMatrix<f64, N, R>,
}

impl<const N: usize, const R: usize> TaskSpace<N, R> {
    /// The null-space projector of the joint torques, I − Jᵀ J̄ᵀ: the torques
    /// it passes do not accelerate the task.
    pub fn null_space_projector(&self) -> SMatrix<f64, N, N> {
        SMatrix::<f64, N, N>::identity() - self.jacobian.transpose() * self.inverse.transpose()
    }
}

/// Λ = (J M⁻¹ Jᵀ)⁻¹ and J̄ = M⁻¹ Jᵀ Λ for the mass matrix `m` and the task
/// Jacobian `j`, through the Cholesky factorization M = L Lᵀ (J M⁻¹ Jᵀ = YᵀY
/// with Y = L⁻¹ Jᵀ) and that of J M⁻¹ Jᵀ, whose pivots are tested.
///
/// Errors, never NaN or a huge Λ: [`TaskSpaceError::NonFinite`],
/// [`TaskSpaceError::MassNotPositiveDefinite`], and
/// [`TaskSpaceError::Singular`] when a relative pivot of J M⁻¹ Jᵀ is at most
/// [`SINGULARITY_TOLERANCE`] (R > N is always singular).
pub fn task_space<const N: usize, const R: usize>(
    m: &SMatrix<f64, N, N>,
    j: &SMatrix<f64, R, N>,
) -> Result<TaskSpace<N, R>, TaskSpaceError> {
    if !(finite_slice(m.as_slice()) && finite_slice(j.as_slice())) {
        return Err(TaskSpaceError::NonFinite);
    }
    let chol = m
        .cholesky()
        .ok_or(TaskSpaceError::MassNotPositiveDefinite)?;
    // M⁻¹ Jᵀ by the factorization, and J M⁻¹ Jᵀ from it (symmetrized: the
    // product is symmetric only to rounding).
    let minv_jt = chol.solve(&j.transpose());
    let a = j * minv_jt;
    let mobility = (a + a.transpose()) * 0.5;
    let l = factor_tested(&mobility)?;
    // Λ = A⁻¹ column by column from A's factor.
    let mut inertia = SMatrix::<f64, R, R>::identity();
    for c in 0..R {
        let mut col = inertia.column(c).into_owned();
        forward_back(&l, &mut col);
        inertia.set_column(c, &col);
    }
    let inertia = (inertia + inertia.transpose()) * 0.5;
    let inverse = minv_jt * inertia;
    Ok(TaskSpace {
        jacobian: *j,
        mobility,
        inertia,
        inverse,
    })
}

/// The lower Cholesky factor of the symmetric `a`, each pivot tested against
/// [`SINGULARITY_TOLERANCE`] times its diagonal entry.
fn factor_tested<const R: usize>(
    a: &SMatrix<f64, R, R>,
) -> Result<SMatrix<f64, R, R>, TaskSpaceError> {
    let mut l = SMatrix::<f64, R, R>::zeros();
    for k in 0..R {
        let diag = a[(k, k)];
        let mut d = diag;
        for p in 0..k {
            d -= l[(k, p)] * l[(k, p)];
        }
        let pivot = if diag > 0.0 { d / diag } else { 0.0 };
        // NaN compares as not greater: refused too.
        if pivot.partial_cmp(&SINGULARITY_TOLERANCE) != Some(std::cmp::Ordering::Greater) {
            return Err(TaskSpaceError::Singular { row: k, pivot });
        }
        let lkk = d.sqrt();
        l[(k, k)] = lkk;
        for i in k + 1..R {
            let mut x = a[(i, k)];
            for p in 0..k {
                x -= l[(i, p)] * l[(k, p)];
            }
            l[(i, k)] = x / lkk;
        }
    }
    Ok(l)
}

/// Solves L Lᵀ x = b in place.
fn forward_back<const R: usize>(l: &SMatrix<f64, R, R>, b: &mut SVector<f64, R>) {
    for i in 0..R {
        for p in 0..i {
            b[i] -= l[(i, p)] * b[p];
        }
        b[i] /= l[(i, i)];
    }
    for i in (0..R).rev() {
        for p in i + 1..R {
            b[i] -= l[(p, i)] * b[p];
        }
        b[i] /= l[(i, i)];
    }
}

/// What a task-space controller reads of its task at one state (t, q, q̇):
/// the Jacobian and bias of the task coordinates x, and the reference's
/// error from them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TaskState<const N: usize, const R: usize> {
    /// J(t, q), with ẋ = J q̇ (+ any explicit-time part).
    pub jacobian: SMatrix<f64, R, N>,
    /// The bias acceleration b(t, q, q̇): ẍ = J q̈ + b.
    pub bias: SVector<f64, R>,
    /// The error e = x_d(t) − x(q): a position difference, and for an
    /// orientation the rotation vector log(R_d Rᵀ) (see
    /// [`crate::ik::rotation_error`]), in the axes of J's rows.
    pub error: SVector<f64, R>,
    /// The velocity error ẋ_d(t) − ẋ (for an orientation ω_d − ω).
    pub velocity_error: SVector<f64, R>,
    /// The reference's acceleration ẍ_d(t), fed forward (0 to regulate to a
    /// fixed target).
    pub acceleration: SVector<f64, R>,
}

/// A task for [`TaskSpacePd`]: its [`TaskState`] at (t, q, q̇), or why there
/// is none. Closures `Fn(f64, &q, &q̇) -> Result<TaskState, TaskSpaceError>`
/// are tasks; [`FrameTask`] tracks a frame output of a generated system.
pub trait Task<const N: usize, const R: usize> {
    /// The task's Jacobian, bias and errors at (t, q, q̇).
    fn state(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        v: &SVector<f64, N>,
    ) -> Result<TaskState<N, R>, TaskSpaceError>;
}

impl<F, const N: usize, const R: usize> Task<N, R> for F
where
    F: Fn(f64, &SVector<f64, N>, &SVector<f64, N>) -> Result<TaskState<N, R>, TaskSpaceError>,
{
    fn state(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        v: &SVector<f64, N>,
    ) -> Result<TaskState<N, R>, TaskSpaceError> {
        self(t, q, v)
    }
}

/// Where a frame should be at one time: its pose, and its spatial velocity
/// and acceleration in world-aligned axes at its origin (linear part first:
/// ṗ and ω, then p̈ and ω̇).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameReference {
    /// The pose.
    pub pose: Pose,
    /// (ṗ, ω).
    pub velocity: SVector<f64, 6>,
    /// (p̈, ω̇).
    pub acceleration: SVector<f64, 6>,
}

/// A [`Task`] of six rows: a frame output of a generated system (an
/// [`Outputs`] implementation; a URDF link `link_<name>`, a tool frame, any
/// `frame(R, p)`) following a reference `Fn(t) -> FrameReference`. Rows 0–2
/// are the position of the frame's origin, 3–5 its orientation, in
/// world-aligned axes at the origin (Pinocchio's LOCAL_WORLD_ALIGNED): J the
/// frame's geometric Jacobian there, b its classical acceleration at q̈ = 0,
/// e = [p_d − p; log(R_d Rᵀ)] ([`crate::ik::rotation_error`]), ė = [ṗ_d − ṗ;
/// ω_d − ω].
pub struct FrameTask<'a, S: ?Sized, F> {
    system: &'a S,
    index: usize,
    reference: F,
}

impl<S: ?Sized, F> std::fmt::Debug for FrameTask<'_, S, F> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FrameTask")
            .field("index", &self.index)
            .finish_non_exhaustive()
    }
}

impl<'a, S: ?Sized, F> FrameTask<'a, S, F> {
    /// The task of the frame output named `frame` of `system`; an error when
    /// there is no such output or it is not a frame.
    pub fn new<const N: usize>(
        system: &'a S,
        frame: &str,
        reference: F,
    ) -> Result<Self, OutputError>
    where
        S: Outputs<N>,
        F: Fn(f64) -> FrameReference,
    {
        let index = S::output_index(frame)?;
        let spec = S::output_spec(index)?;
        if spec.shape != Shape::Frame {
            return Err(OutputError::NotAFrame {
                name: spec.name,
                shape: spec.shape,
            });
        }
        Ok(FrameTask {
            system,
            index,
            reference,
        })
    }

    /// The frame's index in the system's `OUTPUTS`.
    pub fn index(&self) -> usize {
        self.index
    }
}

impl<S, F, const N: usize> Task<N, 6> for FrameTask<'_, S, F>
where
    S: Outputs<N> + ?Sized,
    F: Fn(f64) -> FrameReference,
{
    fn state(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        v: &SVector<f64, N>,
    ) -> Result<TaskState<N, 6>, TaskSpaceError> {
        // The world-aligned quantities are the ones generated code writes:
        // one evaluation each.
        let (i, zero) = (self.index, SVector::<f64, N>::zeros());
        let mut flat = [0.0; 12];
        self.system
            .output_into(i, Quantity::Value, t, q, &zero, &mut flat)?;
        let pose = Pose::from_flat(&flat);
        let mut jacobian = SMatrix::<f64, 6, N>::zeros();
        self.system
            .output_into(i, Quantity::Jacobian, t, q, &zero, jacobian.as_mut_slice())?;
        let mut velocity = SVector::<f64, 6>::zeros();
        self.system
            .output_into(i, Quantity::Velocity, t, q, v, velocity.as_mut_slice())?;
        let mut bias = SVector::<f64, 6>::zeros();
        self.system
            .output_into(i, Quantity::BiasAcceleration, t, q, v, bias.as_mut_slice())?;
        let r = (self.reference)(t);
        let dp = r.pose.position - pose.position;
        let dr = crate::ik::rotation_error(&r.pose.rotation, &pose.rotation);
        Ok(TaskState {
            jacobian,
            bias,
            error: SVector::<f64, 6>::from([dp[0], dp[1], dp[2], dr[0], dr[1], dr[2]]),
            velocity_error: r.velocity - velocity,
            acceleration: r.acceleration,
        })
    }
}

/// Where and why a [`TaskSpacePd`] could not give a torque.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("task-space control failed at t = {t} s, q = {q:?}: {error}")]
pub struct ControlFailure {
    /// The time of the call.
    pub t: f64,
    /// The configuration.
    pub q: Vec<f64>,
    /// What failed.
    pub error: TaskSpaceError,
}

/// A task-space PD controller with gravity compensation (the
/// operational-space formulation), for a system whose N inputs are its
/// generalized forces (M q̈ = f(t, q, q̇, 0) + u, checked by
/// [`TaskSpacePd::new`]):
///
/// τ = −f(t, q, q̇, 0) + Jᵀ Λ (ẍ_d + K_d ė + K_p e − b) − (I − Jᵀ J̄ᵀ) D q̇,
///
/// with e, ė, ẍ_d, J and b from the [`Task`], Λ and J̄ from [`task_space`]
/// on the system's M, and D the null-space damping. −f(t, q, q̇, 0) is the
/// gravity (and velocity) compensation: for a robot g(q) + C(q, q̇) q̇. The
/// closed loop then has ë + K_d ė + K_p e = 0 on each task coordinate (for a
/// position task exactly; for an orientation, with ė = ω_d − ω, to first
/// order in e), and the joint motion the task leaves free is damped by D
/// without disturbing the task.
///
/// [`Input::input`] cannot return an error: where [`task_space`] fails (a
/// singular configuration) the torque is NaN, which the integrators report
/// as a non-finite input at that time and state, and the reason is kept for
/// [`TaskSpacePd::failure`].
pub struct TaskSpacePd<'a, S: ?Sized, T, const N: usize, const R: usize> {
    system: &'a S,
    task: T,
    kp: SVector<f64, R>,
    kd: SVector<f64, R>,
    null_damping: f64,
    failure: Mutex<Option<ControlFailure>>,
}

impl<S: ?Sized, T, const N: usize, const R: usize> std::fmt::Debug for TaskSpacePd<'_, S, T, N, R> {
    /// The gains and the recorded failure (the system and the task are opaque).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TaskSpacePd")
            .field("kp", &self.kp)
            .field("kd", &self.kd)
            .field("null_damping", &self.null_damping)
            .field("failure", &self.failure)
            .finish_non_exhaustive()
    }
}

impl<'a, S, T, const N: usize, const R: usize> TaskSpacePd<'a, S, T, N, R>
where
    S: System<N, N> + ?Sized,
    T: Task<N, R>,
{
    /// The controller of `task` on `system` with the gains `kp`, `kd` per
    /// task coordinate and no null-space damping. Checks that the inputs
    /// are the generalized forces: ∂f/∂u = I (to 1e-9 relative to f's scale) at
    /// q = 0, q̇ = 0, t = 0, where f is affine in u.
    pub fn new(
        system: &'a S,
        task: T,
        kp: SVector<f64, R>,
        kd: SVector<f64, R>,
    ) -> Result<Self, TaskSpaceError> {
        check_gains("kp", kp.as_slice())?;
        check_gains("kd", kd.as_slice())?;
        let (q, v) = (SVector::<f64, N>::zeros(), SVector::<f64, N>::zeros());
        let f0 = system.forcing(0.0, &q, &v, &SVector::zeros());
        let scale = 1.0 + f0.amax();
        for column in 0..N {
            let mut u = SVector::<f64, N>::zeros();
            u[column] = 1.0;
            let b = system.forcing(0.0, &q, &v, &u) - f0;
            for row in 0..N {
                let expected = if row == column { 1.0 } else { 0.0 };
                // f's rounding at its scale is about 1e-16 · scale; 1e-9 is
                // far above it and far below any real coupling.
                if (b[row] - expected).abs().is_nan() || (b[row] - expected).abs() > 1e-9 * scale {
                    return Err(TaskSpaceError::InputsNotForces {
                        row,
                        column,
                        value: b[row],
                    });
                }
            }
        }
        Ok(TaskSpacePd {
            system,
            task,
            kp,
            kd,
            null_damping: 0.0,
            failure: Mutex::new(None),
        })
    }

    /// Damps the joint motion the task leaves free (a redundant arm's
    /// self-motion) by `damping` (N m s/rad), projected so that it does not
    /// accelerate the task.
    pub fn null_damping(mut self, damping: f64) -> Result<Self, TaskSpaceError> {
        check_gains("null-space damping", &[damping])?;
        self.null_damping = damping;
        Ok(self)
    }

    /// The torque at (t, q, q̇), or why there is none.
    pub fn torque(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        v: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, TaskSpaceError> {
        let (m, f0) = self
            .system
            .mass_matrix_and_forcing(t, q, v, &SVector::zeros());
        let s = self.task.state(t, q, v)?;
        let ts = task_space(&m, &s.jacobian)?;
        let a = s.acceleration
            + self.kd.component_mul(&s.velocity_error)
            + self.kp.component_mul(&s.error)
            - s.bias;
        let mut tau = -f0 + s.jacobian.transpose() * (ts.inertia * a);
        if self.null_damping != 0.0 {
            tau -= ts.null_space_projector() * (v * self.null_damping);
        }
        if finite_slice(tau.as_slice()) {
            Ok(tau)
        } else {
            Err(TaskSpaceError::NonFinite)
        }
    }

    /// The first failure of [`Input::input`] since the controller was made,
    /// with its time and configuration.
    pub fn failure(&self) -> Option<ControlFailure> {
        self.failure
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .clone()
    }
}

fn check_gains(name: &'static str, gains: &[f64]) -> Result<(), TaskSpaceError> {
    match gains.iter().position(|g| !(g.is_finite() && *g >= 0.0)) {
        Some(index) => Err(TaskSpaceError::InvalidGain {
            name,
            index,
            value: gains[index],
        }),
        None => Ok(()),
    }
}

impl<S, T, const N: usize, const R: usize> Input<N, N> for TaskSpacePd<'_, S, T, N, R>
where
    S: System<N, N> + ?Sized,
    T: Task<N, R>,
{
    fn input(&self, t: f64, q: &SVector<f64, N>, v: &SVector<f64, N>) -> SVector<f64, N> {
        match self.torque(t, q, v) {
            Ok(tau) => tau,
            Err(error) => {
                let mut first = self
                    .failure
                    .lock()
                    .unwrap_or_else(std::sync::PoisonError::into_inner);
                if first.is_none() {
                    *first = Some(ControlFailure {
                        t,
                        q: q.iter().copied().collect(),
                        error,
                    });
                }
                SVector::repeat(f64::NAN)
            }
        }
    }
}

/// Whether every entry is finite.
fn finite_slice(values: &[f64]) -> bool {
    values.iter().all(|x| x.is_finite())
}

/// A planar arm of N revolute joints for the tests of this module and of
/// [`crate::ik`]: massless links of lengths `l`, point masses `m` at their
/// ends, gravity g along −y, joint torques as inputs, with its tip's
/// kinematics in closed form.
#[cfg(test)]
pub(crate) mod planar_arm {
    use nalgebra::{SMatrix, SVector, Vector2};

    use crate::System;
    use crate::kinematics::{OutputSpec, Outputs, Pose, Quantity, Shape};

    pub struct Arm<const N: usize> {
        pub l: [f64; N],
        pub m: [f64; N],
        pub g: f64,
    }

    impl<const N: usize> Arm<N> {
        /// Absolute angles φ_k = θ_1 + … + θ_k.
        fn phi(q: &SVector<f64, N>) -> [f64; N] {
            let mut phi = [0.0; N];
            let mut s = 0.0;
            for k in 0..N {
                s += q[k];
                phi[k] = s;
            }
            phi
        }

        /// The position of the end of link `i` (the tip for `i = N − 1`).
        pub fn point(&self, i: usize, q: &SVector<f64, N>) -> Vector2<f64> {
            let phi = Self::phi(q);
            (0..=i)
                .map(|k| self.l[k] * Vector2::new(phi[k].cos(), phi[k].sin()))
                .sum()
        }

        /// ∂(point i)/∂q.
        pub fn point_jacobian(&self, i: usize, q: &SVector<f64, N>) -> SMatrix<f64, 2, N> {
            let phi = Self::phi(q);
            let mut j = SMatrix::<f64, 2, N>::zeros();
            for c in 0..=i {
                for (l, phi) in self.l.iter().zip(&phi).take(i + 1).skip(c) {
                    j[(0, c)] -= l * phi.sin();
                    j[(1, c)] += l * phi.cos();
                }
            }
            j
        }

        /// J̇ q̇ of point i: the centripetal terms −Σ l_k φ̇_k² (cos φ_k, sin φ_k).
        pub fn point_bias(
            &self,
            i: usize,
            q: &SVector<f64, N>,
            v: &SVector<f64, N>,
        ) -> Vector2<f64> {
            let (phi, rate) = (Self::phi(q), Self::phi(v));
            (0..=i)
                .map(|k| -self.l[k] * rate[k].powi(2) * Vector2::new(phi[k].cos(), phi[k].sin()))
                .sum()
        }

        pub fn tip(&self, q: &SVector<f64, N>) -> Vector2<f64> {
            self.point(N - 1, q)
        }

        pub fn tip_jacobian(&self, q: &SVector<f64, N>) -> SMatrix<f64, 2, N> {
            self.point_jacobian(N - 1, q)
        }

        pub fn tip_bias(&self, q: &SVector<f64, N>, v: &SVector<f64, N>) -> Vector2<f64> {
            self.point_bias(N - 1, q, v)
        }
    }

    /// Outputs of the arm, written by hand: `tool`, the frame at the tip
    /// turned by the absolute angle of the last link about z; `elbow`, the
    /// end of the first link; `speed`, the tip's speed (depends on q̇).
    impl<const N: usize> Outputs<N> for Arm<N> {
        const OUTPUTS: &'static [OutputSpec] = &[
            OutputSpec {
                name: "tool",
                shape: Shape::Frame,
                depends_on_velocity: false,
            },
            OutputSpec {
                name: "elbow",
                shape: Shape::Vector(2),
                depends_on_velocity: false,
            },
            OutputSpec {
                name: "speed",
                shape: Shape::Scalar,
                depends_on_velocity: true,
            },
        ];

        fn write_output(
            &self,
            index: usize,
            quantity: Quantity,
            _t: f64,
            q: &SVector<f64, N>,
            v: &SVector<f64, N>,
            out: &mut [f64],
        ) {
            let frame_jacobian = |q: &SVector<f64, N>| {
                let j = self.tip_jacobian(q);
                let mut jf = SMatrix::<f64, 6, N>::zeros();
                for c in 0..N {
                    jf[(0, c)] = j[(0, c)];
                    jf[(1, c)] = j[(1, c)];
                    jf[(5, c)] = 1.0;
                }
                jf
            };
            match (index, quantity) {
                (0, Quantity::Value) => {
                    let p = self.tip(q);
                    let pose = Pose {
                        rotation: *nalgebra::Rotation3::from_axis_angle(
                            &nalgebra::Vector3::z_axis(),
                            q.sum(),
                        )
                        .matrix(),
                        position: nalgebra::Vector3::new(p.x, p.y, 0.0),
                    };
                    out.copy_from_slice(&pose.to_flat());
                }
                (0, Quantity::Jacobian) => out.copy_from_slice(frame_jacobian(q).as_slice()),
                (0, Quantity::Velocity) => out.copy_from_slice((frame_jacobian(q) * v).as_slice()),
                (0, Quantity::BiasAcceleration) => {
                    let b = self.tip_bias(q, v);
                    out.copy_from_slice(&[b.x, b.y, 0.0, 0.0, 0.0, 0.0]);
                }
                (1, Quantity::Value) => out.copy_from_slice(self.point(0, q).as_slice()),
                (1, Quantity::Jacobian) => {
                    out.copy_from_slice(self.point_jacobian(0, q).as_slice())
                }
                (1, Quantity::Velocity) => {
                    out.copy_from_slice((self.point_jacobian(0, q) * v).as_slice())
                }
                (1, Quantity::BiasAcceleration) => {
                    out.copy_from_slice(self.point_bias(0, q, v).as_slice())
                }
                (2, Quantity::Value) => out[0] = (self.tip_jacobian(q) * v).norm(),
                _ => out.fill(f64::NAN),
            }
        }
    }

    impl<const N: usize> System<N, N> for Arm<N> {
        const COORDINATES: [&'static str; N] = ["theta"; N];
        const INPUTS: [&'static str; N] = ["tau"; N];

        fn mass_matrix(&self, _t: f64, q: &SVector<f64, N>) -> SMatrix<f64, N, N> {
            (0..N)
                .map(|i| {
                    let j = self.point_jacobian(i, q);
                    j.transpose() * j * self.m[i]
                })
                .sum()
        }

        fn forcing(
            &self,
            _t: f64,
            q: &SVector<f64, N>,
            v: &SVector<f64, N>,
            u: &SVector<f64, N>,
        ) -> SVector<f64, N> {
            let mut f = *u;
            for i in 0..N {
                let a = self.point_bias(i, q, v) + Vector2::new(0.0, self.g);
                f -= self.point_jacobian(i, q).transpose() * a * self.m[i];
            }
            f
        }

        fn kinetic_energy(&self, _t: f64, q: &SVector<f64, N>, v: &SVector<f64, N>) -> f64 {
            (0..N)
                .map(|i| 0.5 * self.m[i] * (self.point_jacobian(i, q) * v).norm_squared())
                .sum()
        }

        fn potential_energy(&self, _t: f64, q: &SVector<f64, N>) -> f64 {
            (0..N)
                .map(|i| self.m[i] * self.g * self.point(i, q).y)
                .sum()
        }

        fn generalized_forces(
            &self,
            _t: f64,
            _q: &SVector<f64, N>,
            _v: &SVector<f64, N>,
            u: &SVector<f64, N>,
        ) -> SVector<f64, N> {
            *u
        }

        fn momenta(&self, t: f64, q: &SVector<f64, N>, v: &SVector<f64, N>) -> SVector<f64, N> {
            self.mass_matrix(t, q) * v
        }
    }
}

#[cfg(test)]
mod tests {
    use super::planar_arm::Arm;
    use super::*;
    use crate::integrate::Solver;
    use nalgebra::{Matrix2, Matrix3, SMatrix, Vector2, Vector3};

    fn arm2() -> Arm<2> {
        Arm {
            l: [0.7, 0.5],
            m: [2.0, 1.5],
            g: 9.81,
        }
    }

    fn arm3() -> Arm<3> {
        Arm {
            l: [0.6, 0.5, 0.3],
            m: [2.0, 1.5, 0.8],
            g: 9.81,
        }
    }

    fn rel(a: f64, scale: f64) -> f64 {
        a / scale
    }

    /// A square J: Λ = J⁻ᵀ M J⁻¹ and J̄ = J⁻¹, formed here with LU inverses
    /// (an independent route), to 1e-12 of Λ's largest entry: a few
    /// roundings of products of O(1) numbers amplified by J's condition
    /// (below 10 at these states).
    #[test]
    fn square_task_inertia_is_the_inverse_jacobian_transform_of_m() {
        let arm = arm2();
        for q in [
            Vector2::new(0.3, 1.1),
            Vector2::new(-1.2, 2.4),
            Vector2::new(2.0, -0.7),
        ] {
            let m = arm.mass_matrix(0.0, &q);
            let j = arm.tip_jacobian(&q);
            let ts = task_space(&m, &j).unwrap();
            let ji = j.try_inverse().unwrap();
            let expected = ji.transpose() * m * ji;
            let scale = expected.amax();
            assert!(rel((ts.inertia - expected).amax(), scale) < 1e-12, "{q}");
            assert!((ts.inverse - ji).amax() < 1e-12 * ji.amax(), "{q}");
        }
    }

    /// A redundant arm (3 joints, a 2D tip task): J J̄ = I, Λ against
    /// (J M⁻¹ Jᵀ)⁻¹ formed with LU inverses, J̄ M-weighted (J̄ = M⁻¹ Jᵀ Λ, so
    /// that J̄ᵀ M J̄ = Λ), and the null-space projector's torques do not
    /// accelerate the tip: J M⁻¹ (I − Jᵀ J̄ᵀ) = 0.
    #[test]
    fn redundant_task_inverse_is_dynamically_consistent() {
        let arm = arm3();
        for q in [Vector3::new(0.3, 1.1, -0.4), Vector3::new(-1.2, 2.4, 0.9)] {
            let m = arm.mass_matrix(0.0, &q);
            let j = arm.tip_jacobian(&q);
            let ts = task_space(&m, &j).unwrap();
            let minv = m.try_inverse().unwrap();
            let expected = (j * minv * j.transpose()).try_inverse().unwrap();
            assert!(rel((ts.inertia - expected).amax(), expected.amax()) < 1e-12);
            assert!((j * ts.inverse - Matrix2::identity()).amax() < 1e-13);
            let back = ts.inverse.transpose() * m * ts.inverse;
            assert!(rel((back - ts.inertia).amax(), ts.inertia.amax()) < 1e-12);
            let leak = j * minv * ts.null_space_projector();
            assert!(leak.amax() < 1e-13 * (j * minv).amax(), "{leak}");
        }
    }

    /// Stretched straight (θ2 = 0) the tip cannot move along the arm: J M⁻¹ Jᵀ
    /// is singular, an error with the dependent row, never a huge Λ.
    /// Slightly bent (θ2 = 1e-3, pivot ≈ 1e-7) it is accepted.
    #[test]
    fn a_stretched_arm_is_singular() {
        let arm = arm2();
        for theta1 in [0.0, 0.4, -2.0] {
            let q = Vector2::new(theta1, 0.0);
            let err = task_space(&arm.mass_matrix(0.0, &q), &arm.tip_jacobian(&q)).unwrap_err();
            match err {
                // Row 0 is zero at θ1 = 0 (the tip on the x axis cannot move
                // along x); otherwise row 1 is parallel to row 0.
                TaskSpaceError::Singular { row, pivot } => {
                    assert_eq!(row, usize::from(theta1 != 0.0));
                    assert!(pivot < 1e-15, "{pivot}");
                }
                other => panic!("{other}"),
            }
        }
        let q = Vector2::new(0.4, 1e-3);
        assert!(task_space(&arm.mass_matrix(0.0, &q), &arm.tip_jacobian(&q)).is_ok());
        // More task rows than coordinates.
        let m = Matrix2::identity();
        let j = SMatrix::<f64, 3, 2>::new(1.0, 0.0, 0.0, 1.0, 1.0, 1.0);
        assert!(matches!(
            task_space(&m, &j),
            Err(TaskSpaceError::Singular { row: 2, .. })
        ));
    }

    #[test]
    fn bad_mass_matrices_are_errors() {
        let j = SMatrix::<f64, 1, 3>::new(1.0, 0.0, 0.0);
        let indefinite = Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, 1.0));
        assert_eq!(
            task_space(&indefinite, &j),
            Err(TaskSpaceError::MassNotPositiveDefinite)
        );
        let mut nan = Matrix3::identity();
        nan[(1, 2)] = f64::NAN;
        assert_eq!(task_space(&nan, &j), Err(TaskSpaceError::NonFinite));
        assert_eq!(
            task_space(&Matrix3::identity(), &(j * f64::INFINITY)),
            Err(TaskSpaceError::NonFinite)
        );
    }

    /// The tip of the redundant arm under gravity, started 2 cm off a
    /// circle it then tracks: with the operational-space law the tip error
    /// obeys ë + K_d ė + K_p e = 0, critically damped at ω = 10 rad/s
    /// (K_p = ω², K_d = 2ω), so e(t) = (e₀ + (ė₀ + ω e₀) t) e^{−ωt}. The
    /// simulated error matches this closed form to 1e-7 m over 3 s (DOPRI5 at
    /// rtol 1e-10: the error is a difference of positions of order 1 m, and
    /// the closed loop's integration error stays near 1e-9), and falls below
    /// 1e-8 m after 3 s.
    #[test]
    fn pd_tracks_a_circle_with_the_closed_form_error() {
        let arm = arm3();
        let (omega, radius, centre, rate) = (10.0, 0.15, Vector2::new(0.6, 0.5), 2.0);
        let reference = move |t: f64| {
            let (s, c) = (rate * t).sin_cos();
            (
                centre + radius * Vector2::new(c, s),
                radius * rate * Vector2::new(-s, c),
                -radius * rate * rate * Vector2::new(c, s),
            )
        };
        let task = |t: f64, q: &Vector3<f64>, v: &Vector3<f64>| {
            let (x, xd, xdd) = reference(t);
            let j = arm.tip_jacobian(q);
            Ok(TaskState {
                jacobian: j,
                bias: arm.tip_bias(q, v),
                error: x - arm.tip(q),
                velocity_error: xd - j * v,
                acceleration: xdd,
            })
        };
        let pd = TaskSpacePd::new(
            &arm,
            task,
            Vector2::repeat(omega * omega),
            Vector2::repeat(2.0 * omega),
        )
        .unwrap()
        .null_damping(2.0)
        .unwrap();
        let q0 = Vector3::new(0.5, 0.9, 0.6);
        let e0 = reference(0.0).0 - arm.tip(&q0);
        assert!(e0.norm() > 0.01, "{e0}");
        let ed0 = reference(0.0).1;
        let (samples, _) = Solver::builder()
            .dopri5(1e-10, 1e-12)
            .t_span(0.0, 3.0)
            .output_dt(0.05)
            .build()
            .unwrap()
            .solve_collect(&arm, &pd, q0, Vector3::zeros())
            .unwrap();
        assert!(pd.failure().is_none());
        for s in &samples {
            let e = reference(s.t).0 - arm.tip(&s.q);
            let expected = (e0 + (ed0 + e0 * omega) * s.t) * (-omega * s.t).exp();
            assert!(
                (e - expected).norm() < 1e-7,
                "t = {}: {e} vs {expected}",
                s.t
            );
        }
        let last = samples.last().unwrap();
        assert!((last.t - 3.0).abs() < 1e-12);
        assert!((reference(last.t).0 - arm.tip(&last.q)).norm() < 1e-8);
    }

    /// Started at the stretched configuration the controller reports the
    /// singularity with its time and configuration, and the run stops with
    /// a non-finite input there rather than with NaN states.
    #[test]
    fn a_run_through_a_singularity_stops_with_the_reason() {
        let arm = arm2();
        let target = Vector2::new(0.5, 0.5);
        let task = |_t: f64, q: &Vector2<f64>, v: &Vector2<f64>| {
            let j = arm.tip_jacobian(q);
            Ok(TaskState {
                jacobian: j,
                bias: arm.tip_bias(q, v),
                error: target - arm.tip(q),
                velocity_error: -(j * v),
                acceleration: Vector2::zeros(),
            })
        };
        let pd =
            TaskSpacePd::new(&arm, task, Vector2::repeat(100.0), Vector2::repeat(20.0)).unwrap();
        let q0 = Vector2::new(0.4, 0.0);
        let err = Solver::builder()
            .dopri5(1e-9, 1e-12)
            .t_span(0.0, 1.0)
            .output_dt(0.1)
            .build()
            .unwrap()
            .solve_collect(&arm, &pd, q0, Vector2::zeros())
            .unwrap_err();
        let failure = pd.failure().expect("the singularity is recorded");
        assert!(
            matches!(failure.error, TaskSpaceError::Singular { row: 1, .. }),
            "{failure}"
        );
        assert_eq!((failure.t, failure.q.as_slice()), (0.0, &[0.4, 0.0][..]));
        assert!(
            err.to_string().contains("input is not finite at t = 0"),
            "{err}"
        );
        assert!(matches!(
            pd.torque(0.0, &q0, &Vector2::zeros()),
            Err(TaskSpaceError::Singular { row: 1, .. })
        ));
    }

    /// A frame output as a task: its rows are the hand-written pose's
    /// errors, Jacobian and bias; on the planar arm (3 joints for 6 rows)
    /// the task is singular, an error naming the first row out of the plane
    /// (z), and names that are not frames are refused.
    #[test]
    fn a_frame_output_is_a_task() {
        let arm = arm3();
        let reference = |t: f64| FrameReference {
            pose: Pose {
                rotation: *nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), 0.5 + t)
                    .matrix(),
                position: Vector3::new(0.4, 0.6, 0.0),
            },
            velocity: SVector::<f64, 6>::from([0.1, 0.0, 0.0, 0.0, 0.0, 1.0]),
            acceleration: SVector::<f64, 6>::from([0.0, 0.2, 0.0, 0.0, 0.0, 0.0]),
        };
        let task = FrameTask::new(&arm, "tool", reference).unwrap();
        let (q, v) = (Vector3::new(0.3, 0.8, -0.2), Vector3::new(0.5, -0.4, 1.0));
        let s = task.state(0.25, &q, &v).unwrap();
        let tip = arm.tip(&q);
        let expected_error =
            SVector::<f64, 6>::from([0.4 - tip.x, 0.6 - tip.y, 0.0, 0.0, 0.0, 0.75 - q.sum()]);
        assert!((s.error - expected_error).amax() < 1e-15, "{}", s.error);
        let jt = arm.tip_jacobian(&q);
        assert_eq!(s.jacobian.fixed_rows::<2>(0), jt);
        assert_eq!(s.jacobian.row(5), Vector3::repeat(1.0).transpose());
        let tb = arm.tip_bias(&q, &v);
        assert_eq!(
            s.bias,
            SVector::<f64, 6>::from([tb.x, tb.y, 0.0, 0.0, 0.0, 0.0])
        );
        let jv = jt * v;
        assert_eq!(
            s.velocity_error,
            SVector::<f64, 6>::from([0.1 - jv.x, -jv.y, 0.0, 0.0, 0.0, 1.0 - v.sum()])
        );
        assert_eq!(s.acceleration, reference(0.25).acceleration);
        let pd = TaskSpacePd::new(&arm, task, SVector::repeat(1.0), SVector::repeat(1.0)).unwrap();
        assert!(matches!(
            pd.torque(0.25, &q, &v),
            Err(TaskSpaceError::Singular { row: 2, .. })
        ));
        assert!(matches!(
            FrameTask::new(&arm, "elbow", reference),
            Err(OutputError::NotAFrame { name: "elbow", .. })
        ));
        assert!(matches!(
            FrameTask::new(&arm, "tip", reference),
            Err(OutputError::UnknownName { .. })
        ));
    }

    #[test]
    fn bad_gains_and_non_torque_inputs_are_refused() {
        let arm = arm2();
        let task = |_t: f64, q: &Vector2<f64>, _v: &Vector2<f64>| {
            Ok(TaskState {
                jacobian: arm.tip_jacobian(q),
                bias: Vector2::zeros(),
                error: Vector2::zeros(),
                velocity_error: Vector2::zeros(),
                acceleration: Vector2::zeros(),
            })
        };
        let err = TaskSpacePd::new(&arm, task, Vector2::new(1.0, f64::NAN), Vector2::zeros())
            .unwrap_err();
        assert!(matches!(
            err,
            TaskSpaceError::InvalidGain {
                name: "kp",
                index: 1,
                ..
            }
        ));
        let err =
            TaskSpacePd::new(&arm, task, Vector2::zeros(), Vector2::new(-1.0, 0.0)).unwrap_err();
        assert!(matches!(
            err,
            TaskSpaceError::InvalidGain { name: "kd", .. }
        ));
        // An arm whose second input drives both joints.
        struct Coupled(Arm<2>);
        impl System<2, 2> for Coupled {
            const COORDINATES: [&'static str; 2] = ["a", "b"];
            const INPUTS: [&'static str; 2] = ["u", "w"];
            fn mass_matrix(&self, t: f64, q: &Vector2<f64>) -> Matrix2<f64> {
                self.0.mass_matrix(t, q)
            }
            fn forcing(
                &self,
                t: f64,
                q: &Vector2<f64>,
                v: &Vector2<f64>,
                u: &Vector2<f64>,
            ) -> Vector2<f64> {
                self.0.forcing(t, q, v, &Vector2::new(u[0] + u[1], u[1]))
            }
            fn kinetic_energy(&self, t: f64, q: &Vector2<f64>, v: &Vector2<f64>) -> f64 {
                self.0.kinetic_energy(t, q, v)
            }
            fn potential_energy(&self, t: f64, q: &Vector2<f64>) -> f64 {
                self.0.potential_energy(t, q)
            }
            fn generalized_forces(
                &self,
                _: f64,
                _: &Vector2<f64>,
                _: &Vector2<f64>,
                u: &Vector2<f64>,
            ) -> Vector2<f64> {
                Vector2::new(u[0] + u[1], u[1])
            }
            fn momenta(&self, t: f64, q: &Vector2<f64>, v: &Vector2<f64>) -> Vector2<f64> {
                self.0.momenta(t, q, v)
            }
        }
        let coupled = Coupled(arm2());
        let err = TaskSpacePd::new(&coupled, task, Vector2::zeros(), Vector2::zeros()).unwrap_err();
        assert_eq!(
            err,
            TaskSpaceError::InputsNotForces {
                row: 0,
                column: 1,
                value: 1.0
            }
        );
    }
}
