//! A double pendulum of two point masses on massless rods: chaotic at large
//! amplitude, and conservative, so the energy E = T + V is a check of the
//! integration. Integrates 100 s from θ1 = 2.0, θ2 = 2.5 rad at rest with
//! DOPRI5 at tight tolerance and with Gauss–Legendre (implicit, symplectic:
//! its energy error stays bounded instead of drifting), and reports the
//! energy kept, max |E − E0| over the output samples.
//!
//! `examples/double_pendulum.rs` prints it: `cargo run --release --example double_pendulum`.

use lagrangian::lagrangian;
use lagrangian::nalgebra::{SVector, Vector2};
use lagrangian::runtime::integrate::Stats;

/// Point masses m1 at the end of rod l1 and m2 at the end of rod l2, angles
/// from the downward vertical.
#[lagrangian(
    coordinates(theta1, theta2),
    let p1 = [l1 * theta1.sin(), -l1 * theta1.cos()],
    let p2 = [l1 * theta1.sin() + l2 * theta2.sin(), -l1 * theta1.cos() - l2 * theta2.cos()],
    kinetic = 0.5 * m1 * dt(p1).norm_squared() + 0.5 * m2 * dt(p2).norm_squared(),
    potential = g * (m1 * p1[1] + m2 * p2[1]),
)]
#[derive(Debug, Clone, Copy)]
pub struct DoublePendulum {
    /// Inner mass (kg).
    pub m1: f64,
    /// Outer mass (kg).
    pub m2: f64,
    /// Inner rod length (m).
    pub l1: f64,
    /// Outer rod length (m).
    pub l2: f64,
    /// Gravity (m/s²).
    pub g: f64,
}

impl Default for DoublePendulum {
    fn default() -> Self {
        Self {
            m1: 1.0,
            m2: 1.0,
            l1: 1.0,
            l2: 1.0,
            g: 9.81,
        }
    }
}

/// The chaotic initial angles (rad), at rest.
pub const INITIAL: [f64; 2] = [2.0, 2.5];
/// Length of the runs (s).
pub const T_END: f64 = 100.0;

/// What one run kept.
#[derive(Debug, Clone, Copy)]
pub struct EnergyKept {
    /// max |E − E0| over the output samples (J).
    pub max_error: f64,
    /// |E0| (J), the scale.
    pub e0: f64,
    /// Final angles (rad).
    pub final_q: Vector2<f64>,
    /// Solver statistics.
    pub stats: Stats,
}

/// Integrates the default double pendulum from [`INITIAL`] to `t_end` with
/// `solver` (built here with that span and output every 0.01 s).
pub fn energy_kept(
    builder: lagrangian::runtime::integrate::SolverBuilder,
    t_end: f64,
) -> Result<EnergyKept, lagrangian::runtime::integrate::SimError> {
    let s = DoublePendulum::default();
    let solver = builder.t_span(0.0, t_end).output_dt(0.01).build()?;
    let no_input = |_: f64, _: &Vector2<f64>, _: &Vector2<f64>| SVector::<f64, 0>::zeros();
    let q0 = Vector2::from(INITIAL);
    let energy = |q: &Vector2<f64>, v: &Vector2<f64>| {
        s.kinetic_energy(0.0, q, v) + s.potential_energy(0.0, q)
    };
    let e0 = energy(&q0, &Vector2::zeros());
    let mut max_error = 0.0_f64;
    let mut final_q = q0;
    let stats = solver.solve(
        &s,
        &no_input,
        q0,
        Vector2::zeros(),
        |x: &lagrangian::runtime::Sample<2>| {
            max_error = max_error.max((energy(&x.q, &x.v) - e0).abs());
            final_q = x.q;
            Ok::<(), std::convert::Infallible>(())
        },
    )?;
    Ok(EnergyKept {
        max_error,
        e0: e0.abs(),
        final_q,
        stats,
    })
}
