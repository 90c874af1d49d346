//! The quadrotor of `lagrangian_models::quadrotor` with its tethered load:
//! a hover, then a move, under a simple cascaded PD feedback, plotted.
//!
//! From rest at the origin, level, load hanging, the quadrotor hovers for
//! `MOVE_START` s, then follows a smooth-step reference (10τ³ − 15τ⁴ + 6τ⁵,
//! τ = (t − start) / `MOVE_TIME`) to `TARGET`, and holds it until `T_END`.
//! The controller ignores the load except for its weight:
//! a = r̈_ref + kp (r_ref − p) + kd (ṙ_ref − ṗ) (kp = 4 s⁻², kd = 4 s⁻¹),
//! total thrust (m + m_load)(g + a_z) / (cos θ cos φ), pitch and roll set
//! points atan(a_x / (g + a_z)) and −atan(a_y / (g + a_z)) (yaw 0), each
//! angle held by a PD (100 s⁻², 20 s⁻¹) times its moment of inertia, and
//! the thrusts from [`Quadrotor::allocate`]. Integrated with DOPRI5.
//!
//! Checked along the run (`tests/three_d_examples.rs`):
//! - the total linear momentum (from the state, by hand) changes by the net
//!   external impulse ∫ ((Σ fᵢ) R e_z − (m + m_load) g e_z) dt, the thrust
//!   direction from nalgebra and the integral by Simpson's rule over the
//!   output samples;
//! - the energy balance E − E0 = W, the work of the thrusts and the yaw
//!   moment that the runtime integrates with the state.
//!
//! Plots the position, the attitude, the tether angles and the thrusts to
//! `DIR/quadrotor.png` and `.svg` (default `out/`).

use std::path::Path;

use lagrangian::nalgebra::{SVector, Vector3, Vector4};
use lagrangian::runtime::Sample;
use lagrangian::runtime::integrate::{Solver, Stats};
use lagrangian::runtime::plot::{Figure, Panel, Series};
use lagrangian_models::quadrotor::Quadrotor;

/// The error of the example's steps, as a sentence.
pub type Error = Box<dyn std::error::Error + Send + Sync>;

/// Where the move goes (m).
pub const TARGET: [f64; 3] = [2.0, 1.0, 0.5];
/// When the move starts (s): hovering before.
pub const MOVE_START: f64 = 1.0;
/// How long the reference takes (s).
pub const MOVE_TIME: f64 = 4.0;
/// End of the run (s).
pub const T_END: f64 = 12.0;
/// Output interval (s); an even number of intervals for Simpson's rule.
pub const OUTPUT_DT: f64 = 1e-3;
/// DOPRI5 relative tolerance (absolute 1e-2 of it).
pub const RTOL: f64 = 1e-10;

/// The smooth step s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ and its first two derivatives
/// in t, for the move.
fn reference(t: f64) -> [Vector3<f64>; 3] {
    let target = Vector3::from(TARGET);
    let tau = ((t - MOVE_START) / MOVE_TIME).clamp(0.0, 1.0);
    let inside = t > MOVE_START && t < MOVE_START + MOVE_TIME;
    let s = tau.powi(3) * (10.0 - 15.0 * tau + 6.0 * tau * tau);
    let (ds, dds) = if inside {
        (
            30.0 * tau * tau * (1.0 - tau).powi(2) / MOVE_TIME,
            60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau) / (MOVE_TIME * MOVE_TIME),
        )
    } else {
        (0.0, 0.0)
    };
    [target * s, target * ds, target * dds]
}

/// The controller: the thrusts at (t, q, q̇).
pub fn thrusts(s: &Quadrotor, t: f64, q: &SVector<f64, 8>, v: &SVector<f64, 8>) -> Vector4<f64> {
    let (kp, kd, ka, kr) = (4.0, 4.0, 100.0, 20.0);
    let [r, dr, ddr] = reference(t);
    let p = Vector3::new(q[0], q[1], q[2]);
    let dp = Vector3::new(v[0], v[1], v[2]);
    let a = ddr + kp * (r - p) + kd * (dr - dp);
    let lift = s.g + a[2];
    let total = (s.m + s.m_load) * lift / (q[4].cos() * q[5].cos());
    let (theta_set, phi_set) = ((a[0] / lift).atan(), -(a[1] / lift).atan());
    let torque = Vector3::new(
        s.ixx * (ka * (phi_set - q[5]) - kr * v[5]),
        s.iyy * (ka * (theta_set - q[4]) - kr * v[4]),
        s.izz * (ka * (0.0 - q[3]) - kr * v[3]),
    );
    s.allocate(total, torque)
}

