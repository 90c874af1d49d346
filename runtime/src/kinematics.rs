//! Kinematics outputs: named positions, frames and other functions of the
//! state that a declaration derives alongside its equations of motion.
//!
//! `#[lagrangian(outputs(tip, tool = frame(R, p), ...))]` generates, per
//! output, typed inherent methods (`tip(t, q)`, `tip_velocity`,
//! `tip_jacobian`, `tip_bias_acceleration`) and implements [`Outputs`], the
//! table [`Outputs::OUTPUTS`] and one method [`Outputs::write_output`]
//! through which generic code (recorders, CSV writers, events, controllers,
//! inverse kinematics) evaluates any output by index or by name.
//!
//! # Shapes and layouts
//!
//! An output is a [`Shape`]: a scalar, a vector of n entries, an r × c
//! matrix, or a frame (a rotation and a position). Its value is handed out
//! flat, [`Shape::len`] numbers: a matrix column by column (nalgebra's
//! order), a frame as its rotation column by column then its position
//! (9 + 3). [`Shape::labels`] names each number for a CSV header.
//!
//! For an output y(t, q) of t and q (not of q̇):
//!
//! ```text
//! velocity           ẏ = J q̇ + ∂y/∂t                       (len numbers)
//! Jacobian           J = ∂y/∂q                              (len × N)
//! bias acceleration  b = J̇ q̇ + 2 ∂J/∂t q̇ + ∂²y/∂t²        (len numbers)
//!                    so that ÿ = J q̈ + b
//! ```
//!
//! An output that depends on q̇ (a measured velocity, a power) has a value
//! only; asking for its velocity, Jacobian or bias is
//! [`OutputError::DependsOnVelocity`].
//!
//! # Frames: the conventions, side by side with Pinocchio's
//!
//! A frame output is a pose: a rotation R (the frame's axes in world
//! axes, as columns) and the position p of its origin in the world,
//! Pinocchio's `oMf` (`SE3` with `rotation()` = R, `translation()` = p).
//! Spatial quantities are six numbers, linear part first then angular,
//! Pinocchio's `Motion` order (`linear()`, `angular()`), and 6 × N
//! Jacobians stack the same two parts. With ω the frame's angular
//! velocity in world axes (Ṙ = ω× R, ω× the cross-product matrix) and ṗ the velocity of its origin:
//!
//! | [`ReferenceFrame`] | Pinocchio | linear | angular |
//! | --- | --- | --- | --- |
//! | [`ReferenceFrame::LocalWorldAligned`] | `LOCAL_WORLD_ALIGNED` | ṗ | ω |
//! | [`ReferenceFrame::Local`] | `LOCAL` | Rᵀ ṗ | Rᵀ ω |
//! | [`ReferenceFrame::World`] | `WORLD` | ṗ − ω × p (the velocity of the body point at the world origin) | ω |
//!
//! The Jacobians are the same maps applied column by column to the
//! world-aligned geometric Jacobian (J_p over J_ω) (ṗ = J_p q̇, ω = J_ω q̇ for a
//! frame without explicit time dependence): Pinocchio's
//! `computeFrameJacobian(model, data, q, frame, rf)`.
//!
//! The bias acceleration of a frame is its *classical* acceleration at
//! q̈ = 0, Pinocchio's `getFrameClassicalAcceleration(model, data, frame,
//! rf)` after `forwardKinematics(model, data, q, v, 0)`: the spatial
//! acceleration plus ω × v on the linear part. With p̈ and ω̇ the
//! acceleration of the origin and the angular acceleration (world axes)
//! at q̈ = 0:
//!
//! | [`ReferenceFrame`] | linear | angular |
//! | --- | --- | --- |
//! | [`ReferenceFrame::LocalWorldAligned`] | p̈ | ω̇ |
//! | [`ReferenceFrame::Local`] | Rᵀ p̈ | Rᵀ ω̇ |
//! | [`ReferenceFrame::World`] | p̈ − ω̇ × p − ω × (ω × p) | ω̇ |
//!
//! Generated code computes the world-aligned quantities; [`express_motion`],
//! [`express_jacobian`] and [`express_classical_acceleration`] give the
//! other two conventions, for the generated methods and for any caller.
//! Through [`Outputs::write_output`] (and so [`Outputs::output_velocity`],
//! [`Outputs::output_jacobian`], [`Outputs::output_bias_acceleration`]) a
//! frame's quantities are the world-aligned ones; [`Outputs::frame_velocity`]
//! and its siblings take the convention.

