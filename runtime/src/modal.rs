//! Linearization about an equilibrium and undamped modal analysis.
//!
//! [`linearize`] turns M(q) q̈ = f(q, q̇, u) near a point (q0, q̇ = 0, u0) into
//!
//! ```text
//! M0 δq̈ + C δq̇ + K δq = B δu,   M0 = M(q0), K = -∂f/∂q, C = -∂f/∂q̇, B = ∂f/∂u,
//! ```
//!
//! with the Jacobians from [`System::jacobians`]: symbolic for `#[lagrangian]`
//! systems, central finite differences (see [`DEFAULT_RELATIVE_STEP`]) for any
//! other [`System`]. [`linearize_with_step`] always takes finite differences.
//! [`Linearization::modes`] then solves K v = ω² M0 v, and
//! [`Linearization::state_space`] gives ẋ = A x + B u for x = (q, q̇).
//!
//! ```
//! use lagrangian_runtime::modal::{linearize, ModeKind};
//! use lagrangian_runtime::System;
//! use nalgebra::{SMatrix, SVector};
//!
//! /// A unit mass on a spring of stiffness 4: ω = 2.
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
//! let lin = linearize(&Spring, 0.0, &SVector::zeros(), &SVector::zeros());
//! let modes = lin.modes().unwrap();
//! assert_eq!(modes.modes[0].kind, ModeKind::Oscillatory);
//! assert!((modes.modes[0].omega - 2.0).abs() < 1e-9);
//! ```

use nalgebra::{DMatrix, SMatrix, SVector};

use crate::System;

// Defined beside `System::jacobians`, whose finite-difference default uses it.
pub use crate::system::DEFAULT_RELATIVE_STEP;

/// Default tolerance to call a mode rigid: |ω²| ≤ tolerance · max_k |ω_k²|.
///
/// The finite-difference stiffness carries a relative error of about 1e-10
/// (see [`DEFAULT_RELATIVE_STEP`]); 1e-8 leaves two orders of magnitude of
/// margin above that noise while still resolving modes 10⁴ times slower in
/// ω than the fastest one.
pub const DEFAULT_RIGID_TOLERANCE: f64 = 1e-8;

/// Why a modal analysis failed.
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

/// The linear model M0 δq̈ + C δq̇ + K δq = B δu about (q0, q̇ = 0, u0).
#[derive(Debug, Clone, PartialEq)]
pub struct Linearization<const N: usize, const M: usize> {
    /// Time of the linearization.
    pub t: f64,
    /// Coordinates of the linearization point.
    pub q0: SVector<f64, N>,
    /// Inputs at the linearization point.
    pub u0: SVector<f64, M>,
    /// M0 = M(q0).
    pub mass: SMatrix<f64, N, N>,
    /// K = -∂f/∂q at (q0, 0, u0).
    pub stiffness: SMatrix<f64, N, N>,
    /// C = -∂f/∂q̇ at (q0, 0, u0).
    pub damping: SMatrix<f64, N, N>,
    /// B = ∂f/∂u at (q0, 0, u0): generalized force per unit input.
    pub input: SMatrix<f64, N, M>,
    /// f(q0, 0, u0); zero at an equilibrium.
    pub residual: SVector<f64, N>,
}

/// State-space form ẋ = A x + B u of a [`Linearization`], with x = (δq, δq̇).
#[derive(Debug, Clone, PartialEq)]
pub struct StateSpace {
    /// A = [[0, I], [-M0⁻¹ K, -M0⁻¹ C]], 2N × 2N.
    pub a: DMatrix<f64>,
    /// `B = [[0], [M0⁻¹ B]]`, 2N × M.
    pub b: DMatrix<f64>,
}

/// Whether a mode moves freely, oscillates, or diverges.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModeKind {
    /// ω ≈ 0: a rigid-body (free) motion such as translation along a rail.
    Rigid,
    /// ω² > 0: an oscillation with period 2π/ω.
    Oscillatory,
    /// ω² < 0: the equilibrium is unstable along this mode; `omega` is the growth rate.
    Unstable,
}

/// One undamped mode, K φ = ω² M0 φ.
#[derive(Debug, Clone, PartialEq)]
pub struct Mode<const N: usize> {
    /// Rigid, oscillatory or unstable.
    pub kind: ModeKind,
    /// The eigenvalue ω² (negative for an unstable mode, ≈ 0 for a rigid one).
    pub omega_squared: f64,
    /// √|ω²| in rad/s; exactly 0 for a rigid mode.
    pub omega: f64,
    /// Mode shape, mass-normalized (φᵀ M0 φ = 1), sign chosen so that its
    /// largest-magnitude component is positive.
    pub shape: SVector<f64, N>,
}

impl<const N: usize> Mode<N> {
    /// Period 2π/ω in seconds, for an oscillatory mode.
    pub fn period(&self) -> Option<f64> {
        (self.kind == ModeKind::Oscillatory).then(|| std::f64::consts::TAU / self.omega)
    }

