//! A planar N-link pendulum of point masses, declared in a few lines with the
//! indexed syntax: `const N`, `coordinates(theta[N])`, array parameters,
//! `scan` for the chain of bob positions and `sum` for the energies.
//! Angles are absolute, from the downward vertical; gravity pulls along −y.
//!
//! The chain is released from rest, bent into an arc, and integrated for
//! 5 s; the table shows the first and last angles and the drift of the total
//! energy T + V, which the conservative system must keep.
//!
//! Run with `cargo run --release --example n_pendulum`.

use lagrangian::lagrangian;
use lagrangian::nalgebra::SVector;
use lagrangian::runtime::integrate::Solver;

/// Number of links.
const N: usize = 5;

/// An N-link pendulum: bob `i` of mass `m[i]` hangs from bob `i − 1` (the
/// pivot for `i = 0`) on a massless rod of length `l[i]`.
#[lagrangian(
    const N = 5,
    coordinates(theta[N]),
    // p[i] = p[i - 1] + l[i] (sin θ_i, −cos θ_i, 0), starting at the pivot.
    let p = scan(0..N, [0.0, 0.0, 0.0], |prev, i| {
        prev + l[i] * [theta[i].sin(), -theta[i].cos(), 0.0]
    }),
    kinetic = sum(0..N, |i| 0.5 * m[i] * dt(p[i]).norm_squared()),
    potential = sum(0..N, |i| m[i] * g * p[i][1]),
)]
#[derive(Debug, Clone, Copy)]
pub struct NPendulum {
    /// Bob masses (kg).
    pub m: [f64; N],
    /// Rod lengths (m).
    pub l: [f64; N],
    /// Gravity (m/s²).
    pub g: f64,
}

fn main() {
    let sys = NPendulum {
        m: [1.0, 0.8, 0.6, 0.4, 0.2],
        l: [0.5, 0.4, 0.3, 0.3, 0.2],
        g: 9.81,
    };
    println!("coordinates: {:?}", NPendulum::COORDINATES);
    let no_input = |_: f64, _: &SVector<f64, N>, _: &SVector<f64, N>| SVector::<f64, 0>::zeros();
    let q0 = SVector::<f64, N>::from_fn(|i, _| 0.3 * (i + 1) as f64);
    let v0 = SVector::<f64, N>::zeros();
    let energy = |q: &SVector<f64, N>, v: &SVector<f64, N>| {
        sys.kinetic_energy(0.0, q, v) + sys.potential_energy(0.0, q)
    };
    let e0 = energy(&q0, &v0);
    let solver = Solver::builder()
        .dopri5(1e-10, 1e-12)
        .t_span(0.0, 5.0)
        .output_dt(0.5)
        .build()
        .unwrap();
    let (samples, stats) = solver.solve_collect(&sys, &no_input, q0, v0).unwrap();
    println!("   t (s)  θ[0] (rad)  θ[{}] (rad)  ΔE (J)", N - 1);
    for s in &samples {
        println!(
            "{:8.2} {:11.5} {:11.5} {:10.2e}",
            s.t,
            s.q[0],
            s.q[N - 1],
            energy(&s.q, &s.v) - e0
        );
    }
    println!("{} steps, {} rejected", stats.steps, stats.rejected_steps);
}
