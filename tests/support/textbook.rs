//! The harness of the textbook-system tests (`tests/textbook_*.rs`): each
//! system declared through `#[lagrangian]` is checked against its equations
//! of motion written out by hand from the standard derivations.
//!
//! Every system is checked at `SAMPLES` random parameters, times, states and
//! inputs (seeded SplitMix64): M (and its symmetry), f, T, V, Q, the momenta
//! p = ∂L/∂q̇ and the accelerations. Entries that are identically zero in the
//! hand equations must come out as exact `0.0`. The hand equations are
//! themselves cross-checked against finite differences of a hand-written
//! Lagrangian, so a mistake in them cannot hide behind a matching mistake in
//! the engine.
//!
//! Tolerance (engine against hand): `TOL` = 1e-12 relative to a per-entry
//! scale, the sum of the absolute values of the hand-written terms, widened
//! where noted to the terms the Lagrange form computes before they cancel
//! (the engine does not simplify ∂L/∂q − (∂p/∂q) q̇, so e.g. the
//! θ̇₁² sinθ₁ cosθ₁ terms of the double pendulum are formed and cancel in
//! floating point; their rounding is relative to their own size, not to the
//! result's). Both sides evaluate the same terms in a different order and
//! grouping, a few roundings of ~1.1e-16 each, so the difference is a few ulp
//! of that scale: 1e-12 leaves three orders of magnitude of margin, while a
//! wrong term, coefficient or sign shows up as an O(1) relative error.

use lagrangian::nalgebra::{SMatrix, SVector};
use lagrangian::runtime::System;

use super::SplitMix64;

pub const TOL: f64 = 1e-12;
pub const SAMPLES: usize = 2000;

/// A hand-written value with the scale its error is measured against.
///
/// A scale of exactly 0 marks an identically zero entry: the engine must
/// return an exact `0.0` there.
#[derive(Debug, Clone, Copy)]
pub struct Val {
    pub x: f64,
    pub scale: f64,
}

impl Val {
    pub const ZERO: Val = Val { x: 0.0, scale: 0.0 };

    /// Widens the scale by `extra` (terms that cancel in the derived form).
    pub fn widen(self, extra: f64) -> Val {
        Val {
            scale: self.scale + extra.abs(),
            ..self
        }
    }
}

/// The sum of `terms`, with the sum of their absolute values as scale.
pub fn terms(terms: &[f64]) -> Val {
    Val {
        x: terms.iter().sum(),
        scale: terms.iter().map(|t| t.abs()).sum(),
    }
}

/// The hand-written equations of a system at one state.
pub struct Hand<const N: usize> {
    pub m: [[Val; N]; N],
    pub f: [Val; N],
    pub t: Val,
    pub v: Val,
    pub q: [Val; N],
    pub p: [Val; N],
}

pub fn close(got: f64, want: Val, tol: f64, what: &str) {
    if want.scale == 0.0 {
        assert_eq!(want.x, 0.0, "{what}: a zero scale marks a zero entry");
        assert!(
            got == 0.0,
            "{what}: {got:e} where the hand equations have an exact zero"
        );
        return;
    }
    let rel = (got - want.x).abs() / want.scale;
    assert!(
        rel <= tol,
        "{what}: {got:e} vs hand-written {:e} (scale {:e}, relative error {rel:e})",
        want.x,
        want.scale
    );
}

/// The values of `hand` as a matrix and vector.
pub fn hand_m_f<const N: usize>(h: &Hand<N>) -> (SMatrix<f64, N, N>, SVector<f64, N>) {
    (
        SMatrix::from_fn(|i, j| h.m[i][j].x),
        SVector::from_fn(|i, _| h.f[i].x),
    )
}

/// A hand-written Lagrangian L(t, q, q̇).
pub type Lagrangian<'a, const N: usize> = &'a dyn Fn(f64, &[f64; N], &[f64; N]) -> f64;

/// Lagrange's equation by finite differences of a hand-written L(t, q, q̇):
/// M = ∂²L/∂q̇², f = Q + ∂L/∂q − (∂²L/∂q̇∂q) q̇ − ∂²L/∂q̇∂t, and p = ∂L/∂q̇.
///
/// Every T here is a quadratic polynomial in q̇, so central differences in q̇
/// are exact up to rounding for any step: unit steps keep that rounding at
/// eps·|L|. Derivatives in t and q use central differences with step `H`,
/// truncation ~H²/6 of the third derivative (~1e-11 relative) and rounding
/// ~eps·|L|/H (~2e-11·|L|).
pub fn finite_differences<const N: usize>(
    lag: Lagrangian<N>,
    forces: [f64; N],
    t: f64,
    q: [f64; N],
    v: [f64; N],
) -> ([[f64; N]; N], [f64; N], [f64; N]) {
    const H: f64 = 1e-5;
    let shifted = |x: [f64; N], i: usize, d: f64| {
        let mut y = x;
        y[i] += d;
        y
    };
    let p = |t: f64, q: &[f64; N], v: &[f64; N], i: usize| {
        (lag(t, q, &shifted(*v, i, 1.0)) - lag(t, q, &shifted(*v, i, -1.0))) / 2.0
    };
    let mut m = [[0.0; N]; N];
    let mut f = [0.0; N];
    let mut mom = [0.0; N];
    for i in 0..N {
        mom[i] = p(t, &q, &v, i);
        m[i] = std::array::from_fn(|j| {
            (p(t, &q, &shifted(v, j, 1.0), i) - p(t, &q, &shifted(v, j, -1.0), i)) / 2.0
        });
        let dl_dq = (lag(t, &shifted(q, i, H), &v) - lag(t, &shifted(q, i, -H), &v)) / (2.0 * H);
        let dp_dt = (p(t + H, &q, &v, i) - p(t - H, &q, &v, i)) / (2.0 * H);
        let dp_dq_v: f64 = (0..N)
            .map(|j| {
                (p(t, &shifted(q, j, H), &v, i) - p(t, &shifted(q, j, -H), &v, i)) / (2.0 * H)
                    * v[j]
            })
            .sum();
        f[i] = forces[i] + dl_dq - dp_dq_v - dp_dt;
    }
    (m, f, mom)
}

