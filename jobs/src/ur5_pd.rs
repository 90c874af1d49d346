//! The UR5 of `lagrangian_models::robots` (declared from its URDF) under
//! gravity, driven from the zero pose to a target pose by a joint-space PD
//! controller, twice: plain PD, τ = Kp (q* − q) − Kd q̇, and PD with gravity
//! compensation, τ = Kp (q* − q) − Kd q̇ + g(q), g(q) read off the
//! generated model as −f(q, 0, 0).
//!
//! What the theory says, and `tests/urdf.rs` checks: with gravity
//! compensation, V = ½ q̇ᵀ M(q) q̇ + ½ eᵀ Kp e (e = q* − q) never increases
//! (V̇ = −q̇ᵀ Kd q̇ ≤ 0) and q → q*; plain PD settles where Kp (q* − q) =
//! g(q) instead, an offset that the example prints. Both runs are DOPRI5
//! over 10 s; the joint angles of both are plotted to
//! `DIR/ur5-pd.png` and `.svg` (default `out/`).
//!
//! Run with `cargo run --release --example ur5_pd -- --out DIR`.

use std::path::Path;

use lagrangian::nalgebra::SVector;
use lagrangian::runtime::Sample;
use lagrangian::runtime::input::Input;
use lagrangian::runtime::integrate::Solver;
use lagrangian::runtime::plot::{Figure, Panel, Series};
use lagrangian::runtime::trajectory::{Recorder, Row, Trajectory};
use lagrangian_models::robots::Ur5;

/// Joint-space vectors of the UR5.
pub type Joints = SVector<f64, 6>;

/// End of both runs (s).
pub const T_END: f64 = 10.0;
/// Output interval (s).
pub const OUTPUT_DT: f64 = 0.01;
/// Proportional gain per joint (N m / rad).
pub const KP: [f64; 6] = [400.0, 400.0, 200.0, 50.0, 50.0, 20.0];
/// Derivative gain per joint (N m s / rad).
pub const KD: [f64; 6] = [60.0, 60.0, 30.0, 6.0, 6.0, 2.0];
/// The target pose (rad), from the zero pose at rest.
pub const TARGET: [f64; 6] = [0.8, -1.2, 1.5, -0.6, 0.9, 0.3];

/// The error of the example's steps, as a sentence.
pub type Error = Box<dyn std::error::Error + Send + Sync>;

/// The gravity torques g(q) of the generated model: −f at rest, no torque.
pub fn gravity(robot: &Ur5, q: &Joints) -> Joints {
    -robot.forcing(0.0, q, &Joints::zeros(), &Joints::zeros())
}

/// A PD controller on the joints, with or without gravity compensation.
pub struct Pd<'a> {
    /// The robot whose g(q) is compensated.
    pub robot: &'a Ur5,
    /// Whether g(q) is added.
    pub compensate: bool,
}

impl Input<6, 6> for Pd<'_> {
    fn input(&self, _t: f64, q: &Joints, v: &Joints) -> Joints {
        let e = Joints::from(TARGET) - q;
        let tau = Joints::from(KP).component_mul(&e) - Joints::from(KD).component_mul(v);
        if self.compensate {
            tau + gravity(self.robot, q)
        } else {
            tau
        }
    }
}

/// V = ½ q̇ᵀ M q̇ + ½ eᵀ Kp e, the Lyapunov function of PD with gravity
/// compensation.
pub fn lyapunov(robot: &Ur5, q: &Joints, v: &Joints) -> f64 {
    let e = Joints::from(TARGET) - q;
    0.5 * (robot.mass_matrix(0.0, q) * v).dot(v) + 0.5 * Joints::from(KP).component_mul(&e).dot(&e)
}

/// One closed-loop run from the zero pose at rest.
pub fn simulate(robot: &Ur5, compensate: bool) -> Result<Trajectory<6, 6>, Error> {
    let pd = Pd { robot, compensate };
    let mut recorder = Recorder::new(robot, &pd);
    Solver::builder()
        .dopri5(1e-10, 1e-12)
        .t_span(0.0, T_END)
        .output_dt(OUTPUT_DT)
        .build()?
        .solve(
            robot,
            &pd,
            Joints::zeros(),
            Joints::zeros(),
            |s: &Sample<6>| recorder.record(s),
        )?;
    Ok(recorder.finish())
}

/// The figures the example prints.
pub struct Figures {
    /// Plain PD.
    pub plain: Trajectory<6, 6>,
    /// PD with gravity compensation.
    pub compensated: Trajectory<6, 6>,
    /// max |q* − q| at the end, with gravity compensation (rad).
    pub compensated_error: f64,
    /// max |q* − q| at the end, plain PD (rad).
    pub plain_error: f64,
    /// max |Kp (q* − q) − g(q)| at the end of the plain run (N m): zero
    /// where plain PD has settled.
    pub plain_balance: f64,
    /// The largest increase of V between samples, with compensation (J).
    pub lyapunov_rise: f64,
    /// V at the start (J).
    pub lyapunov_start: f64,
}

/// Runs both controllers.
pub fn run(robot: &Ur5) -> Result<Figures, Error> {
    let plain = simulate(robot, false)?;
    let compensated = simulate(robot, true)?;
    let last = |t: &Trajectory<6, 6>| *t.last().expect("a run has rows");
    let error = |r: &Row<6, 6>| (Joints::from(TARGET) - r.q).amax();
    let (p, c) = (last(&plain), last(&compensated));
    let balance =
        Joints::from(KP).component_mul(&(Joints::from(TARGET) - p.q)) - gravity(robot, &p.q);
    let v: Vec<f64> = compensated
        .rows
        .iter()
        .map(|r| lyapunov(robot, &r.q, &r.v))
        .collect();
    let rise = v
        .windows(2)
        .map(|w| w[1] - w[0])
        .fold(f64::NEG_INFINITY, f64::max);
    Ok(Figures {
        compensated_error: error(&c),
        plain_error: error(&p),
        plain_balance: balance.amax(),
        lyapunov_rise: rise,
        lyapunov_start: v[0],
        plain,
        compensated,
    })
}

/// Plots the six joint angles of both runs.
pub fn plot(f: &Figures, png: &Path, svg: &Path) -> Result<(), Error> {
    let mut figure =
        Figure::new("UR5 (from its URDF) under gravity: joint-space PD control").x_label("t [s]");
    for (j, name) in Ur5::COORDINATES.iter().enumerate() {
        figure = figure.panel(
            Panel::new(*name)
                .series(Series::new(
                    "PD",
                    f.plain.times(),
                    f.plain.column(|r: &Row<6, 6>| r.q[j]),
                ))
                .series(Series::new(
                    "PD + g(q)",
                    f.compensated.times(),
                    f.compensated.column(|r: &Row<6, 6>| r.q[j]),
                ))
                .y_label("q [rad]"),
        );
    }
    figure.save(png, svg)?;
    Ok(())
}
