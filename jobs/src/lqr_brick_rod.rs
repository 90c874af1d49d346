//! The brick-rod with LQR feedback added to the bang-coast-bang feed-forward
//! to damp the residual swing, plotted against the open-loop profile.
//!
//! The feed-forward is the main job's default bang-coast-bang (0.25 N per
//! thruster, a 1 s burn that is not a whole number of swing periods, the
//! coast that moves the centre of mass 2 m, from t = 0.5 s), which leaves
//! the rods swinging once it ends. The feedback is an [`Lqr`] designed on the
//! generated `BrickRods` linearized at rest (symbolic Jacobians), with
//! Q = diag(10, 10, 10, 1, 1, 1) on (x, θ1, θ2, ẋ, θ̇1, θ̇2) and R = I on
//! the two thrusts; it acts on the error from the rigid-body reference of
//! the profile (the brick following the profile's rigid acceleration
//! 2 f / (mb + 2 mr), rods hanging), so u = u_ff(t) − K (x − x_ref(t)).
//! Both runs are integrated with DOPRI5 over 20 s; the example prints the
//! residual swing of each (the largest |θ1|, |θ2| from `SETTLE` = 3 s after
//! the end of the second burn to 20 s: the open-loop rods keep their swing,
//! the feedback has had 3 s to damp it), their ratio, the largest swing
//! from the end of the burn on, the design's Riccati
//! residual and closed-loop eigenvalues, the peak feedback thrust and the
//! final brick position, and plots x, θ1, θ2 and the thrusts of both runs to
//! `DIR/lqr-brick-rod.png` and `.svg` (default `out/`).
//! `tests/lqr_examples.rs` checks the figures.
//!
//! Run with `cargo run --release --example lqr_brick_rod -- --out DIR`.

use std::path::Path;

use crate::brick_rod::{
    DEFAULT_BANG_BURN, DEFAULT_DISTANCE, DEFAULT_START, DEFAULT_THRUST, coast_for_distance,
};
use lagrangian::nalgebra::{Complex, DMatrix, DVector, SVector, Vector2, Vector3};
use lagrangian::runtime::Sample;
use lagrangian::runtime::input::{BangCoastBang, Input};
use lagrangian::runtime::integrate::Solver;
use lagrangian::runtime::lqr::Lqr;
use lagrangian::runtime::plot::{Figure, Panel, Series};
use lagrangian::runtime::trajectory::{Recorder, Trajectory};
use lagrangian_models::brick_rod::{BrickRodParams, BrickRods};

/// End of both runs (s).
pub const T_END: f64 = 20.0;
/// Output interval (s).
pub const OUTPUT_DT: f64 = 0.01;
/// The residual swing is measured from this long after the profile ends (s).
pub const SETTLE: f64 = 3.0;

/// The error of the example's steps, as a sentence.
pub type Error = Box<dyn std::error::Error + Send + Sync>;

/// The main job's default bang-coast-bang.
pub fn feed_forward(p: &BrickRodParams) -> Result<BangCoastBang<2>, Error> {
    let coast = coast_for_distance(p, DEFAULT_THRUST, DEFAULT_BANG_BURN, DEFAULT_DISTANCE);
    Ok(BangCoastBang::new(DEFAULT_THRUST, DEFAULT_BANG_BURN, coast)?.starting_at(DEFAULT_START)?)
}

/// ∫ from −∞ to t of (clamp(s, a, b) − a) ds.
pub fn ramp_integral(t: f64, a: f64, b: f64) -> f64 {
    if t < a {
        0.0
    } else if t < b {
        0.5 * (t - a).powi(2)
    } else {
        0.5 * (b - a).powi(2) + (b - a) * (t - b)
    }
}

/// Feed-forward plus LQR feedback on the error from the rigid-body reference.
pub struct Tracking {
    profile: BangCoastBang<2>,
    /// The rigid-body acceleration of x during the first burn (m/s²).
    acceleration: f64,
    lqr: Lqr<3, 2>,
}

impl Tracking {
    /// The reference (q, q̇) at `t`: the brick on the profile's rigid-body
    /// motion, the rods hanging still.
    pub fn reference(&self, t: f64) -> (Vector3<f64>, Vector3<f64>) {
        let [on, coast, brake, off] = self.profile.phase_times();
        let a = self.acceleration;
        let x = a * (ramp_integral(t, on, coast) - ramp_integral(t, brake, off));
        let v = a * ((t.clamp(on, coast) - on) - (t.clamp(brake, off) - brake));
        (Vector3::new(x, 0.0, 0.0), Vector3::new(v, 0.0, 0.0))
    }

    /// The feedback part of the input, −K (x − x_ref).
    pub fn feedback(&self, t: f64, q: &Vector3<f64>, v: &Vector3<f64>) -> Vector2<f64> {
        let (q_ref, v_ref) = self.reference(t);
        self.lqr.input(t, &(q - q_ref), &(v - v_ref))
    }

    /// The LQR design.
    pub fn lqr(&self) -> &Lqr<3, 2> {
        &self.lqr
    }
}

impl Input<3, 2> for Tracking {
    fn input(&self, t: f64, q: &Vector3<f64>, v: &Vector3<f64>) -> Vector2<f64> {
        self.profile.value(t) + self.feedback(t, q, v)
    }

