//! Undamped modal analysis of a [`Linearization`].
//!
//! [`Linearization::modes`] solves K φ = ω² M0 φ on the second-order form
//! M0 δq̈ + C δq̇ + K δq = B δu that [`crate::linearize::linearize`] builds
//! (see its module for a worked example), with the Jacobians from
//! [`System::jacobians`](crate::System::jacobians): symbolic for
//! `#[lagrangian]` systems, central finite differences (see
//! [`DEFAULT_RELATIVE_STEP`]) for any other system. About an equilibrium the
//! modes are the small oscillations; about a moving point, K carries the
//! (∂M/∂q) q̈0 term and the modes are only indicative (see
//! [`Modes::stiffness_asymmetry`]).

use nalgebra::{DMatrix, SVector};

use crate::linearize::{Linearization, ModalError};

// Defined beside `System::jacobians`, whose finite-difference default uses it.
pub use crate::system::DEFAULT_RELATIVE_STEP;

/// Default tolerance to call a mode rigid: |ω²| ≤ tolerance · max_k |ω_k²|.
///
/// The finite-difference stiffness carries a relative error of about 1e-10
/// (see [`DEFAULT_RELATIVE_STEP`]); 1e-8 leaves two orders of magnitude of
/// margin above that noise while still resolving modes 10⁴ times slower in
/// ω than the fastest one.
pub const DEFAULT_RIGID_TOLERANCE: f64 = 1e-8;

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

impl<const N: usize, const M: usize> Linearization<N, M> {
    fn check_finite(&self) -> Result<(), ModalError> {
        let finite = |s: &[f64]| s.iter().all(|x| x.is_finite());
        for (what, ok) in [
            ("mass matrix", finite(self.mass.as_slice())),
            ("stiffness", finite(self.stiffness.as_slice())),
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