    /// Modal participation φᵀ b of a generalized force b (for instance B d).
    pub fn participation(&self, force: &SVector<f64, N>) -> f64 {
        self.shape.dot(force)
    }
}

/// All modes of a [`Linearization`], sorted by ascending ω² (rigid modes first
/// at a stable equilibrium, unstable modes before them).
#[derive(Debug, Clone, PartialEq)]
pub struct Modes<const N: usize> {
    /// The modes, ascending in ω².
    pub modes: Vec<Mode<N>>,
    /// Relative asymmetry ‖K − Kᵀ‖ / ‖K‖ of the stiffness (0 if K = 0). The
    /// modes use the symmetric part; a large value means the point is not a
    /// conservative equilibrium and the modes are only indicative.
    pub stiffness_asymmetry: f64,
}

impl<const N: usize> Modes<N> {
    /// The rigid modes.
    pub fn rigid(&self) -> impl Iterator<Item = &Mode<N>> {
        self.modes.iter().filter(|m| m.kind == ModeKind::Rigid)
    }

    /// The oscillatory modes, ascending in ω.
    pub fn oscillatory(&self) -> impl Iterator<Item = &Mode<N>> {
        self.modes
            .iter()
            .filter(|m| m.kind == ModeKind::Oscillatory)
    }
}

/// Linearizes `system` about (q0, q̇ = 0, u0) at time `t` from
/// [`System::jacobians`]: K = −∂f/∂q, C = −∂f/∂q̇, B = ∂f/∂u.
///
/// For a `#[lagrangian]` system the Jacobians are symbolic, exact to
/// rounding; any other system falls back on central differences with the
/// [`DEFAULT_RELATIVE_STEP`] (the same values as [`linearize_with_step`]).
/// K omits the term (∂M/∂q) M0⁻¹ f(q0, 0, u0), which vanishes at an
/// equilibrium; [`crate::linearize::linearize`] keeps it for any point.
pub fn linearize<S, const N: usize, const M: usize>(
    system: &S,
    t: f64,
    q0: &SVector<f64, N>,
    u0: &SVector<f64, M>,
) -> Linearization<N, M>
where
    S: System<N, M> + ?Sized,
{
    let v0 = SVector::<f64, N>::zeros();
    let j = system.jacobians(t, q0, &v0, u0);
    let (mass, residual) = system.mass_matrix_and_forcing(t, q0, &v0, u0);
    Linearization {
        t,
        q0: *q0,
        u0: *u0,
        mass,
        stiffness: -j.forcing_q,
        damping: -j.forcing_v,
        input: j.forcing_u,
        residual,
    }
}

/// Linearizes `system` about (q0, q̇ = 0, u0) by central differences with
/// component step `relative_step · max(1, |x_i|)`.
pub fn linearize_with_step<S, const N: usize, const M: usize>(
    system: &S,
    t: f64,
    q0: &SVector<f64, N>,
    u0: &SVector<f64, M>,
    relative_step: f64,
) -> Linearization<N, M>
where
    S: System<N, M> + ?Sized,
{
    let v0 = SVector::<f64, N>::zeros();
    let f =
        |q: &SVector<f64, N>, v: &SVector<f64, N>, u: &SVector<f64, M>| system.forcing(t, q, v, u);

    let mut stiffness = SMatrix::<f64, N, N>::zeros();
    let mut damping = SMatrix::<f64, N, N>::zeros();
    for j in 0..N {
        let hq = relative_step * q0[j].abs().max(1.0);
        let (mut qp, mut qm) = (*q0, *q0);
        qp[j] += hq;
        qm[j] -= hq;
        // Divide by the step actually represented in floating point.
        let dq = qp[j] - qm[j];
        stiffness.set_column(j, &(-(f(&qp, &v0, u0) - f(&qm, &v0, u0)) / dq));

        let hv = relative_step;
        let (mut vp, mut vm) = (v0, v0);
        vp[j] += hv;
        vm[j] -= hv;
        damping.set_column(j, &(-(f(q0, &vp, u0) - f(q0, &vm, u0)) / (2.0 * hv)));
    }

    let mut input = SMatrix::<f64, N, M>::zeros();
    for j in 0..M {
        let hu = relative_step * u0[j].abs().max(1.0);
        let (mut up, mut um) = (*u0, *u0);
        up[j] += hu;
        um[j] -= hu;
        let du = up[j] - um[j];
        input.set_column(j, &((f(q0, &v0, &up) - f(q0, &v0, &um)) / du));
    }

    Linearization {
        t,
        q0: *q0,
        u0: *u0,
        mass: system.mass_matrix(t, q0),
        stiffness,
        damping,
        input,
        residual: f(q0, &v0, u0),
    }
}

