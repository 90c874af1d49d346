//! The planar N-link pendulum of point masses, declared once with the indexed
//! syntax for N = 2, 3, 5, 10 and 20: what `tests/n_pendulum.rs` checks
//! against the closed form and `benches/` measures against SymPy, CasADi and
//! a hand-written baseline.

use lagrangian::lagrangian;

/// Stamps out one N-link pendulum: N is a compile-time constant, so each N
/// is its own struct.
#[rustfmt::skip] // rustfmt re-indents an attribute inside a macro on every run.
macro_rules! n_pendulum {
    ($name:ident, $n:literal) => {
        /// A planar pendulum of
        #[doc = stringify!($n)]
        /// point masses `m[i]` on massless rods `l[i]`, angles `theta[i]`
        /// from the downward vertical, gravity `g`.
        #[lagrangian(
            const N = $n,
            coordinates(theta[N]),
            // The bobs, each hanging from the one before it.
            let p = scan(0..N, [0.0, 0.0, 0.0], |prev, i| {
                prev + l[i] * [theta[i].sin(), -theta[i].cos(), 0.0]
            }),
            kinetic = sum(0..N, |i| 0.5 * m[i] * dt(p[i]).norm_squared()),
            potential = sum(0..N, |i| m[i] * g * p[i][1]),
        )]
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct $name {
            /// Bob masses (kg).
            pub m: [f64; $n],
            /// Rod lengths (m).
            pub l: [f64; $n],
            /// Gravitational acceleration (m/s²).
            pub g: f64,
        }
    };
}

n_pendulum!(Pendulum2, 2);
n_pendulum!(Pendulum3, 3);
n_pendulum!(Pendulum5, 5);
n_pendulum!(Pendulum10, 10);
n_pendulum!(Pendulum20, 20);
