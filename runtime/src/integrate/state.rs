//! The first-order state y = (q, q̇, W) that the integrators advance.
//!
//! Const-generic arithmetic such as `2 * N + 1` is not available on stable
//! Rust, so the state is a small `Copy` struct with the three parts side by
//! side; its operators work on stack values and never allocate.

use std::ops::{Add, AddAssign, Mul, Sub};

use nalgebra::SVector;

/// A state (q, q̇, W), or a time derivative (q̇, q̈, P) of one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct State<const N: usize> {
    /// Coordinates q (or their rates q̇).
    pub q: SVector<f64, N>,
    /// Velocities q̇ (or accelerations q̈).
    pub v: SVector<f64, N>,
    /// Work W = ∫ Q·q̇ dt (or the power P = Q·q̇).
    pub w: f64,
}

impl<const N: usize> State<N> {
    /// Whether every component is finite: Σ (x − x) = 0, which holds
    /// exactly when no component is infinite or NaN (x − x is +0 for a
    /// finite x and NaN otherwise). One comparison: `is_finite` per
    /// component compiles to a bit test apiece.
    #[inline]
    pub fn is_finite(&self) -> bool {
        let mut zero = zero_if_finite(self.w);
        for i in 0..N {
            zero += zero_if_finite(self.q[i]) + zero_if_finite(self.v[i]);
        }
        zero == 0.0
    }

    /// y + h·(a₀k₀ + a₁k₁ + …), component by component with the sum taken
    /// left to right: the same bits as the operator expression
    /// `y + h * (a0 * k0 + a1 * k1 + …)`, without its temporaries.
    #[inline(always)]
    pub fn combine<const K: usize>(&self, h: f64, a: &[f64; K], k: [&State<N>; K]) -> State<N> {
        State {
            w: mix(self.w, h, a, |j| k[j].w),
            ..self.combine_stage(h, a, k)
        }
    }

    /// [`State::combine`] for a stage state of an explicit method: q and q̇
    /// combined, W left at `self`'s. The right-hand side does not read W, so
    /// the stages' W would only be computed to be dropped; the step's W comes
    /// from the stage derivatives (their powers Q·q̇) in the final
    /// combination.
    #[inline(always)]
    pub fn combine_stage<const K: usize>(
        &self,
        h: f64,
        a: &[f64; K],
        k: [&State<N>; K],
    ) -> State<N> {
        State {
            q: SVector::from_fn(|i, _| mix(self.q[i], h, a, |j| k[j].q[i])),
            v: SVector::from_fn(|i, _| mix(self.v[i], h, a, |j| k[j].v[i])),
            w: self.w,
        }
    }

    /// q then q̇, as carried by errors.
    pub fn state_vec(&self) -> Vec<f64> {
        self.q.iter().chain(self.v.iter()).copied().collect()
    }

    /// All 2N+1 components, q then q̇ then W.
    pub fn components(&self) -> impl Iterator<Item = f64> + '_ {
        self.q
            .iter()
            .chain(self.v.iter())
            .copied()
            .chain(std::iter::once(self.w))
    }
}

/// y + h·(a₀k₀ + a₁k₁ + …) for one component, the sum left to right.
#[inline(always)]
fn mix<const K: usize>(y: f64, h: f64, a: &[f64; K], k: impl Fn(usize) -> f64) -> f64 {
    let mut s = a[0] * k(0);
    for (j, &aj) in a.iter().enumerate().skip(1) {
        s += aj * k(j);
    }
    y + h * s
}

impl<const N: usize> Add for State<N> {
    type Output = Self;
    fn add(self, rhs: Self) -> Self {
        State {
            q: self.q + rhs.q,
            v: self.v + rhs.v,
            w: self.w + rhs.w,
        }
    }
}

impl<const N: usize> Sub for State<N> {
    type Output = Self;
    fn sub(self, rhs: Self) -> Self {
        State {
            q: self.q - rhs.q,
            v: self.v - rhs.v,
            w: self.w - rhs.w,
        }
    }
}

impl<const N: usize> Mul<State<N>> for f64 {
    type Output = State<N>;
    fn mul(self, rhs: State<N>) -> State<N> {
        State {
            q: rhs.q * self,
            v: rhs.v * self,
            w: rhs.w * self,
        }
    }
}

impl<const N: usize> AddAssign for State<N> {
    fn add_assign(&mut self, rhs: Self) {
        self.q += rhs.q;
        self.v += rhs.v;
        self.w += rhs.w;
    }
}

/// x − x: +0 for a finite x, NaN for an infinite or NaN one, so a sum of
/// these is 0 exactly when every term's x is finite (one comparison for a
/// whole state, where `is_finite` per component is a bit test apiece).
#[inline(always)]
#[allow(clippy::eq_op)]
pub(crate) fn zero_if_finite(x: f64) -> f64 {
    x - x
}

/// The next representable `f64` above `x` (finite `x`); `f64::next_up` needs
/// Rust 1.86 and the workspace supports 1.85.
pub(crate) fn next_up(x: f64) -> f64 {
    if x.is_nan() || x == f64::INFINITY {
        return x;
    }
    if x == 0.0 {
        return f64::from_bits(1);
    }
    let bits = x.to_bits();
    if x > 0.0 {
        f64::from_bits(bits + 1)
    } else {
        f64::from_bits(bits - 1)
    }
}

/// The next representable `f64` below `x` (finite `x`).
pub(crate) fn next_down(x: f64) -> f64 {
    -next_up(-x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn next_up_and_down_are_one_ulp_away() {
        for x in [1.0, -1.0, 0.0, 1.234e5, -3.5e-300] {
            let up = next_up(x);
            let down = next_down(x);
            assert!(up > x && down < x, "{x}");
            assert_eq!(next_down(up), x);
            assert_eq!(next_up(down), x);
        }
        assert_eq!(next_up(1.0) - 1.0, f64::EPSILON);
    }
}
