//! The contract between generated code and the runtime.
//!
//! Every `#[lagrangian]` struct implements [`System`]; everything else in this
//! crate (integrators, inputs, trajectories, checks) is written against it, so
//! any generated system can be simulated without glue code. Hand-written and
//! independent reference models implement it too.

use nalgebra::{RealField, SMatrix, SVector};

/// Why the accelerations q̈ could not be computed from M(q) q̈ = f.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum MassMatrixError {
    /// The mass matrix is singular or indefinite, so its Cholesky factorization failed.
    #[error("mass matrix is not positive definite")]
    NotPositiveDefinite,
    /// The mass matrix or the forcing contains NaN or an infinity.
    #[error("mass matrix or forcing is not finite")]
    NonFinite,
    /// A constrained system's constraint Jacobian J = [Φ_q; A] lost rank
    /// (a linkage at a toggle point, or dependent constraints): row `row`
    /// of J is, to within the rank tolerance of
    /// [`crate::constraint::RANK_TOLERANCE`], a combination of the rows
    /// before it, so the multipliers are not determined.
    #[error(
        "the constraint Jacobian lost rank: constraint {row} depends on the ones before it \
         (relative pivot {pivot:e})"
    )]
    ConstraintRankDeficient {
        /// The first dependent constraint row.
        row: usize,
        /// Its pivot in the Cholesky factorization of J M⁻¹ Jᵀ over its
        /// diagonal entry (1 for a row orthogonal to the others, 0 for a
        /// dependent one).
        pivot: f64,
    },
}

/// A mechanical system with `N` generalized coordinates and `M` inputs,
/// written as M(t, q) q̈ = f(t, q, q̇, u).
///
/// `q` are the coordinates, `v` = q̇ the generalized velocities, `u` the inputs.
pub trait System<const N: usize, const M: usize> {
    /// Names of the generalized coordinates, in declaration order.
    const COORDINATES: [&'static str; N];
    /// Names of the inputs, in declaration order.
    const INPUTS: [&'static str; M];
    /// Whether [`System::accelerations_and_forces_deferred`] leaves its test
    /// to the caller (it is then not the tested call): DOPRI5 evaluates a
    /// step's stages again through the tested call only for such a system,
    /// when their error norm is not finite. `false` by default; `true` for
    /// `#[lagrangian]` systems with prepared values.
    const DEFERS_TEST: bool = false;

    /// The mass matrix M = ∂²L/∂q̇∂q̇ (symmetric).
    fn mass_matrix(&self, t: f64, q: &SVector<f64, N>) -> SMatrix<f64, N, N>;

    /// The right-hand side f with M q̈ = f.
    fn forcing(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        v: &SVector<f64, N>,
        u: &SVector<f64, M>,
    ) -> SVector<f64, N>;

    /// M and f together; generated systems share subexpressions between the two.
    fn mass_matrix_and_forcing(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        v: &SVector<f64, N>,
        u: &SVector<f64, M>,
    ) -> (SMatrix<f64, N, N>, SVector<f64, N>) {
        (self.mass_matrix(t, q), self.forcing(t, q, v, u))
    }

    /// Kinetic energy T.
    fn kinetic_energy(&self, t: f64, q: &SVector<f64, N>, v: &SVector<f64, N>) -> f64;

    /// Potential energy V.
    fn potential_energy(&self, t: f64, q: &SVector<f64, N>) -> f64;

    /// Generalized (non-conservative) forces Q, so that the input power is Q·q̇.
    fn generalized_forces(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        v: &SVector<f64, N>,
        u: &SVector<f64, M>,
    ) -> SVector<f64, N>;

    /// Generalized momenta p = ∂L/∂q̇.
    fn momenta(&self, t: f64, q: &SVector<f64, N>, v: &SVector<f64, N>) -> SVector<f64, N>;

    /// The derived expression of the mass-matrix entry `M[i][j]`, as text in the
    /// notation of `EQUATIONS`, for systems whose equations were derived;
    /// `None` for hand-written systems and out-of-range indices.
    fn mass_matrix_entry_text(&self, i: usize, j: usize) -> Option<&'static str> {
        let _ = (i, j);
        None
    }

    /// The derived expression of the forcing entry `f[i]`, as text in the
    /// notation of `EQUATIONS`; `None` for hand-written systems and
    /// out-of-range indices.
    fn forcing_entry_text(&self, i: usize) -> Option<&'static str> {
        let _ = i;
        None
    }

