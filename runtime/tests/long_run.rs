//! Long run: a simple pendulum (l = g, so ω = 1 rad/s; amplitude 1 rad,
//! period 6.70 s) over 10^5 periods, 6.7·10^5 s, at step h = 0.1 s
//! (67 steps a period) with both fixed-step order-4 methods.
//!
//! The symplectic Gauss–Legendre method keeps the energy error bounded: its
//! maximum over the last 10% of the run is no larger than over the first 10%
//! (a near-conserved modified energy; Hairer, Lubich & Wanner, Sect. IX.8).
//! RK4 at the same step is not symplectic: its energy decays steadily, so
//! the error over the last 10% is about ten times that over the first 10%
//! (linear drift over a 1:10 time ratio).
//!
//! Both tests stream samples once a second into running maxima, so memory
//! stays bounded. Step 0.1 keeps each test to a few seconds in the dev
//! profile (opt-level 1).

use lagrangian_runtime::integrate::{Method, Solver};
use lagrangian_runtime::test_systems::{Pendulum, ZeroInput};
use lagrangian_runtime::{Sample, integrate::Stats};
use nalgebra::SVector;

const PENDULUM: Pendulum = Pendulum {
    mass: 1.0,
    length: 1.0,
    gravity: 1.0,
};
const AMPLITUDE: f64 = 1.0;
const PERIODS: f64 = 1e5;
const DT: f64 = 0.1;

/// Max |E − E0| over the first and the last 10% of the run, and the stats.
fn energy_errors(method: Method) -> (f64, f64, Stats) {
    let t_end = PERIODS * PENDULUM.period(AMPLITUDE);
    let e0 = PENDULUM.energy(AMPLITUDE, 0.0);
    let (mut first, mut last) = (0.0f64, 0.0f64);
    let stats = Solver::builder()
        .method(method)
        .t_span(0.0, t_end)
        .output_dt(1.0)
        .max_steps(20_000_000)
        .build()
        .unwrap()
        .solve(
            &PENDULUM,
            &ZeroInput,
            SVector::<f64, 1>::new(AMPLITUDE),
            SVector::<f64, 1>::new(0.0),
            |s: &Sample<1>| {
                let err = (PENDULUM.energy(s.q[0], s.v[0]) - e0).abs();
                if s.t <= 0.1 * t_end {
                    first = first.max(err);
                } else if s.t >= 0.9 * t_end {
                    last = last.max(err);
                }
                Ok::<(), std::convert::Infallible>(())
            },
        )
        .unwrap();
    (first, last, stats)
}

#[test]
fn gauss_legendre_energy_error_stays_bounded() {
    let (first, last, stats) = energy_errors(Method::GaussLegendre { dt: DT });
    println!(
        "Gauss-Legendre: max |dE| first 10% {first:.3e}, last 10% {last:.3e}, ratio {:.3}; {stats:?}",
        last / first
    );
    // Bounded: the last tenth is no worse than the first (10% slack for the
    // sampling of an oscillating error), and small in absolute terms.
    assert!(
        last <= 1.1 * first,
        "energy error grew: {first:e} -> {last:e}"
    );
    assert!(last < 1e-6, "energy error {last:e}");
}

#[test]
fn rk4_energy_error_drifts() {
    let (first, last, stats) = energy_errors(Method::Rk4 { dt: DT });
    println!(
        "RK4: max |dE| first 10% {first:.3e}, last 10% {last:.3e}, ratio {:.3}; {stats:?}",
        last / first
    );
    // Linear drift: the ratio is ~10 (the time ratio); require > 5.
    assert!(
        last > 5.0 * first,
        "RK4 energy error did not grow: {first:e} -> {last:e}"
    );
}
