//! The UR5 of `lagrangian_models::robots` (declared from its URDF) tracks a
//! horizontal circle of 10 cm diameter at 0.5 Hz with its tool frame
//! (`tool`, declared in `lagrangian_models::robots` with
//! `frame(tool, wrist_3_link, ..)` 15 cm beyond the wrist), its orientation
//! held, under
//! task-space control with gravity compensation
//! ([`lagrangian::runtime::task_space::TaskSpacePd`] on a
//! [`FrameTask`]).
//!
//! The controller is τ = −f(q, q̇, 0) + Jᵀ Λ (ẍ_d + K_d ė + K_p e − b) with
//! the generated M, f, the tool frame's generated 6 × 6 Jacobian J and
//! classical bias acceleration b, so the tool's position error obeys
//! ë + K_d ė + K_p e = 0 exactly. The arm starts at rest on the circle
//! while the reference already moves at r ω, so the error is that of a
//! critically damped oscillator (K_p = ω_c², K_d = 2 ω_c) started with
//! ė₀ = ṗ_d(0): e(t) = ė₀ t e^{−ω_c t}. `tests/ur5_circle.rs` checks the
//! simulated error against this closed form, the error after the first
//! second below 1 mm, and the plot.
//!
//! Run with `cargo run --release --example ur5_circle -- --out DIR`: the
//! tool's path against the circle, from above, in `DIR/ur5-circle.png` and
//! `.svg`, and the tracking error over time.

use std::f64::consts::PI;
use std::path::Path;

use lagrangian::nalgebra::{SVector, Vector3};
use lagrangian::runtime::Sample;
use lagrangian::runtime::System;
use lagrangian::runtime::integrate::Solver;
use lagrangian::runtime::kinematics::{Outputs, Pose, ReferenceFrame};
use lagrangian::runtime::plot::{Figure, Panel, Series};
use lagrangian::runtime::task_space::{FrameReference, FrameTask, TaskSpacePd};

/// Joint-space vectors of the UR5.
pub type Joints = SVector<f64, 6>;

/// The tool frame output of the model.
pub const TOOL: &str = "tool";
/// The start configuration (rad): elbow up, the tool pointing down, well
/// away from the UR5's singularities (wrist 2 at −π/2).
pub const START: [f64; 6] = [0.3, -1.2, 1.6, -1.97, -PI / 2.0, 0.0];
/// The circle's radius (m): 10 cm across.
pub const RADIUS: f64 = 0.05;
/// The circle's frequency (Hz).
pub const FREQUENCY: f64 = 0.5;
/// The closed loop's natural frequency ω_c (rad/s): K_p = ω_c², K_d = 2 ω_c.
pub const CLOSED_LOOP: f64 = 20.0;
/// End of the run (s): two turns.
pub const T_END: f64 = 4.0;
/// Output interval (s).
pub const OUTPUT_DT: f64 = 0.01;
/// The tracking error is measured from this time on (s).
pub const SETTLED: f64 = 1.0;

/// The error of the example's steps, as a sentence.
pub type Error = Box<dyn std::error::Error + Send + Sync>;

/// The circle: centred so that it passes through the start pose's tool
/// position at t = 0, in the horizontal plane, counter-clockwise from
/// above, the orientation held at the start's.
#[derive(Debug, Clone, Copy)]
pub struct Circle {
    /// The tool pose at the start configuration.
    pub start: Pose,
    /// The centre.
    pub centre: Vector3<f64>,
}

impl Circle {
    /// The circle through the tool's position `start`.
    pub fn through(start: Pose) -> Circle {
        Circle {
            start,
            centre: start.position - Vector3::new(RADIUS, 0.0, 0.0),
        }
    }

    /// The reference at time t: the pose, the velocity and the acceleration.
    pub fn at(&self, t: f64) -> FrameReference {
        let w = 2.0 * PI * FREQUENCY;
        let (s, c) = (w * t).sin_cos();
        let position = self.centre + RADIUS * Vector3::new(c, s, 0.0);
        let v = RADIUS * w * Vector3::new(-s, c, 0.0);
        let a = -RADIUS * w * w * Vector3::new(c, s, 0.0);
        FrameReference {
            pose: Pose {
                rotation: self.start.rotation,
                position,
            },
            velocity: SVector::<f64, 6>::from([v.x, v.y, v.z, 0.0, 0.0, 0.0]),
            acceleration: SVector::<f64, 6>::from([a.x, a.y, a.z, 0.0, 0.0, 0.0]),
        }
    }
}

/// The run and its figures.
#[derive(Debug, Clone)]
pub struct Figures {
    /// The circle tracked.
    pub circle: Circle,
    /// The samples of the run.
    pub samples: Vec<Sample<6>>,
    /// The tool's position at each sample.
    pub tool: Vec<Vector3<f64>>,
    /// |p_d(t) − p(t)| at each sample (m).
    pub error: Vec<f64>,
    /// The orientation error, the angle of R_d Rᵀ, at each sample (rad).
    pub orientation_error: Vec<f64>,
    /// The largest |p_d − p| from [`SETTLED`] on (m).
    pub settled_error: f64,
    /// The largest |e(t) − ė₀ t e^{−ω_c t}| over the run (m), against the
    /// closed form of the closed loop.
    pub closed_form_deviation: f64,
    /// The largest |τ_i| / effort limit_i over the run.
    pub effort_ratio: f64,
}