    /// The accelerations q̈ = M⁻¹ f, by Cholesky factorization.
    ///
    /// Returns an error, never NaN, when M is not positive definite or M, f are
    /// not finite.
    fn accelerations(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        v: &SVector<f64, N>,
        u: &SVector<f64, M>,
    ) -> Result<SVector<f64, N>, MassMatrixError> {
        let (m, f) = self.mass_matrix_and_forcing(t, q, v, u);
        solve_spd(m, f)
    }

    /// The accelerations q̈ and the generalized forces Q together, what an
    /// integrator needs for the state and the work W = ∫ Q·q̇ dt.
    ///
    /// The default calls [`System::accelerations`] then
    /// [`System::generalized_forces`]; `#[lagrangian]` systems compute both
    /// from one program (the sines and cosines once), with the same values
    /// to the bit as the two calls.
    #[inline]
    fn accelerations_and_forces(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        v: &SVector<f64, N>,
        u: &SVector<f64, M>,
    ) -> Result<(SVector<f64, N>, SVector<f64, N>), MassMatrixError> {
        let a = self.accelerations(t, q, v, u)?;
        Ok((a, self.generalized_forces(t, q, v, u)))
    }

    /// The values of the parameters alone that
    /// [`System::accelerations_and_forces_prepared`] reads, computed once:
    /// what a hand-written right-hand side keeps in its struct (the
    /// parameters' products, the pivots of M that do not depend on q and
    /// their reciprocals). The integrators call it once per run, then only
    /// the prepared right-hand side, so there is no branch per evaluation.
    ///
    /// The default holds nothing (zeros), which the default
    /// [`System::accelerations_and_forces_prepared`] ignores. A
    /// `#[lagrangian]` system whose constant pivot is not finite and
    /// positive (a massless rod) prepares NaN in its place, so that the
    /// prepared call fails its test of q̈ and reports the plain call's error.
    #[inline]
    fn prepared_values(&self) -> Prepared {
        Prepared::default()
    }

    /// [`System::accelerations_and_forces`], reading `prepared`, which must
    /// come from this system's [`System::prepared_values`] (with the
    /// parameters it has now): the same values to the bit and the same
    /// errors, without recomputing what depends on the parameters alone.
    /// The default ignores `prepared`.
    #[inline]
    fn accelerations_and_forces_prepared(
        &self,
        prepared: &Prepared,
        t: f64,
        q: &SVector<f64, N>,
        v: &SVector<f64, N>,
        u: &SVector<f64, M>,
    ) -> Result<(SVector<f64, N>, SVector<f64, N>), MassMatrixError> {
        let _ = prepared;
        self.accelerations_and_forces(t, q, v, u)
    }

    /// [`System::accelerations_and_forces_prepared`] with its test left to
    /// the caller: where that call succeeds, the same values to the bit;
    /// where it fails, either the same error or `Ok` with a q̈ of which a
    /// value is not finite (never a finite wrong answer). A caller that
    /// tests q̈, or values computed from every part of it, and calls
    /// [`System::accelerations_and_forces_prepared`] when that test fails,
    /// learns every error it would have. DOPRI5 does: its error norm is that
    /// test, once per step instead of once per evaluation.
    ///
    /// The default is the tested call. `#[lagrangian]` systems with
    /// prepared values give their solve with its pivots tested but not q̈:
    /// a pivot of M that is not positive and finite makes q̈ NaN. Such a
    /// system sets [`System::DEFERS_TEST`].
    #[inline]
    fn accelerations_and_forces_deferred(
        &self,
        prepared: &Prepared,
        t: f64,
        q: &SVector<f64, N>,
        v: &SVector<f64, N>,
        u: &SVector<f64, M>,
    ) -> Result<(SVector<f64, N>, SVector<f64, N>), MassMatrixError> {
        self.accelerations_and_forces_prepared(prepared, t, q, v, u)
    }

