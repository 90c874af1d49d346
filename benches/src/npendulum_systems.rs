//! The generated N-link pendulums (`lagrangian_models::n_pendulum`, also
//! what `tests/n_pendulum.rs` checks) for N = 2, 3, 5, 10, 20, and the fixed parameters
//! and states they are evaluated at, shared by `benches/npendulum.rs` and the
//! `instructions` binary.

use lagrangian::nalgebra::SVector;

use crate::npendulum_closed::ClosedPendulum;

pub use lagrangian_models::n_pendulum::{Pendulum2, Pendulum3, Pendulum5, Pendulum10, Pendulum20};

/// The closed-form baseline's parameters, for the generated system.
macro_rules! from_closed {
    ($($name:ident: $n:literal),*) => {$(
        impl From<ClosedPendulum<$n>> for $name {
            fn from(p: ClosedPendulum<$n>) -> Self {
                $name { m: p.m, l: p.l, g: p.g }
            }
        }
    )*};
}

from_closed!(Pendulum2: 2, Pendulum3: 3, Pendulum5: 5, Pendulum10: 10, Pendulum20: 20);

/// SplitMix64, a small deterministic generator of uniform `f64`s.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

/// One pendulum state: angles θ and angular velocities θ̇.
pub type State<const N: usize> = (SVector<f64, N>, SVector<f64, N>);

/// Parameters and `states` states in the ranges of the anchors' `test_state`:
/// m ∈ [0.5, 2], l ∈ [0.5, 1.5], g = 9.81, θ ∈ [−π, π], θ̇ ∈ [−2, 2].
/// Deterministic: the same `N` and `states` always give the same values.
pub fn setup<const N: usize>(states: usize) -> (ClosedPendulum<N>, Vec<State<N>>) {
    let mut rng = SplitMix64(0x5EED + N as u64);
    let params = ClosedPendulum {
        m: std::array::from_fn(|_| rng.uniform(0.5, 2.0)),
        l: std::array::from_fn(|_| rng.uniform(0.5, 1.5)),
        g: 9.81,
    };
    let pi = std::f64::consts::PI;
    let states = (0..states)
        .map(|_| {
            (
                SVector::from_fn(|_, _| rng.uniform(-pi, pi)),
                SVector::from_fn(|_, _| rng.uniform(-2.0, 2.0)),
            )
        })
        .collect();
    (params, states)
}
