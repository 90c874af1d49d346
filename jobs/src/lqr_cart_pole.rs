//! The cart-pole balanced upright by LQR from a 0.3 rad tilt.
//!
//! The generated `CartPole` of `lagrangian-models` (declared with
//! `jacobians`) is linearized about the upright equilibrium x = 0, θ = π with
//! its symbolic Jacobians, the Riccati equation is solved for the weights
//! Q = diag(1, 10, 1, 1) on (x, θ − π, ẋ, θ̇) and R = 1 on the force, and the
//! [`Lqr`] feedback, an `Input`, drives the nonlinear model with DOPRI5 from
//! θ = π − 0.3 at rest. Prints the design (gain, Riccati residual, closed-loop
//! eigenvalues) and the settling figures: when the pole stays within 2 % of
//! the tilt and the cart within 1 cm of its start, the peak force, the cart's
//! travel and the state at the end. `tests/lqr_examples.rs` checks them;
//! `examples/lqr_cart_pole.rs` prints them.
//!
//! Run with `cargo run --release --example lqr_cart_pole`.

use std::f64::consts::PI;

use lagrangian::nalgebra::{Complex, DMatrix, DVector, SVector, Vector1, Vector2};
use lagrangian::runtime::Sample;
use lagrangian::runtime::input::Input;
use lagrangian::runtime::integrate::{Solver, Stats};
use lagrangian::runtime::lqr::Lqr;
use lagrangian_models::cart_pole::CartPole;

/// Initial tilt from upright (rad).
pub const TILT: f64 = 0.3;
/// End of the run (s).
pub const T_END: f64 = 15.0;
/// The pole has settled once |θ − π| stays within this fraction of the tilt.
pub const ANGLE_BAND: f64 = 0.02;
/// The cart has settled once |x| stays within this (m).
pub const CART_BAND: f64 = 0.01;
/// Output interval (s).
pub const OUTPUT_DT: f64 = 0.001;

/// The design and the settling figures of the run.
#[derive(Debug, Clone)]
pub struct Figures {
    /// K on (x, θ − π, ẋ, θ̇).
    pub gain: [f64; 4],
    /// Relative Riccati residual of the design.
    pub residual: f64,
    /// Eigenvalues of A − B K.
    pub eigenvalues: Vec<Complex<f64>>,
    /// Last time |θ − π| exceeded `ANGLE_BAND · TILT` (s).
    pub angle_settling: f64,
    /// Last time |x| exceeded `CART_BAND` (s).
    pub cart_settling: f64,
    /// Largest |θ − π| over the run (rad).
    pub max_lean: f64,
    /// Largest |x| over the run (m).
    pub max_travel: f64,
    /// Largest |force| over the run (N), and when.
    pub peak_force: (f64, f64),
    /// (x, θ − π, ẋ, θ̇) at `T_END`.
    pub end: [f64; 4],
    /// The integrator's statistics.
    pub stats: Stats,
}

/// The upright equilibrium.
pub fn upright() -> Vector2<f64> {
    Vector2::new(0.0, PI)
}

/// The LQR design about upright.
pub fn design(system: &CartPole) -> Result<Lqr<2, 1>, lagrangian::runtime::lqr::LqrError> {
    let q = DMatrix::from_diagonal(&DVector::from_vec(vec![1.0, 10.0, 1.0, 1.0]));
    Lqr::design(
        system,
        0.0,
        upright(),
        Vector2::zeros(),
        Vector1::zeros(),
        &q,
        &DMatrix::identity(1, 1),
    )
}

/// Designs, runs from the tilt and measures.
pub fn run(system: &CartPole) -> Result<Figures, Box<dyn std::error::Error + Send + Sync>> {
    let lqr = design(system)?;
    let care = lqr.care();
    let mut samples: Vec<Sample<2>> = Vec::new();
    let stats = Solver::builder()
        .dopri5(1e-10, 1e-12)
        .t_span(0.0, T_END)
        .output_dt(OUTPUT_DT)
        .build()?
        .solve(
            system,
            &lqr,
            Vector2::new(0.0, PI - TILT),
            SVector::zeros(),
            |s: &Sample<2>| {
                samples.push(*s);
                Ok::<(), std::convert::Infallible>(())
            },
        )?;
    let lean = |s: &Sample<2>| (s.q[1] - PI).abs();
    let last_outside = |outside: &dyn Fn(&Sample<2>) -> bool| {
        samples
            .iter()
            .rev()
            .find(|s| outside(s))
            .map_or(0.0, |s| s.t)
    };
    let mut peak_force = (0.0, 0.0);
    for s in &samples {
        let f = lqr.input(s.t, &s.q, &s.v)[0].abs();
        if f > peak_force.0 {
            peak_force = (f, s.t);
        }
    }
    let end = samples.last().ok_or("the run produced no samples")?;
    Ok(Figures {
        gain: [0, 1, 2, 3].map(|j| care.gain[(0, j)]),
        residual: care.residual,
        eigenvalues: care.closed_loop_eigenvalues.clone(),
        angle_settling: last_outside(&|s| lean(s) > ANGLE_BAND * TILT),
        cart_settling: last_outside(&|s| s.q[0].abs() > CART_BAND),
        max_lean: samples.iter().map(lean).fold(0.0, f64::max),
        max_travel: samples.iter().map(|s| s.q[0].abs()).fold(0.0, f64::max),
        peak_force,
        end: [end.q[0], end.q[1] - PI, end.v[0], end.v[1]],
        stats,
    })
}