    /// The Jacobians ∂f/∂q, ∂f/∂q̇, ∂f/∂u and ∂M/∂q_k at (t, q, q̇, u).
    ///
    /// The default takes central finite differences
    /// ([`finite_difference_jacobians`]); `#[lagrangian]`
    /// systems override it with symbolically derived Jacobians.
    fn jacobians(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        v: &SVector<f64, N>,
        u: &SVector<f64, M>,
    ) -> Jacobians<N, M> {
        finite_difference_jacobians(self, t, q, v, u, DEFAULT_RELATIVE_STEP)
    }
}

/// How many values a [`Prepared`] holds: a system that would prepare more
/// prepares none (`#[lagrangian]` then writes no `prepared_values`, and its
/// prepared call is the plain one).
pub const PREPARED_CAPACITY: usize = 64;

/// A system's values of its parameters alone, from
/// [`System::prepared_values`], for
/// [`System::accelerations_and_forces_prepared`]. Which value is where is
/// the system's own business.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Prepared(#[doc(hidden)] pub [f64; PREPARED_CAPACITY]);

impl Default for Prepared {
    /// Nothing prepared: zeros.
    fn default() -> Self {
        Prepared([0.0; PREPARED_CAPACITY])
    }
}

/// The Jacobians of M(t, q) q̈ = f(t, q, q̇, u) at one point.
#[derive(Debug, Clone, PartialEq)]
pub struct Jacobians<const N: usize, const M: usize> {
    /// ∂f/∂q: entry (i, k) is ∂fᵢ/∂q_k.
    pub forcing_q: SMatrix<f64, N, N>,
    /// ∂f/∂q̇: entry (i, k) is ∂fᵢ/∂q̇_k.
    pub forcing_v: SMatrix<f64, N, N>,
    /// ∂f/∂u: entry (i, k) is ∂fᵢ/∂u_k.
    pub forcing_u: SMatrix<f64, N, M>,
    /// ∂M/∂q_k for k = 0..N.
    pub mass_q: [SMatrix<f64, N, N>; N],
}

/// Default relative finite-difference step, ε^(1/3) ≈ 6.06e-6 for f64.
///
/// For a central difference the truncation error is about h² |f'''| / 6 and the
/// rounding error about ε |f| / h; they balance at h ≈ ε^(1/3), leaving a
/// relative Jacobian error of order ε^(2/3) ≈ 4e-11 for smooth, order-one
/// functions. The step for component i is `step · max(1, |x_i|)`.
pub const DEFAULT_RELATIVE_STEP: f64 = 6.055_454_452_393_343e-6;

/// Central-difference Jacobians of f and M, with component step
/// `relative_step · max(1, |x_i|)` (see [`DEFAULT_RELATIVE_STEP`] for the
/// error): the default of [`System::jacobians`].
pub fn finite_difference_jacobians<S, const N: usize, const M: usize>(
    system: &S,
    t: f64,
    q: &SVector<f64, N>,
    v: &SVector<f64, N>,
    u: &SVector<f64, M>,
    relative_step: f64,
) -> Jacobians<N, M>
where
    S: System<N, M> + ?Sized,
{
    let f =
        |q: &SVector<f64, N>, v: &SVector<f64, N>, u: &SVector<f64, M>| system.forcing(t, q, v, u);
    let mut forcing_q = SMatrix::<f64, N, N>::zeros();
    let mut forcing_v = SMatrix::<f64, N, N>::zeros();
    let mut mass_q = [SMatrix::<f64, N, N>::zeros(); N];
    for k in 0..N {
        let (mut qp, mut qm) = (*q, *q);
        let h = relative_step * q[k].abs().max(1.0);
        qp[k] += h;
        qm[k] -= h;
        // Divide by the step actually represented in floating point.
        let dq = qp[k] - qm[k];
        forcing_q.set_column(k, &((f(&qp, v, u) - f(&qm, v, u)) / dq));
        mass_q[k] = (system.mass_matrix(t, &qp) - system.mass_matrix(t, &qm)) / dq;

        let (mut vp, mut vm) = (*v, *v);
        let h = relative_step * v[k].abs().max(1.0);
        vp[k] += h;
        vm[k] -= h;
        let dv = vp[k] - vm[k];
        forcing_v.set_column(k, &((f(q, &vp, u) - f(q, &vm, u)) / dv));
    }
    let mut forcing_u = SMatrix::<f64, N, M>::zeros();
    for k in 0..M {
        let (mut up, mut um) = (*u, *u);
        let h = relative_step * u[k].abs().max(1.0);
        up[k] += h;
        um[k] -= h;
        let du = up[k] - um[k];
        forcing_u.set_column(k, &((f(q, v, &up) - f(q, v, &um)) / du));
    }
    Jacobians {
        forcing_q,
        forcing_v,
        forcing_u,
        mass_q,
    }
}