/// The run and what it kept.
#[derive(Debug, Clone)]
pub struct Move {
    /// Every output sample.
    pub samples: Vec<Sample<8>>,
    /// The thrusts at each sample.
    pub thrusts: Vec<Vector4<f64>>,
    /// Largest |P(t) − P(0) − impulse(0, t)| over the samples at even
    /// indices (where Simpson's rule applies), N s.
    pub momentum_error: f64,
    /// Largest |P(t) − P(0)| (N s), the scale of the momentum check.
    pub momentum_change: f64,
    /// Largest |E − E0 − W| (J).
    pub energy_balance: f64,
    /// Largest |E − E0| (J), the scale of the balance.
    pub energy_change: f64,
    /// Distance from the target at `T_END` (m).
    pub final_miss: f64,
    /// Largest tether angle from the vertical (rad).
    pub max_swing: f64,
    /// Smallest and largest single thrust (N).
    pub thrust_range: (f64, f64),
    /// Solver statistics.
    pub stats: Stats,
}

/// Hovers, moves, holds; returns the samples and the checks.
pub fn run(s: &Quadrotor) -> Result<Move, Error> {
    let solver = Solver::builder()
        .dopri5(RTOL, RTOL * 1e-2)
        .t_span(0.0, T_END)
        .output_dt(OUTPUT_DT)
        .build()?;
    let input = |t: f64, q: &SVector<f64, 8>, v: &SVector<f64, 8>| thrusts(s, t, q, v);
    let mut samples = Vec::new();
    let z = SVector::<f64, 8>::zeros();
    let stats = solver.solve(s, &input, z, z, |x: &Sample<8>| {
        samples.push(*x);
        Ok::<(), std::convert::Infallible>(())
    })?;
    let thrusts: Vec<Vector4<f64>> = samples.iter().map(|x| input(x.t, &x.q, &x.v)).collect();
    let weight = Vector3::new(0.0, 0.0, (s.m + s.m_load) * s.g);
    let force: Vec<Vector3<f64>> = samples
        .iter()
        .zip(&thrusts)
        .map(|(x, u)| Quadrotor::thrust_force(&x.q, u) - weight)
        .collect();
    let p0 = s.linear_momentum(&z, &z);
    let e0 = s.energy(&z, &z);
    let (mut momentum_error, mut momentum_change) = (0.0_f64, 0.0_f64);
    let (mut energy_balance, mut energy_change) = (0.0_f64, 0.0_f64);
    let mut impulse = Vector3::zeros();
    for (k, x) in samples.iter().enumerate() {
        // Composite Simpson over each pair of intervals [k − 2, k].
        if k >= 2 && k % 2 == 0 {
            let h = samples[k].t - samples[k - 2].t;
            impulse += h / 6.0 * (force[k - 2] + 4.0 * force[k - 1] + force[k]);
            let dp = s.linear_momentum(&x.q, &x.v) - p0;
            momentum_change = momentum_change.max(dp.norm());
            momentum_error = momentum_error.max((dp - impulse).norm());
        }
        let de = s.energy(&x.q, &x.v) - e0;
        energy_change = energy_change.max(de.abs());
        energy_balance = energy_balance.max((de - x.work).abs());
    }
    let last = samples.last().ok_or("no samples")?;
    let final_miss = (Vector3::new(last.q[0], last.q[1], last.q[2]) - Vector3::from(TARGET)).norm();
    let max_swing = samples
        .iter()
        .map(|x| (x.q[6].cos() * x.q[7].cos()).clamp(-1.0, 1.0).acos())
        .fold(0.0, f64::max);
    let thrust_range = thrusts
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |r, u| {
            (r.0.min(u.min()), r.1.max(u.max()))
        });
    Ok(Move {
        samples,
        thrusts,
        momentum_error,
        momentum_change,
        energy_balance,
        energy_change,
        final_miss,
        max_swing,
        thrust_range,
        stats,
    })
}

/// Plots position, attitude, tether angles and thrusts.
pub fn plot(m: &Move, png: &Path, svg: &Path) -> Result<(), Error> {
    let t: Vec<f64> = m.samples.iter().map(|x| x.t).collect();
    let q = |i: usize| m.samples.iter().map(|x| x.q[i]).collect::<Vec<_>>();
    let f = |i: usize| m.thrusts.iter().map(|u| u[i]).collect::<Vec<_>>();
    let panel = |title: &str, label: &str, names: &[&str], columns: Vec<Vec<f64>>| {
        names
            .iter()
            .zip(columns)
            .fold(Panel::new(title).y_label(label), |p, (n, c)| {
                p.series(Series::new(*n, t.clone(), c))
            })
    };
    Figure::new("Quadrotor with a tethered load: hover, then a move")
        .x_label("t [s]")
        .panel(panel(
            "Position",
            "[m]",
            &["x", "y", "z"],
            vec![q(0), q(1), q(2)],
        ))
        .panel(panel(
            "Attitude (Z-Y-X)",
            "[rad]",
            &["yaw ψ", "pitch θ", "roll φ"],
            vec![q(3), q(4), q(5)],
        ))
        .panel(panel("Tether", "[rad]", &["α", "β"], vec![q(6), q(7)]))
        .panel(panel(
            "Thrusts",
            "[N]",
            &["f1", "f2", "f3", "f4"],
            vec![f(0), f(1), f(2), f(3)],
        ))
        .save(png, svg)?;
    Ok(())
}