use nalgebra::{DMatrix, DVector, Matrix3, SMatrix, SVector, Vector3};

/// What an output is: the shape of its value.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Shape {
    /// One number.
    Scalar,
    /// A column vector of this many entries.
    Vector(usize),
    /// A matrix of (rows, columns), handed out column by column.
    Matrix(usize, usize),
    /// A pose: a rotation and a position, handed out as the rotation's
    /// columns then the position (12 numbers).
    Frame,
}

impl Shape {
    /// How many numbers the value holds: 1, n, r · c, or 12 for a frame.
    #[must_use]
    pub const fn len(self) -> usize {
        match self {
            Shape::Scalar => 1,
            Shape::Vector(n) => n,
            Shape::Matrix(r, c) => r * c,
            Shape::Frame => 12,
        }
    }

    /// Whether the value holds no number (a vector or matrix of size 0).
    #[must_use]
    pub const fn is_empty(self) -> bool {
        self.len() == 0
    }

    /// How many numbers the velocity and the bias acceleration hold, and
    /// the rows of the Jacobian: [`Shape::len`], or 6 for a frame (linear
    /// then angular).
    #[must_use]
    pub const fn rate_len(self) -> usize {
        match self {
            Shape::Frame => 6,
            other => other.len(),
        }
    }

    /// Names for the numbers of the value, in their order, for a CSV
    /// header: `name` for a scalar, `name[i]` for a vector, `name[i,j]` for
    /// a matrix, and `name.R[i,j]` then `name.p[i]` for a frame (in the
    /// order of the flat value: column by column).
    #[must_use]
    pub fn labels(self, name: &str) -> Vec<String> {
        match self {
            Shape::Scalar => vec![name.to_string()],
            Shape::Vector(n) => (0..n).map(|i| format!("{name}[{i}]")).collect(),
            Shape::Matrix(r, c) => (0..c)
                .flat_map(|j| (0..r).map(move |i| format!("{name}[{i},{j}]")))
                .collect(),
            Shape::Frame => (0..3)
                .flat_map(|j| (0..3).map(move |i| format!("{name}.R[{i},{j}]")))
                .chain((0..3).map(|i| format!("{name}.p[{i}]")))
                .collect(),
        }
    }
}

/// One row of [`Outputs::OUTPUTS`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct OutputSpec {
    /// The output's name in the declaration (and of its generated method).
    pub name: &'static str,
    /// Its shape.
    pub shape: Shape,
    /// Whether it depends on q̇: then it has a value only.
    pub depends_on_velocity: bool,
}

/// What to evaluate of an output, for [`Outputs::write_output`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Quantity {
    /// The value ([`Shape::len`] numbers).
    Value,
    /// ẏ = J q̇ + ∂y/∂t ([`Shape::rate_len`] numbers; a frame's
    /// world-aligned spatial velocity).
    Velocity,
    /// J = ∂y/∂q, [`Shape::rate_len`] × N column by column (a frame's
    /// world-aligned geometric Jacobian).
    Jacobian,
    /// The acceleration at q̈ = 0 ([`Shape::rate_len`] numbers; a frame's
    /// world-aligned classical acceleration).
    BiasAcceleration,
}

impl Quantity {
    /// How many numbers this quantity of an output of `shape` holds, for a
    /// system of `n` coordinates.
    #[must_use]
    pub const fn len(self, shape: Shape, n: usize) -> usize {
        match self {
            Quantity::Value => shape.len(),
            Quantity::Velocity | Quantity::BiasAcceleration => shape.rate_len(),
            Quantity::Jacobian => shape.rate_len() * n,
        }
    }

    /// The quantity's name in messages.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Quantity::Value => "value",
            Quantity::Velocity => "velocity",
            Quantity::Jacobian => "Jacobian",
            Quantity::BiasAcceleration => "bias acceleration",
        }
    }
}

/// The axes and the point spatial quantities of a frame are expressed in;
/// see the [module](self) for the formulas, side by side with Pinocchio's.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ReferenceFrame {
    /// World axes, at the world origin (Pinocchio's `WORLD`).
    World,
    /// The frame's own axes, at its origin (Pinocchio's `LOCAL`).
    Local,
    /// World axes, at the frame's origin (Pinocchio's
    /// `LOCAL_WORLD_ALIGNED`).
    LocalWorldAligned,
}