/// Runs the tracking on `robot` (the UR5, or any six-joint robot with a
/// `tool` frame output and the joint torques as inputs) with its effort
/// limits.
pub fn run<R>(robot: &R, effort_limits: &[f64; 6]) -> Result<Figures, Error>
where
    R: System<6, 6> + Outputs<6>,
{
    let q0 = Joints::from(START);
    let index = R::output_index(TOOL)?;
    let circle = Circle::through(robot.frame_pose(index, 0.0, &q0)?);
    let task = FrameTask::new(robot, TOOL, |t| circle.at(t))?;
    let kp = SVector::<f64, 6>::repeat(CLOSED_LOOP * CLOSED_LOOP);
    let kd = SVector::<f64, 6>::repeat(2.0 * CLOSED_LOOP);
    let pd = TaskSpacePd::new(robot, task, kp, kd)?;
    let (samples, _) = Solver::builder()
        .dopri5(1e-10, 1e-12)
        .t_span(0.0, T_END)
        .output_dt(OUTPUT_DT)
        .build()?
        .solve_collect(robot, &pd, q0, Joints::zeros())
        .map_err(|e| match pd.failure() {
            Some(failure) => format!("{e}; {failure}"),
            None => e.to_string(),
        })?;
    let mut tool = Vec::with_capacity(samples.len());
    let (mut error, mut orientation_error) = (Vec::new(), Vec::new());
    let (mut settled_error, mut deviation, mut effort_ratio) = (0.0f64, 0.0f64, 0.0f64);
    // The closed form: ė₀ = ṗ_d(0), e(t) = ė₀ t e^{−ω_c t}.
    let rate0 = circle.at(0.0).velocity.fixed_rows::<3>(0).into_owned();
    for s in &samples {
        let pose = robot.frame_pose(index, s.t, &s.q)?;
        let reference = circle.at(s.t);
        let e = reference.pose.position - pose.position;
        let expected = rate0 * s.t * (-CLOSED_LOOP * s.t).exp();
        deviation = deviation.max((e - expected).norm());
        if s.t >= SETTLED - 1e-12 {
            settled_error = settled_error.max(e.norm());
        }
        let tau = pd.torque(s.t, &s.q, &s.v)?;
        for (t, limit) in tau.iter().zip(effort_limits) {
            effort_ratio = effort_ratio.max(t.abs() / limit);
        }
        error.push(e.norm());
        orientation_error.push(
            lagrangian::runtime::ik::rotation_error(&reference.pose.rotation, &pose.rotation)
                .norm(),
        );
        tool.push(pose.position);
    }
    // The frame's velocity at the end against the reference's: the tool
    // moves on the circle, not just near it.
    let last = samples.last().ok_or("the run has no samples")?;
    let v_end = robot.frame_velocity(
        index,
        last.t,
        &last.q,
        &last.v,
        ReferenceFrame::LocalWorldAligned,
    )?;
    let v_ref = circle.at(last.t).velocity;
    if (v_end - v_ref).amax() > 1e-3 {
        return Err(
            format!("the tool's velocity at the end {v_end} is not the circle's {v_ref}").into(),
        );
    }
    Ok(Figures {
        circle,
        samples,
        tool,
        error,
        orientation_error,
        settled_error,
        closed_form_deviation: deviation,
        effort_ratio,
    })
}

/// Plots the tool's path against the circle from above (x, y), and the
/// tracking error over time.
pub fn plot(f: &Figures, png: &Path, svg: &Path) -> Result<(), Error> {
    let w = 2.0 * PI * FREQUENCY;
    let n = 400;
    let (cx, cy): (Vec<f64>, Vec<f64>) = (0..=n)
        .map(|k| {
            let a = w * T_END * f64::from(k) / f64::from(n);
            (
                f.circle.centre.x + RADIUS * a.cos(),
                f.circle.centre.y + RADIUS * a.sin(),
            )
        })
        .unzip();
    let path = Figure::new("UR5 tool frame tracking a 10 cm circle at 0.5 Hz (top view)")
        .x_label("x [m]")
        .panel(
            Panel::new("tool path against the circle")
                .series(Series::new("circle", cx, cy))
                .series(Series::new(
                    "tool",
                    f.tool.iter().map(|p| p.x).collect(),
                    f.tool.iter().map(|p| p.y).collect(),
                ))
                .y_label("y [m]"),
        )
        .size(900, 900);
    path.save(png, svg)?;
    Ok(())
}

/// Plots |p_d − p| over time (mm), log-free, to `png` and `svg`.
pub fn plot_error(f: &Figures, png: &Path, svg: &Path) -> Result<(), Error> {
    let times: Vec<f64> = f.samples.iter().map(|s| s.t).collect();
    Figure::new("UR5 tool frame: tracking error")
        .x_label("t [s]")
        .panel(
            Panel::new("|p_d − p|")
                .series(Series::new(
                    "position error",
                    times.clone(),
                    f.error.iter().map(|e| e * 1e3).collect(),
                ))
                .y_label("error [mm]"),
        )
        .panel(
            Panel::new("orientation error")
                .series(Series::new(
                    "angle of R_d Rᵀ",
                    times,
                    f.orientation_error.clone(),
                ))
                .y_label("[rad]"),
        )
        .save(png, svg)?;
    Ok(())
}
