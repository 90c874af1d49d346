//! An independent brick-rod model, built without the Lagrangian: Newton's and
//! Euler's laws for each rigid body in the x-y plane, with the constraint forces
//! as unknowns (the role the Simscape model plays in the report).
//!
//! # Bodies and unknowns
//!
//! - the brick, mass `mb`, translating only (the rail holds it at y = 0 and keeps
//!   it from turning); acceleration `a_b = (ẍ, a_by)`;
//! - rod j (j = 1, 2), mass `mr`, moment of inertia about its centre of mass
//!   `Jc = mr (3 r² + l²)/12` (solid cylinder, transverse axis); centre-of-mass
//!   acceleration `a_j` and angular acceleration `α_j = θ̈_j`;
//! - the pin force `R_j` exerted by the brick on rod j at its pivot (the brick
//!   feels `−R_j`), and the rail's normal force `N` on the brick, along +y.
//!
//! That is 13 unknowns. The 13 equations are:
//!
//! ```text
//! brick  Newton:  mb a_b = −R_1 − R_2 + (0, N) − (0, mb g)
//! rod j  Newton:  mr a_j = R_j + f_j (cos θj, sin θj) − (0, mr g)
//! rod j  Euler :  Jc α_j = (d_j × R_j)_z,  d_j = pivot − centre = (l/2)(−sin θj, cos θj)
//! pin j        :  a_j = a_b + (l/2)(cos θj, sin θj) α_j − (l/2)(sin θj, −cos θj) θ̇j²
//! rail         :  a_by = 0
//! ```
//!
//! The thrust acts at the centre of mass, so it has no moment about it. The
//! z-offsets ±w/2 of the rods only load the rail with moments out of the plane,
//! which do not affect the planar motion.
//!
//! The system is solved by LU with partial pivoting after a change of units that
//! makes its entries O(1): the angular unknowns are replaced by the tangential
//! accelerations `(l/2) α_j`, the Euler rows divided by `l/2`, and forces
//! measured in units of `mr` (see [`NewtonEuler::linear_system`]).
//!
//! # As a [`System`]
//!
//! [`System::accelerations`] comes from the solve above. The rest of the trait is
//! computed from the bodies' velocities and their Jacobians `∂v/∂q̇` (never from
//! the Lagrangian's closed form):
//!
//! - [`System::mass_matrix`] is `Σ_bodies m Jvᵀ Jv + Jc Jωᵀ Jω`;
//! - [`System::forcing`] is *defined* as `M q̈` with q̈ from the Newton–Euler
//!   solve, so that M q̈ = f holds and the default Cholesky path gives back the
//!   same q̈ (up to round-off). It is NaN when the solve fails;
//! - energies are `Σ ½ m |v_cm|² + ½ Jc ω²` and `Σ m g y_cm`;
//! - momenta are `Σ Jvᵀ (m v_cm) + Jωᵀ (Jc ω)`, generalized forces `Σ Jvᵀ F_j`.

use lagrangian::nalgebra::{Matrix2x3, Matrix3, SMatrix, SVector, Vector2, Vector3};

use super::BrickRodParams;
use lagrangian::{runtime::MassMatrixError, runtime::System};

/// The Newton–Euler brick-rod model (see the [module docs](self)).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct NewtonEuler(pub BrickRodParams);

/// Number of unknowns (and equations) of the Newton–Euler linear system.
pub const UNKNOWNS: usize = 13;

/// Everything the Newton–Euler solve gives at one state, in SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NewtonEulerSolution {
    /// The generalized accelerations q̈ = [ẍ, θ̈1, θ̈2] (m/s², rad/s²).
    pub accelerations: Vector3<f64>,
    /// The brick's acceleration (m/s²); its y component is zero up to round-off.
    pub brick_acceleration: Vector2<f64>,
    /// The acceleration of each rod's centre of mass (m/s²).
    pub rod_accelerations: [Vector2<f64>; 2],
    /// The force the brick exerts on each rod at its pivot (N); the brick feels
    /// the opposite.
    pub pivot_forces: [Vector2<f64>; 2],
    /// The rail's normal force on the brick, along +y (N).
    pub rail_normal_force: f64,
}