/// A frame's placement in the world: Pinocchio's `SE3` `oMf`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// The frame's axes in world axes, as columns.
    pub rotation: Matrix3<f64>,
    /// Its origin in the world.
    pub position: Vector3<f64>,
}

impl Pose {
    /// The pose from its flat value (the rotation column by column, then
    /// the position), as [`Outputs::write_output`] hands it out.
    ///
    /// # Panics
    ///
    /// If `flat` does not hold 12 numbers.
    #[must_use]
    pub fn from_flat(flat: &[f64]) -> Pose {
        assert_eq!(flat.len(), 12, "a pose is 12 numbers");
        Pose {
            rotation: Matrix3::from_column_slice(&flat[..9]),
            position: Vector3::from_column_slice(&flat[9..]),
        }
    }

    /// The flat value: the rotation column by column, then the position.
    #[must_use]
    pub fn to_flat(&self) -> [f64; 12] {
        let mut out = [0.0; 12];
        out[..9].copy_from_slice(self.rotation.as_slice());
        out[9..].copy_from_slice(self.position.as_slice());
        out
    }

    /// A point given in the frame's axes, relative to its origin, in world
    /// coordinates: R x + p.
    #[must_use]
    pub fn transform_point(&self, local: &Vector3<f64>) -> Vector3<f64> {
        self.rotation * local + self.position
    }
}

fn split(m: &SVector<f64, 6>) -> (Vector3<f64>, Vector3<f64>) {
    (
        Vector3::new(m[0], m[1], m[2]),
        Vector3::new(m[3], m[4], m[5]),
    )
}

fn join(linear: Vector3<f64>, angular: Vector3<f64>) -> SVector<f64, 6> {
    SVector::<f64, 6>::from_iterator(linear.iter().chain(angular.iter()).copied())
}

/// A spatial velocity (linear then angular) given world-aligned, at the
/// frame's origin (ṗ, ω), expressed in `reference`: see the [module](self).
/// Also maps one column of a Jacobian.
#[must_use]
pub fn express_motion(
    pose: &Pose,
    world_aligned: &SVector<f64, 6>,
    reference: ReferenceFrame,
) -> SVector<f64, 6> {
    let (v, w) = split(world_aligned);
    match reference {
        ReferenceFrame::LocalWorldAligned => *world_aligned,
        ReferenceFrame::Local => {
            let rt = pose.rotation.transpose();
            join(rt * v, rt * w)
        }
        ReferenceFrame::World => join(v - w.cross(&pose.position), w),
    }
}

/// A 6 × N geometric Jacobian given world-aligned (J_p over J_ω), expressed
/// in `reference`: [`express_motion`] on each column.
#[must_use]
pub fn express_jacobian<const N: usize>(
    pose: &Pose,
    world_aligned: &SMatrix<f64, 6, N>,
    reference: ReferenceFrame,
) -> SMatrix<f64, 6, N> {
    let mut out = *world_aligned;
    if reference != ReferenceFrame::LocalWorldAligned {
        for k in 0..N {
            let column: SVector<f64, 6> = world_aligned.column(k).into_owned();
            out.set_column(k, &express_motion(pose, &column, reference));
        }
    }
    out
}

/// The classical acceleration given world-aligned (p̈, ω̇), with the
/// world-aligned velocity (ṗ, ω), expressed in `reference` as Pinocchio's
/// `getFrameClassicalAcceleration` does: see the [module](self).
#[must_use]
pub fn express_classical_acceleration(
    pose: &Pose,
    velocity_world_aligned: &SVector<f64, 6>,
    acceleration_world_aligned: &SVector<f64, 6>,
    reference: ReferenceFrame,
) -> SVector<f64, 6> {
    let (a, dw) = split(acceleration_world_aligned);
    match reference {
        ReferenceFrame::LocalWorldAligned => *acceleration_world_aligned,
        ReferenceFrame::Local => {
            let rt = pose.rotation.transpose();
            join(rt * a, rt * dw)
        }
        ReferenceFrame::World => {
            let (_, w) = split(velocity_world_aligned);
            let p = pose.position;
            join(a - dw.cross(&p) - w.cross(&w.cross(&p)), dw)
        }
    }
}