/// Solves M a = f for a symmetric positive definite M, by Cholesky
/// factorization M = L Lᵀ and two triangular solves.
///
/// Errors when M or f is not finite or M is not positive definite (a pivot
/// that is not positive).
///
/// Written out rather than calling `nalgebra::Cholesky`: with the same
/// checks around both, this left-looking loop over contiguous columns takes
/// fewer instructions per `accelerations` (callgrind,
/// `benches/instructions.sh`) for the brick-rod (523 against 618) and the
/// 10-link pendulum (5637 against 6350), and as many at 20 links (23008
/// against 22977).
///
/// Generic over the scalar for the `f32` systems of `scalar = f32`; the
/// same code for `f64`.
pub fn solve_spd<T: RealField + Copy, const N: usize>(
    m: SMatrix<T, N, N>,
    f: SVector<T, N>,
) -> Result<SVector<T, N>, MassMatrixError> {
    let all_finite = |xs: &[T]| xs.iter().all(|x| x.is_finite());
    if !(all_finite(m.as_slice()) && all_finite(f.as_slice())) {
        return Err(MassMatrixError::NonFinite);
    }
    // `l[j]` is column j of M (column-major storage); the factorization
    // overwrites rows j.. of it with column j of L. Left-looking: column j
    // takes `L[j][k] ·` column k away for each k < j, an update over
    // contiguous entries that needs no reassociation to vectorize.
    let mut l: [[T; N]; N] = m.data.0;
    let mut inv_diag = [T::zero(); N];
    for j in 0..N {
        let (done, rest) = l.split_at_mut(j);
        let col = &mut rest[0];
        for prev in done.iter() {
            let ljk = prev[j];
            for (x, y) in col[j..].iter_mut().zip(&prev[j..]) {
                *x -= ljk * *y;
            }
        }
        let d = col[j];
        // NaN is not greater than zero either.
        if d.partial_cmp(&T::zero()) != Some(core::cmp::Ordering::Greater) {
            return Err(MassMatrixError::NotPositiveDefinite);
        }
        let inv = T::one() / d.sqrt();
        inv_diag[j] = inv;
        for x in &mut col[j..] {
            *x *= inv;
        }
    }
    // L y = f by columns, then Lᵀ a = y by rows of Lᵀ (columns of L).
    let mut a: [T; N] = f.data.0[0];
    for j in 0..N {
        a[j] *= inv_diag[j];
        let aj = a[j];
        for (x, y) in a[j + 1..].iter_mut().zip(&l[j][j + 1..]) {
            *x -= *y * aj;
        }
    }
    for i in (0..N).rev() {
        let mut s = a[i];
        for (x, y) in a[i + 1..].iter().zip(&l[i][i + 1..]) {
            s -= *y * *x;
        }
        a[i] = s * inv_diag[i];
    }
    let a = SVector::<T, N>::from(a);
    if all_finite(a.as_slice()) {
        Ok(a)
    } else {
        Err(MassMatrixError::NotPositiveDefinite)
    }
}

/// Which failure a written-out solve of M q̈ = f met, given M and f: not
/// finite when any entry is NaN or infinite, otherwise not positive definite.
///
/// The solve that `#[lagrangian]` writes out checks only its pivots and its
/// result (a non-finite entry always reaches one of them), and calls this,
/// with M and f recomputed, to tell the two apart; it gives the error
/// [`solve_spd`] would.
#[cold]
#[inline(never)]
pub fn solve_failure<T: RealField + Copy, const N: usize>(
    (m, f): (SMatrix<T, N, N>, SVector<T, N>),
) -> MassMatrixError {
    if m.iter().chain(f.iter()).all(|x| x.is_finite()) {
        MassMatrixError::NotPositiveDefinite
    } else {
        MassMatrixError::NonFinite
    }
}