    fn switch_times(&self) -> Vec<f64> {
        self.profile.switch_times()
    }
}

/// The feedback designed at rest on `system`, around `profile`.
pub fn tracking(system: &BrickRods, profile: BangCoastBang<2>) -> Result<Tracking, Error> {
    let q = DMatrix::from_diagonal(&DVector::from_vec(vec![10.0, 10.0, 10.0, 1.0, 1.0, 1.0]));
    let r = DMatrix::identity(2, 2);
    let lqr = Lqr::design(
        system,
        0.0,
        SVector::zeros(),
        SVector::zeros(),
        SVector::zeros(),
        &q,
        &r,
    )?;
    // Both thrusters push the brick: 2 f / (mb + 2 mr) (brick-rod.md).
    let acceleration = 2.0 * profile.thrust() / (system.mb + 2.0 * system.mr);
    Ok(Tracking {
        profile,
        acceleration,
        lqr,
    })
}

/// What the two runs show.
pub struct Figures {
    /// Largest |θ1|, |θ2| from `SETTLE` after the profile ends, open loop (rad).
    pub open_loop_swing: f64,
    /// The same with the feedback (rad).
    pub closed_loop_swing: f64,
    /// Largest |θ1|, |θ2| from the end of the profile on, with the feedback (rad).
    pub closed_loop_swing_at_end: f64,
    /// Relative Riccati residual of the design.
    pub residual: f64,
    /// Eigenvalues of A − B K.
    pub eigenvalues: Vec<Complex<f64>>,
    /// Largest |feedback thrust| over the run, either thruster (N).
    pub peak_feedback: f64,
    /// Brick position at `T_END`, open and closed loop (m).
    pub final_x: (f64, f64),
    /// End of the profile's second burn (s).
    pub profile_end: f64,
    /// The open-loop trajectory.
    pub open_loop: Trajectory<3, 2>,
    /// The closed-loop trajectory.
    pub closed_loop: Trajectory<3, 2>,
}

fn simulate<I: Input<3, 2>>(system: &BrickRods, input: &I) -> Result<Trajectory<3, 2>, Error> {
    let mut recorder = Recorder::new(system, input);
    Solver::builder()
        .dopri5(1e-10, 1e-12)
        .t_span(0.0, T_END)
        .output_dt(OUTPUT_DT)
        .build()?
        .solve(
            system,
            input,
            SVector::zeros(),
            SVector::zeros(),
            |s: &Sample<3>| recorder.record(s),
        )?;
    Ok(recorder.finish())
}

/// Largest |θ1|, |θ2| from `from` on.
pub fn swing_after(trajectory: &Trajectory<3, 2>, from: f64) -> f64 {
    trajectory
        .rows
        .iter()
        .filter(|r| r.t >= from)
        .map(|r| r.q[1].abs().max(r.q[2].abs()))
        .fold(0.0, f64::max)
}

/// Runs the open- and the closed-loop maneuver.
pub fn run(p: &BrickRodParams) -> Result<Figures, Error> {
    let system = BrickRods::from(*p);
    let profile = feed_forward(p)?;
    let tracking = tracking(&system, profile)?;
    let open_loop = simulate(&system, &profile)?;
    let closed_loop = simulate(&system, &tracking)?;
    let profile_end = profile.end();
    let care = tracking.lqr().care();
    let peak_feedback = closed_loop
        .rows
        .iter()
        .map(|r| tracking.feedback(r.t, &r.q, &r.v).amax())
        .fold(0.0, f64::max);
    let last_x = |t: &Trajectory<3, 2>| t.last().map_or(f64::NAN, |r| r.q[0]);
    Ok(Figures {
        open_loop_swing: swing_after(&open_loop, profile_end + SETTLE),
        closed_loop_swing: swing_after(&closed_loop, profile_end + SETTLE),
        closed_loop_swing_at_end: swing_after(&closed_loop, profile_end),
        residual: care.residual,
        eigenvalues: care.closed_loop_eigenvalues.clone(),
        peak_feedback,
        final_x: (last_x(&open_loop), last_x(&closed_loop)),
        profile_end,
        open_loop,
        closed_loop,
    })
}

/// Plots x, θ1, θ2 and the thrusts of both runs.
pub fn plot(f: &Figures, png: &Path, svg: &Path) -> Result<(), Error> {
    let both = |what: &str, column: &dyn Fn(&lagrangian::runtime::trajectory::Row<3, 2>) -> f64| {
        Panel::new(what)
            .series(Series::new(
                "open loop",
                f.open_loop.times(),
                f.open_loop.column(column),
            ))
            .series(Series::new(
                "with LQR",
                f.closed_loop.times(),
                f.closed_loop.column(column),
            ))
    };
    Figure::new("Brick-rod: bang-coast-bang, open loop and with LQR feedback")
        .x_label("t [s]")
        .panel(both("Brick", &|r| r.q[0]).y_label("x [m]"))
        .panel(both("Rod 1", &|r| r.q[1]).y_label("θ1 [rad]"))
        .panel(both("Rod 2", &|r| r.q[2]).y_label("θ2 [rad]"))
        .panel(both("Thruster 1", &|r| r.u[0]).y_label("f1 [N]"))
        .save(png, svg)?;
    Ok(())
}