/// Why an output could not be evaluated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OutputError {
    /// No output has this index.
    #[error("no output {index}: the system has {count} outputs")]
    UnknownIndex {
        /// The index asked for.
        index: usize,
        /// How many outputs there are.
        count: usize,
    },
    /// No output has this name.
    #[error("no output named `{name}`; the outputs are: {known}")]
    UnknownName {
        /// The name asked for.
        name: String,
        /// The outputs' names, comma-separated.
        known: String,
    },
    /// The output depends on q̇, so it has a value only.
    #[error("output `{name}` depends on q̇: it has a value but no {quantity}")]
    DependsOnVelocity {
        /// The output.
        name: &'static str,
        /// What was asked of it.
        quantity: &'static str,
    },
    /// A frame quantity was asked of an output that is not a frame.
    #[error("output `{name}` is a {shape:?}, not a frame")]
    NotAFrame {
        /// The output.
        name: &'static str,
        /// Its shape.
        shape: Shape,
    },
    /// The buffer given does not hold the quantity.
    #[error("output `{name}`'s {quantity} is {expected} numbers, the buffer holds {got}")]
    Length {
        /// The output.
        name: &'static str,
        /// What was asked of it.
        quantity: &'static str,
        /// How many numbers it is.
        expected: usize,
        /// How many the buffer holds.
        got: usize,
    },
    /// The quantity came out with a NaN or an infinity (a state that is
    /// not finite, or a singular expression such as a division by zero).
    #[error("output `{name}`'s {quantity} is not finite at t = {t} (entry {entry})")]
    NonFinite {
        /// The output.
        name: &'static str,
        /// What was asked of it.
        quantity: &'static str,
        /// The time of the state.
        t: f64,
        /// The first entry that is not finite, in the flat layout.
        entry: usize,
    },
}

/// A system with named outputs; see the [module](self).
///
/// Generated code implements [`Outputs::OUTPUTS`] and
/// [`Outputs::write_output`]; the other methods check the request and the
/// result, so they never hand out NaN.
pub trait Outputs<const N: usize> {
    /// The outputs in declaration order: their index is their position
    /// here.
    const OUTPUTS: &'static [OutputSpec];

    /// Writes `quantity` of output `index` at (t, q, q̇) into `out`, in the
    /// flat layout of the [module](self). The caller guarantees that
    /// `index` is in range, that `out` holds exactly
    /// [`Quantity::len`]`(shape, N)` numbers, and that a quantity other
    /// than [`Quantity::Value`] is asked only of an output that does not
    /// depend on q̇ (`v` is then not read). Implementations may panic
    /// otherwise; the checked methods below never break these.
    fn write_output(
        &self,
        index: usize,
        quantity: Quantity,
        t: f64,
        q: &SVector<f64, N>,
        v: &SVector<f64, N>,
        out: &mut [f64],
    );

    /// The index of the output named `name`.
    fn output_index(name: &str) -> Result<usize, OutputError> {
        Self::OUTPUTS
            .iter()
            .position(|spec| spec.name == name)
            .ok_or_else(|| OutputError::UnknownName {
                name: name.to_string(),
                known: Self::OUTPUTS
                    .iter()
                    .map(|spec| spec.name)
                    .collect::<Vec<_>>()
                    .join(", "),
            })
    }