/// Whether every aᵢ is finite: Σ (aᵢ − aᵢ) = 0, which holds exactly when
/// none is infinite or NaN (one comparison, where `is_finite` on each is a
/// bit test apiece).
#[inline(always)]
pub fn all_finite<const N: usize>(a: &SVector<f64, N>) -> bool {
    // From the first term, not from 0.0 + …: one addition fewer.
    let mut terms = a.iter().map(|&x| zero_if_finite(x));
    match terms.next() {
        Some(first) => terms.fold(first, |z, x| z + x) == 0.0,
        None => true,
    }
}

/// x − x: 0 for a finite x, NaN otherwise (as `integrate::state`'s, which
/// needs `std`).
#[allow(clippy::eq_op)]
#[inline(always)]
fn zero_if_finite(x: f64) -> f64 {
    x - x
}

/// `f()`, out of line and marked cold: the failure path of a generated
/// `accelerations_and_forces_deferred`, kept out of the integrators' loops.
#[doc(hidden)]
#[cold]
#[inline(never)]
pub fn cold<T>(f: impl FnOnce() -> T) -> T {
    f()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A deterministic stream of numbers in [-1, 1).
    fn numbers(seed: u64) -> impl FnMut() -> f64 {
        let mut x = seed;
        move || {
            x = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = x;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            z ^= z >> 31;
            (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        }
    }

    /// Against nalgebra's Cholesky on random SPD matrices B Bᵀ + εI: the
    /// residual |M a − f| within 1e-12 of |M| |a| + |f| (backward-stable
    /// solves leave a residual of a few N·u of that), and the two solutions
    /// within the same bound scaled by the condition number estimate.
    fn check<const N: usize>(seed: u64) {
        let mut r = numbers(seed);
        for _ in 0..200 {
            let b = SMatrix::<f64, N, N>::from_fn(|_, _| r());
            let m = b * b.transpose() + SMatrix::<f64, N, N>::identity() * 1e-3;
            let f = SVector::<f64, N>::from_fn(|_, _| r());
            let a = solve_spd(m, f).expect("positive definite");
            let residual = (m * a - f).amax();
            let scale = m.amax() * a.amax() + f.amax();
            assert!(residual <= 1e-12 * scale, "N = {N}: residual {residual:e}");
            let na = nalgebra::Cholesky::new(m).unwrap().solve(&f);
            let cond = m.norm() * m.try_inverse().unwrap().norm();
            assert!(
                (a - na).amax() <= 1e-13 * cond * a.amax().max(1.0),
                "N = {N}: differs from nalgebra by {:e}",
                (a - na).amax()
            );
        }
    }

    #[test]
    fn solves_like_nalgebra_cholesky() {
        check::<1>(1);
        check::<2>(2);
        check::<3>(3);
        check::<5>(5);
        check::<8>(8);
        check::<20>(20);
    }

    #[test]
    fn rejects_what_is_not_positive_definite_or_finite() {
        let f = SVector::<f64, 2>::new(1.0, 2.0);
        let singular = SMatrix::<f64, 2, 2>::new(1.0, 1.0, 1.0, 1.0);
        let indefinite = SMatrix::<f64, 2, 2>::new(1.0, 2.0, 2.0, 1.0);
        let negative = SMatrix::<f64, 2, 2>::new(-1.0, 0.0, 0.0, 1.0);
        for m in [singular, indefinite, negative, SMatrix::zeros()] {
            assert_eq!(
                solve_spd(m, f),
                Err(MassMatrixError::NotPositiveDefinite),
                "{m}"
            );
        }
        let nan = SMatrix::<f64, 2, 2>::new(1.0, f64::NAN, f64::NAN, 1.0);
        assert_eq!(solve_spd(nan, f), Err(MassMatrixError::NonFinite));
        let inf = SVector::<f64, 2>::new(f64::INFINITY, 0.0);
        assert_eq!(
            solve_spd(SMatrix::identity(), inf),
            Err(MassMatrixError::NonFinite)
        );
    }
}
