//! Inverse kinematics of the Panda arm of `lagrangian_models::robots`
//! (declared from its URDF) by damped least squares
//! ([`lagrangian::runtime::ik::Ik::solve_frame`]) on its tool frame
//! (`tool`, declared in `lagrangian_models::robots` with Franka's TCP
//! offset from the hand, between the fingertips), within its
//! `JOINT_LIMITS`.
//!
//! The targets are reachable by construction: the tool poses, by the
//! generated forward kinematics, of [`POSES`] random configurations drawn
//! uniformly inside the joint limits (a margin of [`MARGIN`] of each range
//! kept free). Each is solved from one fixed start, the middle of the
//! limits, to 1e-10 on ‖[p* − p; log(R* Rᵀ)]‖ within 50 iterations; the
//! position and orientation errors are then measured again on the
//! generated pose. A target 2 m from the base (the arm reaches about
//! 0.85 m) is reported as unreachable with its residual and the closest
//! configuration, and a non-finite target is refused.
//!
//! Run with `cargo run --release --example panda_ik`; checked by
//! `tests/panda_ik.rs`.

use lagrangian::nalgebra::{Matrix3, SVector, Vector3};
use lagrangian::runtime::ik::{FrameTarget, Ik, IkError, TargetError};
use lagrangian::runtime::kinematics::Outputs;

/// Joint-space vectors of the Panda arm.
pub type Joints = SVector<f64, 7>;

/// The tool frame output of the model.
pub const TOOL: &str = "tool";
/// How many random poses.
pub const POSES: usize = 100;
/// The fraction of each joint's range kept free at both ends when drawing
/// configurations.
pub const MARGIN: f64 = 0.05;
/// The tolerance on ‖e‖.
pub const TOLERANCE: f64 = 1e-10;
/// The iteration budget.
pub const MAX_ITERATIONS: usize = 50;
/// The seed of the configurations.
pub const SEED: u64 = 24;
/// Starts tried per target: the middle of the limits, then configurations
/// drawn like the targets' (from a second generator), each given the full
/// iteration budget, until one converges. Damped least squares is a local
/// method: from one start a few targets end in a local minimum on a joint
/// limit, reported as unreachable from there.
pub const STARTS: usize = 10;

/// The error of the example's steps, as a sentence.
pub type Error = Box<dyn std::error::Error + Send + Sync>;

/// SplitMix64: a small deterministic generator, uniform in [0, 1).
#[derive(Debug, Clone)]
pub struct SplitMix(pub u64);

impl SplitMix {
    /// The next number in [0, 1).
    pub fn next_f64(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// One solved pose.
#[derive(Debug, Clone)]
pub struct Solved {
    /// The configuration the target was made from.
    pub truth: Joints,
    /// The configuration found with the iterations of the start that
    /// converged, or why none was (the last start's error).
    pub result: Result<(Joints, usize), IkError<7, 6>>,
    /// Starts tried (1 when the middle of the limits converged).
    pub starts: usize,
    /// ‖p* − p‖ at the configuration found, from the generated pose (m).
    pub position_error: f64,
    /// The angle of R* Rᵀ there (rad).
    pub orientation_error: f64,
}

/// The figures the example prints.
#[derive(Debug, Clone)]
pub struct Figures {
    /// Each pose.
    pub poses: Vec<Solved>,
    /// The most iterations any pose took from the start that converged.
    pub worst_iterations: usize,
    /// Poses solved from the first start.
    pub first_start: usize,
    /// The largest position error (m).
    pub worst_position: f64,
    /// The largest orientation error (rad).
    pub worst_orientation: f64,
    /// What the unreachable target gave.
    pub unreachable: Result<Joints, IkError<7, 6>>,
    /// What a non-finite target gave.
    pub non_finite: Result<(), TargetError>,
}

/// A random configuration inside `limits`, [`MARGIN`] of each range free.
pub fn random_configuration(rng: &mut SplitMix, limits: &[[f64; 2]; 7]) -> Joints {
    Joints::from_fn(|i, _| {
        let [lo, hi] = limits[i];
        let m = MARGIN * (hi - lo);
        lo + m + (hi - lo - 2.0 * m) * rng.next_f64()
    })
}

/// Solves the [`POSES`] targets and the unreachable one on `robot` (the
/// Panda arm, or any seven-joint robot with a `tool` frame output)
/// within `limits`.
pub fn run<R: Outputs<7>>(robot: &R, limits: &[[f64; 2]; 7]) -> Result<Figures, Error> {
    let index = R::output_index(TOOL)?;
    let ik = Ik::new()
        .tolerance(TOLERANCE)
        .max_iterations(MAX_ITERATIONS)
        .limits(*limits);
    let start = Joints::from_fn(|i, _| 0.5 * (limits[i][0] + limits[i][1]));
    let mut rng = SplitMix(SEED);
    let mut restarts = SplitMix(SEED + 1);
    let mut poses = Vec::with_capacity(POSES);
    for _ in 0..POSES {
        let truth = random_configuration(&mut rng, limits);
        let pose = robot.frame_pose(index, 0.0, &truth)?;
        let target = FrameTarget::new(pose.rotation, pose.position)?;
        let mut from = start;
        let mut starts = 0;
        let result = loop {
            starts += 1;
            let r = ik
                .solve_frame(robot, TOOL, &target, 0.0, from)
                .map(|s| (s.q, s.iterations));
            if r.is_ok() || starts == STARTS {
                break r;
            }
            from = random_configuration(&mut restarts, limits);
        };
        let (position_error, orientation_error) = match &result {
            Ok((q, _)) => {
                let found = robot.frame_pose(index, 0.0, q)?;
                target.errors(&found.rotation, &found.position)
            }
            Err(_) => (f64::INFINITY, f64::INFINITY),
        };
        poses.push(Solved {
            truth,
            result,
            starts,
            position_error,
            orientation_error,
        });
    }
    let worst = |f: fn(&Solved) -> f64| poses.iter().map(f).fold(0.0, f64::max);
    let worst_iterations = poses
        .iter()
        .filter_map(|s| s.result.as_ref().ok().map(|r| r.1))
        .max()
        .unwrap_or(0);
    let far = FrameTarget::new(Matrix3::identity(), Vector3::new(2.0, 0.0, 0.5))?;
    let unreachable = ik.solve_frame(robot, TOOL, &far, 0.0, start).map(|s| s.q);
    let non_finite =
        FrameTarget::new(Matrix3::identity(), Vector3::new(0.5, f64::NAN, 0.5)).map(|_| ());
    let first_start = poses
        .iter()
        .filter(|s| s.starts == 1 && s.result.is_ok())
        .count();
    Ok(Figures {
        worst_iterations,
        first_start,
        worst_position: worst(|s| s.position_error),
        worst_orientation: worst(|s| s.orientation_error),
        poses,
        unreachable,
        non_finite,
    })
}