    /// The table row of output `index`.
    fn output_spec(index: usize) -> Result<&'static OutputSpec, OutputError> {
        Self::OUTPUTS.get(index).ok_or(OutputError::UnknownIndex {
            index,
            count: Self::OUTPUTS.len(),
        })
    }

    /// [`Outputs::write_output`], checked: the index, the buffer's length,
    /// whether the quantity exists for the output, and that every number
    /// written is finite.
    fn output_into(
        &self,
        index: usize,
        quantity: Quantity,
        t: f64,
        q: &SVector<f64, N>,
        v: &SVector<f64, N>,
        out: &mut [f64],
    ) -> Result<(), OutputError> {
        let spec = Self::output_spec(index)?;
        if spec.depends_on_velocity && quantity != Quantity::Value {
            return Err(OutputError::DependsOnVelocity {
                name: spec.name,
                quantity: quantity.name(),
            });
        }
        let expected = quantity.len(spec.shape, N);
        if out.len() != expected {
            return Err(OutputError::Length {
                name: spec.name,
                quantity: quantity.name(),
                expected,
                got: out.len(),
            });
        }
        self.write_output(index, quantity, t, q, v, out);
        match out.iter().position(|x| !x.is_finite()) {
            Some(entry) => Err(OutputError::NonFinite {
                name: spec.name,
                quantity: quantity.name(),
                t,
                entry,
            }),
            None => Ok(()),
        }
    }

    /// The value of output `index`, flat (see [`Shape`]). `v` is read only
    /// by an output that depends on q̇.
    fn output_value(
        &self,
        index: usize,
        t: f64,
        q: &SVector<f64, N>,
        v: &SVector<f64, N>,
    ) -> Result<DVector<f64>, OutputError> {
        let mut out = DVector::zeros(Quantity::Value.len(Self::output_spec(index)?.shape, N));
        self.output_into(index, Quantity::Value, t, q, v, out.as_mut_slice())?;
        Ok(out)
    }

    /// The velocity ẏ = J q̇ + ∂y/∂t of output `index` (a frame's
    /// world-aligned spatial velocity).
    fn output_velocity(
        &self,
        index: usize,
        t: f64,
        q: &SVector<f64, N>,
        v: &SVector<f64, N>,
    ) -> Result<DVector<f64>, OutputError> {
        let mut out = DVector::zeros(Quantity::Velocity.len(Self::output_spec(index)?.shape, N));
        self.output_into(index, Quantity::Velocity, t, q, v, out.as_mut_slice())?;
        Ok(out)
    }

    /// The Jacobian ∂y/∂q of output `index`, rows × N (a frame's
    /// world-aligned 6 × N geometric Jacobian).
    fn output_jacobian(
        &self,
        index: usize,
        t: f64,
        q: &SVector<f64, N>,
    ) -> Result<DMatrix<f64>, OutputError> {
        let rows = Self::output_spec(index)?.shape.rate_len();
        let mut out = DMatrix::zeros(rows, N);
        let zero = SVector::zeros();
        self.output_into(index, Quantity::Jacobian, t, q, &zero, out.as_mut_slice())?;
        Ok(out)
    }

    /// The bias acceleration of output `index`, its acceleration at q̈ = 0
    /// (a frame's world-aligned classical acceleration).
    fn output_bias_acceleration(
        &self,
        index: usize,
        t: f64,
        q: &SVector<f64, N>,
        v: &SVector<f64, N>,
    ) -> Result<DVector<f64>, OutputError> {
        let shape = Self::output_spec(index)?.shape;
        let mut out = DVector::zeros(Quantity::BiasAcceleration.len(shape, N));
        self.output_into(
            index,
            Quantity::BiasAcceleration,
            t,
            q,
            v,
            out.as_mut_slice(),
        )?;
        Ok(out)
    }

    /// The pose of frame output `index`.
    fn frame_pose(&self, index: usize, t: f64, q: &SVector<f64, N>) -> Result<Pose, OutputError> {
        frame_spec::<N, Self>(index)?;
        let mut flat = [0.0; 12];
        let zero = SVector::zeros();
        self.output_into(index, Quantity::Value, t, q, &zero, &mut flat)?;
        Ok(Pose::from_flat(&flat))
    }

    /// The spatial velocity (linear, angular) of frame output `index` in
    /// `reference`.
    fn frame_velocity(
        &self,
        index: usize,
        t: f64,
        q: &SVector<f64, N>,
        v: &SVector<f64, N>,
        reference: ReferenceFrame,
    ) -> Result<SVector<f64, 6>, OutputError> {
        let pose = self.frame_pose(index, t, q)?;
        let mut out = SVector::<f64, 6>::zeros();
        self.output_into(index, Quantity::Velocity, t, q, v, out.as_mut_slice())?;
        Ok(express_motion(&pose, &out, reference))
    }

    /// The 6 × N geometric Jacobian of frame output `index` in `reference`
    /// (Pinocchio's `computeFrameJacobian`).
    fn frame_jacobian(
        &self,
        index: usize,
        t: f64,
        q: &SVector<f64, N>,
        reference: ReferenceFrame,
    ) -> Result<SMatrix<f64, 6, N>, OutputError> {
        let pose = self.frame_pose(index, t, q)?;
        let mut out = SMatrix::<f64, 6, N>::zeros();
        let zero = SVector::zeros();
        self.output_into(index, Quantity::Jacobian, t, q, &zero, out.as_mut_slice())?;
        Ok(express_jacobian(&pose, &out, reference))
    }

    /// The classical acceleration at q̈ = 0 of frame output `index` in
    /// `reference` (Pinocchio's `getFrameClassicalAcceleration` after
    /// `forwardKinematics(q, v, 0)`).
    fn frame_bias_acceleration(
        &self,
        index: usize,
        t: f64,
        q: &SVector<f64, N>,
        v: &SVector<f64, N>,
        reference: ReferenceFrame,
    ) -> Result<SVector<f64, 6>, OutputError> {
        let pose = self.frame_pose(index, t, q)?;
        let mut velocity = SVector::<f64, 6>::zeros();
        self.output_into(index, Quantity::Velocity, t, q, v, velocity.as_mut_slice())?;
        let mut bias = SVector::<f64, 6>::zeros();
        self.output_into(
            index,
            Quantity::BiasAcceleration,
            t,
            q,
            v,
            bias.as_mut_slice(),
        )?;
        Ok(express_classical_acceleration(
            &pose, &velocity, &bias, reference,
        ))
    }
}