impl<const N: usize, const M: usize> Linearization<N, M> {
    fn check_finite(&self) -> Result<(), ModalError> {
        let finite = |s: &[f64]| s.iter().all(|x| x.is_finite());
        for (what, ok) in [
            ("mass matrix", finite(self.mass.as_slice())),
            ("stiffness", finite(self.stiffness.as_slice())),
            ("damping", finite(self.damping.as_slice())),
            ("input matrix", finite(self.input.as_slice())),
        ] {
            if !ok {
                return Err(ModalError::NonFinite { what });
            }
        }
        Ok(())
    }

    fn cholesky(&self) -> Result<nalgebra::Cholesky<f64, nalgebra::Const<N>>, ModalError> {
        self.check_finite()?;
        nalgebra::Cholesky::new(self.mass).ok_or_else(|| ModalError::MassNotPositiveDefinite {
            mass: format!("{:?}", self.mass.transpose().as_slice()),
        })
    }

    /// The state-space matrices for x = (δq, δq̇).
    pub fn state_space(&self) -> Result<StateSpace, ModalError> {
        let chol = self.cholesky()?;
        let mk = chol.solve(&self.stiffness);
        let mc = chol.solve(&self.damping);
        let mb = chol.solve(&self.input);
        let mut a = DMatrix::zeros(2 * N, 2 * N);
        let mut b = DMatrix::zeros(2 * N, M);
        for i in 0..N {
            a[(i, N + i)] = 1.0;
            for j in 0..N {
                a[(N + i, j)] = -mk[(i, j)];
                a[(N + i, N + j)] = -mc[(i, j)];
            }
            for j in 0..M {
                b[(N + i, j)] = mb[(i, j)];
            }
        }
        Ok(StateSpace { a, b })
    }

    /// Undamped modes with the [`DEFAULT_RIGID_TOLERANCE`].
    pub fn modes(&self) -> Result<Modes<N>, ModalError> {
        self.modes_with_tolerance(DEFAULT_RIGID_TOLERANCE)
    }

    /// Undamped modes K φ = ω² M0 φ, solved as the symmetric eigenproblem of
    /// L⁻¹ K_s L⁻ᵀ with M0 = L Lᵀ and K_s the symmetric part of K. A mode is
    /// rigid when |ω²| ≤ `rigid_tolerance` · max_k |ω_k²|. Damping is ignored.
    pub fn modes_with_tolerance(&self, rigid_tolerance: f64) -> Result<Modes<N>, ModalError> {
        let chol = self.cholesky()?;
        let l = chol.l();
        let k_sym = (self.stiffness + self.stiffness.transpose()) * 0.5;
        let k_norm = self.stiffness.norm();
        let stiffness_asymmetry = if k_norm > 0.0 {
            (self.stiffness - self.stiffness.transpose()).norm() / k_norm
        } else {
            0.0
        };

        // L⁻¹ K_s L⁻ᵀ = L⁻¹ (L⁻¹ K_s)ᵀ since K_s is symmetric.
        let lk = l.solve_lower_triangular(&k_sym).ok_or_else(|| {
            ModalError::MassNotPositiveDefinite {
                mass: format!("{:?}", self.mass.transpose().as_slice()),
            }
        })?;
        let mut reduced = l
            .solve_lower_triangular(&lk.transpose())
            .expect("L is invertible: it was just used");
        reduced = (reduced + reduced.transpose()) * 0.5;
        // A dynamic matrix: SymmetricEigen needs `DimSub<U1>`, which a generic
        // `Const<N>` does not provide.
        let eigen =
            nalgebra::SymmetricEigen::new(DMatrix::from_column_slice(N, N, reduced.as_slice()));
        let scale = eigen
            .eigenvalues
            .iter()
            .fold(0.0_f64, |m, x| m.max(x.abs()));

        let lt = l.transpose();
        let mut modes: Vec<Mode<N>> = (0..N)
            .map(|k| {
                let omega_squared = eigen.eigenvalues[k];
                // φ = L⁻ᵀ y is mass-normalized when y is a unit vector.
                let y =
                    SVector::<f64, N>::from_iterator(eigen.eigenvectors.column(k).iter().copied());
                let mut shape = lt
                    .solve_upper_triangular(&y)
                    .expect("Lᵀ is invertible: it was just used");
                let (imax, _) = shape.iamax_full();
                if shape[imax] < 0.0 {
                    shape = -shape;
                }
                let kind = if omega_squared.abs() <= rigid_tolerance * scale {
                    ModeKind::Rigid
                } else if omega_squared > 0.0 {
                    ModeKind::Oscillatory
                } else {
                    ModeKind::Unstable
                };
                let omega = match kind {
                    ModeKind::Rigid => 0.0,
                    _ => omega_squared.abs().sqrt(),
                };
                Mode {
                    kind,
                    omega_squared,
                    omega,
                    shape,
                }
            })
            .collect();
        modes.sort_by(|a, b| a.omega_squared.total_cmp(&b.omega_squared));
        Ok(Modes {
            modes,
            stiffness_asymmetry,
        })
    }
}