// Unknown indices in the scaled linear system.
const AX: usize = 0;
const AY: usize = 1;
/// Rod j's centre-of-mass acceleration (x, y) and tangential acceleration (l/2) α.
const fn rod(j: usize) -> usize {
    2 + 3 * j
}
/// The pin force on rod j (x, y), divided by mr.
const fn pin(j: usize) -> usize {
    8 + 2 * j
}
const NORMAL: usize = 12;

/// Velocities of the bodies: the brick, each rod's centre of mass, each rod's
/// angular velocity.
struct BodyVelocities {
    brick: Vector2<f64>,
    rods: [Vector2<f64>; 2],
    omegas: [f64; 2],
}

/// Jacobians ∂v/∂q̇ of the body velocities (all are linear in q̇).
struct BodyJacobians {
    brick: Matrix2x3<f64>,
    rods: [Matrix2x3<f64>; 2],
    /// ∂ω_j/∂q̇ is the unit row e_{j+1}.
    omegas: [Vector3<f64>; 2],
}

impl NewtonEuler {
    fn jacobians(&self, q: &Vector3<f64>) -> BodyJacobians {
        let h = 0.5 * self.0.l;
        let brick = Matrix2x3::new(1.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        let rods = [0, 1].map(|j| {
            let (s, c) = q[1 + j].sin_cos();
            let mut jac = brick;
            jac[(0, 1 + j)] = h * c;
            jac[(1, 1 + j)] = h * s;
            jac
        });
        let omegas = [Vector3::new(0.0, 1.0, 0.0), Vector3::new(0.0, 0.0, 1.0)];
        BodyJacobians {
            brick,
            rods,
            omegas,
        }
    }

    fn velocities(&self, q: &Vector3<f64>, v: &Vector3<f64>) -> BodyVelocities {
        let h = 0.5 * self.0.l;
        let brick = Vector2::new(v[0], 0.0);
        let rods = [0, 1].map(|j| {
            let (s, c) = q[1 + j].sin_cos();
            brick + Vector2::new(c, s) * (h * v[1 + j])
        });
        BodyVelocities {
            brick,
            rods,
            omegas: [v[1], v[2]],
        }
    }

    /// The thrust force on rod j, `f_j (cos θj, sin θj)` (N).
    pub fn thrust_force(q: &Vector3<f64>, u: &Vector2<f64>, j: usize) -> Vector2<f64> {
        let (s, c) = q[1 + j].sin_cos();
        Vector2::new(c, s) * u[j]
    }

    /// The scaled linear system `A z = b` solved at each evaluation, for
    /// inspection (its condition number bounds the solve's round-off).
    ///
    /// The unknowns `z` are, in order: the brick's acceleration (x, y); for rod
    /// 1 then rod 2, its centre-of-mass acceleration (x, y) and its tangential
    /// acceleration `(l/2) α`; the pin forces on rod 1 then rod 2 (x, y) and the
    /// rail's normal force, all divided by `mr`. All are in m/s². The rows are
    /// brick Newton (x, y), then for each rod Newton (x, y) and Euler, all
    /// divided by `mr` (Euler also by `l/2`), then the pin constraints (x, y) of
    /// each rod, then the rail constraint.
    pub fn linear_system(
        &self,
        q: &Vector3<f64>,
        v: &Vector3<f64>,
        u: &Vector2<f64>,
    ) -> (SMatrix<f64, UNKNOWNS, UNKNOWNS>, SVector<f64, UNKNOWNS>) {
        let p = &self.0;
        let h = 0.5 * p.l;
        let mb = p.mb / p.mr;
        // Jc / (mr (l/2)²): the Euler equation in tangential-acceleration units.
        let jc = (3.0 * p.r * p.r + p.l * p.l) / (3.0 * p.l * p.l);
        let mut a = SMatrix::<f64, UNKNOWNS, UNKNOWNS>::zeros();
        let mut b = SVector::<f64, UNKNOWNS>::zeros();

        // Brick, Newton: mb a_b + R_1 + R_2 − (0, N) = −(0, mb g).
        a[(0, AX)] = mb;
        a[(1, AY)] = mb;
        a[(1, NORMAL)] = -1.0;
        b[1] = -mb * p.g;
        for j in 0..2 {
            let (s, c) = q[1 + j].sin_cos();
            let (ax, ay, at) = (rod(j), rod(j) + 1, rod(j) + 2);
            let (rx, ry) = (pin(j), pin(j) + 1);
            a[(0, rx)] = 1.0;
            a[(1, ry)] = 1.0;
            // Rod j, Newton: a_j − R_j = F_j / mr − (0, g).
            let row = 2 + 3 * j;
            let thrust = Self::thrust_force(q, u, j) / p.mr;
            a[(row, ax)] = 1.0;
            a[(row, rx)] = -1.0;
            b[row] = thrust.x;
            a[(row + 1, ay)] = 1.0;
            a[(row + 1, ry)] = -1.0;
            b[row + 1] = thrust.y - p.g;
            // Rod j, Euler about its centre, divided by (l/2) mr:
            // Jc/(mr (l/2)²) (l/2) α − (d × R)_z / (mr l/2) = 0,
            // with (d × R)_z / (l/2) = −sin θ R_y − cos θ R_x.
            a[(row + 2, at)] = jc;
            a[(row + 2, rx)] = c;
            a[(row + 2, ry)] = s;
            // Pin j: a_j − a_b − (cos θ, sin θ) (l/2) α = (l/2) θ̇² (−sin θ, cos θ).
            let row = 8 + 2 * j;
            let w2 = h * v[1 + j] * v[1 + j];
            a[(row, ax)] = 1.0;
            a[(row, AX)] = -1.0;
            a[(row, at)] = -c;
            b[row] = -s * w2;
            a[(row + 1, ay)] = 1.0;
            a[(row + 1, AY)] = -1.0;
            a[(row + 1, at)] = -s;
            b[row + 1] = c * w2;
        }
        // Rail: a_by = 0.
        a[(12, AY)] = 1.0;
        (a, b)
    }

    /// Solves the Newton–Euler equations at (q, q̇, u).
    ///
    /// Errors with [`MassMatrixError::NonFinite`] when the state, inputs or
    /// solution are not finite, and [`MassMatrixError::NotPositiveDefinite`] when
    /// the linear system is singular (which happens only for non-physical
    /// parameters, see [`BrickRodParams::validate`]).
    pub fn solve(
        &self,
        q: &Vector3<f64>,
        v: &Vector3<f64>,
        u: &Vector2<f64>,
    ) -> Result<NewtonEulerSolution, MassMatrixError> {
        let (a, b) = self.linear_system(q, v, u);
        if !a.iter().chain(b.iter()).all(|x| x.is_finite()) {
            return Err(MassMatrixError::NonFinite);
        }
        let z = a
            .lu()
            .solve(&b)
            .ok_or(MassMatrixError::NotPositiveDefinite)?;
        if !z.iter().all(|x| x.is_finite()) {
            return Err(MassMatrixError::NonFinite);
        }
        let p = &self.0;
        let h = 0.5 * p.l;
        let v2 = |i: usize| Vector2::new(z[i], z[i + 1]);
        Ok(NewtonEulerSolution {
            accelerations: Vector3::new(z[AX], z[rod(0) + 2] / h, z[rod(1) + 2] / h),
            brick_acceleration: v2(AX),
            rod_accelerations: [v2(rod(0)), v2(rod(1))],
            pivot_forces: [v2(pin(0)) * p.mr, v2(pin(1)) * p.mr],
            rail_normal_force: z[NORMAL] * p.mr,
        })
    }
}

impl System<3, 2> for NewtonEuler {
    const COORDINATES: [&'static str; 3] = super::COORDINATES;
    const INPUTS: [&'static str; 2] = super::INPUTS;

    /// `Σ m Jvᵀ Jv + Jc Jωᵀ Jω` over the bodies, from their velocity Jacobians.
    fn mass_matrix(&self, _t: f64, q: &Vector3<f64>) -> Matrix3<f64> {
        let p = &self.0;
        let jac = self.jacobians(q);
        let jc = p.rod_inertia_cm();
        let mut m = jac.brick.transpose() * jac.brick * p.mb;
        for j in 0..2 {
            m += jac.rods[j].transpose() * jac.rods[j] * p.mr;
            m += jac.omegas[j] * jac.omegas[j].transpose() * jc;
        }
        m
    }

    /// `M q̈` with q̈ from the Newton–Euler solve (NaN if the solve fails), so
    /// that M q̈ = f holds.
    fn forcing(
        &self,
        t: f64,
        q: &Vector3<f64>,
        v: &Vector3<f64>,
        u: &Vector2<f64>,
    ) -> Vector3<f64> {
        match self.solve(q, v, u) {
            Ok(s) => self.mass_matrix(t, q) * s.accelerations,
            Err(_) => Vector3::repeat(f64::NAN),
        }
    }

    fn kinetic_energy(&self, _t: f64, q: &Vector3<f64>, v: &Vector3<f64>) -> f64 {
        let p = &self.0;
        let bodies = self.velocities(q, v);
        let jc = p.rod_inertia_cm();
        let rods: f64 = (0..2)
            .map(|j| {
                0.5 * p.mr * bodies.rods[j].norm_squared() + 0.5 * jc * bodies.omegas[j].powi(2)
            })
            .sum();
        0.5 * p.mb * bodies.brick.norm_squared() + rods
    }

    /// `Σ m g y_cm`: the brick is at y = 0, rod j's centre at `−(l/2) cos θj`.
    fn potential_energy(&self, _t: f64, q: &Vector3<f64>) -> f64 {
        let p = &self.0;
        (0..2)
            .map(|j| p.mr * p.g * (-0.5 * p.l * q[1 + j].cos()))
            .sum()
    }

    /// `Σ Jvᵀ F_j`: each thrust projected through its rod's centre-of-mass Jacobian.
    fn generalized_forces(
        &self,
        _t: f64,
        q: &Vector3<f64>,
        _v: &Vector3<f64>,
        u: &Vector2<f64>,
    ) -> Vector3<f64> {
        let jac = self.jacobians(q);
        (0..2)
            .map(|j| jac.rods[j].transpose() * Self::thrust_force(q, u, j))
            .sum()
    }

    /// `Σ Jvᵀ (m v_cm) + Jωᵀ (Jc ω)`: the bodies' momenta projected on the
    /// coordinates.
    fn momenta(&self, _t: f64, q: &Vector3<f64>, v: &Vector3<f64>) -> Vector3<f64> {
        let p = &self.0;
        let jac = self.jacobians(q);
        let bodies = self.velocities(q, v);
        let jc = p.rod_inertia_cm();
        let mut momenta = jac.brick.transpose() * bodies.brick * p.mb;
        for j in 0..2 {
            momenta += jac.rods[j].transpose() * bodies.rods[j] * p.mr;
            momenta += jac.omegas[j] * (jc * bodies.omegas[j]);
        }
        momenta
    }

    /// q̈ from the Newton–Euler solve, not from M and f.
    fn accelerations(
        &self,
        _t: f64,
        q: &Vector3<f64>,
        v: &Vector3<f64>,
        u: &Vector2<f64>,
    ) -> Result<Vector3<f64>, MassMatrixError> {
        self.solve(q, v, u).map(|s| s.accelerations)
    }
}