fn frame_spec<const N: usize, S: Outputs<N> + ?Sized>(
    index: usize,
) -> Result<&'static OutputSpec, OutputError> {
    let spec = S::output_spec(index)?;
    if spec.shape == Shape::Frame {
        Ok(spec)
    } else {
        Err(OutputError::NotAFrame {
            name: spec.name,
            shape: spec.shape,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A body turning about a tilted axis while its origin moves on a
    /// helix, with one coordinate θ: R = Rz(θ) Rx(θ/2), p = (cos θ, sin θ,
    /// θ) + t (0.1, 0, 0) (explicit time). The world-aligned quantities are
    /// written by hand; the tests check the conventions against finite
    /// differences of the pose along a trajectory.
    struct Helix;

    fn rz(a: f64) -> Matrix3<f64> {
        let (s, c) = a.sin_cos();
        Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
    }
    fn rx(a: f64) -> Matrix3<f64> {
        let (s, c) = a.sin_cos();
        Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
    }
    fn pose_at(t: f64, th: f64) -> Pose {
        Pose {
            rotation: rz(th) * rx(th / 2.0),
            position: Vector3::new(th.cos() + 0.1 * t, th.sin(), th),
        }
    }
    // ω in world axes for θ̇ = 1: ez + Rz(θ) ex / 2.
    fn omega_unit(th: f64) -> Vector3<f64> {
        Vector3::z() + rz(th) * Vector3::x() / 2.0
    }

    impl Outputs<1> for Helix {
        const OUTPUTS: &'static [OutputSpec] = &[
            OutputSpec {
                name: "body",
                shape: Shape::Frame,
                depends_on_velocity: false,
            },
            OutputSpec {
                name: "height",
                shape: Shape::Scalar,
                depends_on_velocity: false,
            },
            OutputSpec {
                name: "speed",
                shape: Shape::Scalar,
                depends_on_velocity: true,
            },
            OutputSpec {
                name: "inverse",
                shape: Shape::Scalar,
                depends_on_velocity: false,
            },
        ];
        fn write_output(
            &self,
            index: usize,
            quantity: Quantity,
            t: f64,
            q: &SVector<f64, 1>,
            v: &SVector<f64, 1>,
            out: &mut [f64],
        ) {
            let (th, w) = (q[0], v[0]);
            match (index, quantity) {
                (0, Quantity::Value) => out.copy_from_slice(&pose_at(t, th).to_flat()),
                (0, Quantity::Jacobian) => {
                    let lin = Vector3::new(-th.sin(), th.cos(), 1.0);
                    out.copy_from_slice(join(lin, omega_unit(th)).as_slice());
                }
                (0, Quantity::Velocity) => {
                    let lin = Vector3::new(-th.sin() * w + 0.1, th.cos() * w, w);
                    out.copy_from_slice(join(lin, omega_unit(th) * w).as_slice());
                }
                (0, Quantity::BiasAcceleration) => {
                    let lin = Vector3::new(-th.cos(), -th.sin(), 0.0) * w * w;
                    // d/dt of Rz(θ) ex / 2 · θ̇ at θ̈ = 0: ez × (Rz ex / 2) θ̇².
                    let dw = Vector3::z().cross(&(rz(th) * Vector3::x() / 2.0)) * w * w;
                    out.copy_from_slice(join(lin, dw).as_slice());
                }
                (1, Quantity::Value) => out[0] = th,
                (1, Quantity::Velocity) => out[0] = w,
                (1, Quantity::Jacobian) => out[0] = 1.0,
                (1, Quantity::BiasAcceleration) => out[0] = 0.0,
                (2, _) => out[0] = w.abs(),
                (3, _) => out[0] = 1.0 / th,
                _ => unreachable!("checked by the caller"),
            }
        }
    }

    fn angular_from(r0: &Matrix3<f64>, r1: &Matrix3<f64>, dt: f64) -> Vector3<f64> {
        // [ω]× ≈ (R(t+h) − R(t−h)) Rᵀ / 2h
        let w = (r1 - r0) * ((r0 + r1) / 2.0).transpose() / dt;
        Vector3::new(
            w[(2, 1)] - w[(1, 2)],
            w[(0, 2)] - w[(2, 0)],
            w[(1, 0)] - w[(0, 1)],
        ) / 2.0
    }

    /// Along θ(t) = θ₀ + θ̇ t: the world-aligned velocity from finite
    /// differences of the pose, the WORLD velocity as the velocity of the
    /// body point at the world origin (finite differences of R(t)ᵀ(0 − p)
    /// mapped back), and the WORLD classical acceleration as d/dt of the
    /// WORLD velocity plus ω × v (Pinocchio's definition). Central
    /// differences with h = 1e-5 on O(1) smooth functions err by ~h² ≈
    /// 1e-10 (truncation) plus ~1e-16/h ≈ 1e-11 (rounding): tolerance 1e-8.
    #[test]
    fn conventions_match_finite_differences_of_the_pose() {
        let (t0, th0, w) = (0.3, 0.7, 1.3);
        let h = 1e-5;
        let state = |t: f64| SVector::<f64, 1>::new(th0 + w * (t - t0));
        let v = SVector::<f64, 1>::new(w);
        let pose = |t: f64| Helix.frame_pose(0, t, &state(t)).unwrap();
        let (pm, pp) = (pose(t0 - h), pose(t0 + h));
        let lwa = Helix
            .frame_velocity(0, t0, &state(t0), &v, ReferenceFrame::LocalWorldAligned)
            .unwrap();
        let fd_lin = (pp.position - pm.position) / (2.0 * h);
        let fd_ang = angular_from(&pm.rotation, &pp.rotation, 2.0 * h);
        let (lin, ang) = split(&lwa);
        assert!((lin - fd_lin).norm() < 1e-8, "{lin} {fd_lin}");
        assert!((ang - fd_ang).norm() < 1e-8, "{ang} {fd_ang}");

        // LOCAL: Rᵀ ṗ, Rᵀ ω.
        let p0 = pose(t0);
        let local = Helix
            .frame_velocity(0, t0, &state(t0), &v, ReferenceFrame::Local)
            .unwrap();
        let rt = p0.rotation.transpose();
        assert!((split(&local).0 - rt * fd_lin).norm() < 1e-8);
        assert!((split(&local).1 - rt * fd_ang).norm() < 1e-8);

        // WORLD: the velocity of the body point passing the world origin.
        let x_body = p0.rotation.transpose() * (-p0.position);
        let moving = |t: f64| pose(t).transform_point(&x_body);
        let fd_origin = (moving(t0 + h) - moving(t0 - h)) / (2.0 * h);
        let world_velocity = |t: f64| {
            Helix
                .frame_velocity(0, t, &state(t), &v, ReferenceFrame::World)
                .unwrap()
        };
        let world = world_velocity(t0);
        assert!((split(&world).0 - fd_origin).norm() < 1e-8);
        assert!((split(&world).1 - fd_ang).norm() < 1e-8);

        // Classical accelerations: LWA from finite differences of ṗ and ω,
        // WORLD from d/dt of the WORLD velocity + ω × v, LOCAL as Rᵀ p̈.
        let lwa_at = |t: f64| {
            Helix
                .frame_velocity(0, t, &state(t), &v, ReferenceFrame::LocalWorldAligned)
                .unwrap()
        };
        let fd_acc = (lwa_at(t0 + h) - lwa_at(t0 - h)) / (2.0 * h);
        let bias = |r| {
            Helix
                .frame_bias_acceleration(0, t0, &state(t0), &v, r)
                .unwrap()
        };
        assert!((bias(ReferenceFrame::LocalWorldAligned) - fd_acc).norm() < 1e-8);
        let fd_world = (world_velocity(t0 + h) - world_velocity(t0 - h)) / (2.0 * h);
        let (wl, wa) = split(&world);
        let classical_world = join(split(&fd_world).0 + wa.cross(&wl), split(&fd_world).1);
        assert!((bias(ReferenceFrame::World) - classical_world).norm() < 1e-8);
        let (al, aa) = split(&fd_acc);
        assert!((bias(ReferenceFrame::Local) - join(rt * al, rt * aa)).norm() < 1e-8);

        // The Jacobian maps the same way as the velocity (no explicit time
        // in the rotation; the position's ∂p/∂t is the 0.1 of ẋ).
        for reference in [
            ReferenceFrame::World,
            ReferenceFrame::Local,
            ReferenceFrame::LocalWorldAligned,
        ] {
            let j = Helix.frame_jacobian(0, t0, &state(t0), reference).unwrap();
            let explicit = express_motion(
                &p0,
                &join(Vector3::new(0.1, 0.0, 0.0), Vector3::zeros()),
                reference,
            );
            let v_ref = Helix
                .frame_velocity(0, t0, &state(t0), &v, reference)
                .unwrap();
            assert!((j * v + explicit - v_ref).norm() < 1e-14);
        }
    }

    #[test]
    fn requests_are_checked() {
        let q = SVector::<f64, 1>::new(0.5);
        let v = SVector::<f64, 1>::new(2.0);
        assert_eq!(Helix::output_index("height"), Ok(1));
        let unknown = Helix::output_index("heigth").unwrap_err();
        assert_eq!(
            unknown.to_string(),
            "no output named `heigth`; the outputs are: body, height, speed, inverse"
        );
        assert_eq!(
            Helix.output_value(4, 0.0, &q, &v),
            Err(OutputError::UnknownIndex { index: 4, count: 4 })
        );
        assert_eq!(
            Helix.output_value(2, 0.0, &q, &v).unwrap().as_slice(),
            &[2.0]
        );
        assert_eq!(
            Helix.output_jacobian(2, 0.0, &q),
            Err(OutputError::DependsOnVelocity {
                name: "speed",
                quantity: "Jacobian"
            })
        );
        assert_eq!(
            Helix.frame_pose(1, 0.0, &q),
            Err(OutputError::NotAFrame {
                name: "height",
                shape: Shape::Scalar
            })
        );
        let mut short = [0.0; 11];
        assert_eq!(
            Helix.output_into(0, Quantity::Value, 0.0, &q, &v, &mut short),
            Err(OutputError::Length {
                name: "body",
                quantity: "value",
                expected: 12,
                got: 11
            })
        );
        let zero = SVector::<f64, 1>::zeros();
        let err = Helix.output_value(3, 0.25, &zero, &v).unwrap_err();
        assert_eq!(
            err.to_string(),
            "output `inverse`'s value is not finite at t = 0.25 (entry 0)"
        );
        let flat = Helix.output_value(0, 0.0, &q, &v).unwrap();
        assert_eq!(Pose::from_flat(flat.as_slice()), pose_at(0.0, 0.5));
        assert_eq!(Helix.output_jacobian(0, 0.0, &q).unwrap().shape(), (6, 1));
    }

    #[test]
    fn labels_follow_the_flat_layout() {
        assert_eq!(Shape::Scalar.labels("e"), ["e"]);
        assert_eq!(Shape::Vector(2).labels("tip"), ["tip[0]", "tip[1]"]);
        assert_eq!(
            Shape::Matrix(2, 2).labels("a"),
            ["a[0,0]", "a[1,0]", "a[0,1]", "a[1,1]"]
        );
        let frame = Shape::Frame.labels("tool");
        assert_eq!(frame.len(), 12);
        assert_eq!(frame[1], "tool.R[1,0]");
        assert_eq!(frame[9], "tool.p[0]");
        assert_eq!(Shape::Frame.rate_len(), 6);
        assert_eq!(Quantity::Jacobian.len(Shape::Vector(3), 4), 12);
    }
}