/// Checks `sys` against `hand` at `SAMPLES` random cases, and `hand` against
/// finite differences of `lag`.
pub fn check_system<S, const N: usize, const K: usize>(
    seed: u64,
    sample: impl Fn(&mut SplitMix64) -> (S, f64, SVector<f64, N>, SVector<f64, N>, SVector<f64, K>),
    hand: impl Fn(&S, f64, &SVector<f64, N>, &SVector<f64, N>, &SVector<f64, K>) -> Hand<N>,
    lag: impl Fn(&S, f64, &[f64; N], &[f64; N]) -> f64,
) where
    S: System<N, K>,
{
    // Finite differences against hand: errors of ~1e-11 relative to |T| + |V|
    // (see `finite_differences`) plus ~1e-11 of the entry; 1e-7 of the entry
    // scale plus |T| + |V| (parameters are O(1) in SI units, so joules are
    // commensurate with the entries) leaves a wide margin, while a wrong term
    // in the hand equations is an O(1) error.
    const FD_TOL: f64 = 1e-7;
    let mut rng = SplitMix64(seed);
    for _ in 0..SAMPLES {
        let (sys, t, q, v, u) = sample(&mut rng);
        let h = hand(&sys, t, &q, &v, &u);

        let m = sys.mass_matrix(t, &q);
        for i in 0..N {
            for j in 0..N {
                close(m[(i, j)], h.m[i][j], TOL, &format!("M[{i}][{j}]"));
                assert_eq!(m[(i, j)], m[(j, i)], "M is symmetric");
            }
        }
        let f = sys.forcing(t, &q, &v, &u);
        for i in 0..N {
            close(f[i], h.f[i], TOL, &format!("f[{i}]"));
        }
        let (m2, f2) = sys.mass_matrix_and_forcing(t, &q, &v, &u);
        // The same values up to the rounding of additions grouped
        // differently (partial sums shared across M and f).
        for i in 0..N {
            for j in 0..N {
                close(m2[(i, j)], h.m[i][j], TOL, &format!("combined M[{i}][{j}]"));
            }
            close(f2[i], h.f[i], TOL, &format!("combined f[{i}]"));
        }
        close(sys.kinetic_energy(t, &q, &v), h.t, TOL, "T");
        close(sys.potential_energy(t, &q), h.v, TOL, "V");
        let gq = sys.generalized_forces(t, &q, &v, &u);
        let p = sys.momenta(t, &q, &v);
        for i in 0..N {
            close(gq[i], h.q[i], TOL, &format!("Q[{i}]"));
            close(p[i], h.p[i], TOL, &format!("p[{i}]"));
        }

        // q̈ = M⁻¹f. Each side's M and f are within TOL of their scales (just
        // checked), and each solve is backward stable (a perturbation of a few
        // eps·|M|); first-order perturbation then bounds the difference by
        // ‖M⁻¹‖ (2·TOL‖f scale‖ + (2·TOL‖M scale‖ + 1e-14‖M‖)‖q̈‖).
        let (mh, fh) = hand_m_f(&h);
        let minv = mh.try_inverse().expect("hand M is invertible");
        let ah = minv * fh;
        let a = sys
            .accelerations(t, &q, &v, &u)
            .expect("M is positive definite");
        let m_scale = SMatrix::<f64, N, N>::from_fn(|i, j| h.m[i][j].scale).norm();
        let f_scale = SVector::<f64, N>::from_fn(|i, _| h.f[i].scale).norm();
        let bound = minv.norm()
            * (2.0 * TOL * f_scale + (2.0 * TOL * m_scale + 1e-14 * mh.norm()) * ah.norm());
        let rel = (a - ah).norm() / bound;
        assert!(rel <= 1.0, "q̈: {a} vs hand-written {ah} (bound {bound:e})");

        // The hand equations against finite differences of the hand L.
        let arr = |x: &SVector<f64, N>| -> [f64; N] { std::array::from_fn(|i| x[i]) };
        let hq: [f64; N] = std::array::from_fn(|i| h.q[i].x);
        let (mf, ff, pf) =
            finite_differences(&|t, q, v| lag(&sys, t, q, v), hq, t, arr(&q), arr(&v));
        let energy = h.t.x.abs() + h.v.x.abs();
        let widen = |x: Val| x.widen(energy);
        for i in 0..N {
            for (j, (&fd, &want)) in mf[i].iter().zip(&h.m[i]).enumerate() {
                close(fd, widen(want), FD_TOL, &format!("FD M[{i}][{j}]"));
            }
            close(ff[i], widen(h.f[i]), FD_TOL, &format!("FD f[{i}]"));
            close(pf[i], widen(h.p[i]), FD_TOL, &format!("FD p[{i}]"));
        }
    }
}

/// A sample of a two-coordinate system without inputs: system, t, q, q̇, u.
pub type Case2<S> = (S, f64, SVector<f64, 2>, SVector<f64, 2>, SVector<f64, 0>);
/// A sample of a two-coordinate system with one input: system, t, q, q̇, u.
pub type Case2u<S> = (S, f64, SVector<f64, 2>, SVector<f64, 2>, SVector<f64, 1>);
