//! Robots from URDF (`models/src/robots.rs`) against Pinocchio: M(q) and the
//! forcing at 25 random states per robot, from `tests/data/*_pinocchio.txt`
//! (made by `models/robots/pinocchio_reference.py` with Pinocchio 4.1.0).
//! Pinocchio's convention is M v̇ + b = τ; ours is M q̈ = f with
//! f = τ − b − d∘q̇ (the URDF's joint damping d as Rayleigh dissipation,
//! which Pinocchio's b leaves out).

use lagrangian::nalgebra::{SMatrix, SVector};
use lagrangian::runtime::System;
use lagrangian_models::robots::{PandaArm, Solo12, Ur5, Ur5Floating};

struct Sample<const N: usize> {
    q: SVector<f64, N>,
    v: SVector<f64, N>,
    m: SMatrix<f64, N, N>,
    b: SVector<f64, N>,
}

fn samples<const N: usize>(text: &str) -> Vec<Sample<N>> {
    text.lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| {
            let f: Vec<Vec<f64>> = l
                .split('|')
                .map(|p| p.split_whitespace().map(|x| x.parse().unwrap()).collect())
                .collect();
            assert_eq!(f.len(), 4);
            Sample {
                q: SVector::from_column_slice(&f[0]),
                v: SVector::from_column_slice(&f[1]),
                m: SMatrix::from_row_slice(&f[2]),
                b: SVector::from_column_slice(&f[3]),
            }
        })
        .collect()
}

/// Largest entry error relative to the largest entry of Pinocchio's value.
fn relative<const R: usize, const C: usize>(a: &SMatrix<f64, R, C>, b: &SMatrix<f64, R, C>) -> f64 {
    (a - b).amax() / b.amax()
}

/// Both sides evaluate the same rigid-body dynamics in double precision
/// from the same 6-digit file values; what is left is round-off of sums of
/// a few hundred terms, and the URDF's rpy angles, snapped by the macro to
/// exact 0 and ±1 where within 4 ulps (a change of at most 4.4e-16).
/// Measured (2026-12-25): worst 1.3e-15 relative (the Panda arm's f; M
/// 5.9e-16, the UR5 4.4e-16 and 5.2e-16, the damped variants alike); the
/// bound is 15 times that (the issue asked for 1e-12).
const TOLERANCE: f64 = 2e-14;

fn check<S: System<N, N>, const N: usize>(robot: &S, text: &str, damping: [f64; N]) {
    let all = samples::<N>(text);
    assert_eq!(all.len(), 25);
    let (mut worst_m, mut worst_f) = (0.0f64, 0.0f64);
    for s in &all {
        let m = robot.mass_matrix(0.0, &s.q);
        let f = robot.forcing(0.0, &s.q, &s.v, &SVector::zeros());
        let d = SVector::<f64, N>::from(damping).component_mul(&s.v);
        let expected = -s.b - d;
        worst_m = worst_m.max(relative(&m, &s.m));
        worst_f = worst_f.max(relative(&f, &expected));
        // The torques enter f as they are: f(τ) − f(0) = τ.
        let tau = SVector::<f64, N>::from_fn(|i, _| 1.0 + i as f64);
        let ft = robot.forcing(0.0, &s.q, &s.v, &tau);
        assert!(relative(&(ft - f), &tau) < 1e-14);
    }
    println!("worst relative error over 25 states: M {worst_m:.1e}, f {worst_f:.1e}");
    assert!(worst_m < TOLERANCE, "M: worst relative error {worst_m:e}");
    assert!(worst_f < TOLERANCE, "f: worst relative error {worst_f:e}");
}

#[test]
fn ur5_matches_pinocchio() {
    assert_eq!(
        Ur5::COORDINATES,
        [
            "shoulder_pan_joint",
            "shoulder_lift_joint",
            "elbow_joint",
            "wrist_1_joint",
            "wrist_2_joint",
            "wrist_3_joint"
        ]
    );
    check(
        &Ur5 { g: 9.81 },
        include_str!("data/ur5_pinocchio.txt"),
        [0.0; 6],
    );
}

#[test]
fn panda_arm_matches_pinocchio() {
    assert_eq!(PandaArm::COORDINATES.len(), 7);
    assert_eq!(PandaArm::INPUTS[0], "tau_panda_joint1");
    check(
        &PandaArm { g: 9.81 },
        include_str!("data/panda_pinocchio.txt"),
        [0.003; 7],
    );
}

#[test]
fn ur5_on_a_floating_base_matches_pinocchio() {
    assert_eq!(
        Ur5Floating::COORDINATES[..7],
        [
            "base_x",
            "base_y",
            "base_z",
            "base_yaw",
            "base_pitch",
            "base_roll",
            "shoulder_pan_joint"
        ]
    );
    check(
        &Ur5Floating { g: 9.81 },
        include_str!("data/ur5_floating_pinocchio.txt"),
        [0.0; 12],
    );
}

#[test]
fn solo12_tree_matches_pinocchio() {
    assert_eq!(Solo12::COORDINATES[..3], ["fl_haa", "fl_hfe", "fl_kfe"]);
    check(
        &Solo12 { g: 9.81 },
        include_str!("data/solo12_pinocchio.txt"),
        [0.0; 12],
    );
}

/// `cargo run --example ur5_pd`: PD control of the UR5 under gravity.
#[test]
fn ur5_pd_control_behaves_as_the_theory_says() {
    use lagrangian_jobs::ur5_pd::run;
    let f = run(&Ur5 { g: 9.81 }).expect("both runs");
    // With g(q) compensated, q → q*: after 10 s of a loop whose slowest
    // mode decays in well under 1 s, only round-off is left.
    assert!(f.compensated_error < 1e-9, "{}", f.compensated_error);
    // V̇ = −q̇ᵀ Kd q̇ ≤ 0: V may rise between samples only by the
    // integrator's error (rtol 1e-10 of V's 671 J scale).
    assert!(
        f.lyapunov_rise < 1e-8 * f.lyapunov_start,
        "{}",
        f.lyapunov_rise
    );
    // Plain PD stops short, where Kp (q* − q) = g(q): a real offset, and a
    // balance that holds to the integrator's tolerance.
    assert!(f.plain_error > 0.01, "{}", f.plain_error);
    assert!(f.plain_balance < 1e-6, "{}", f.plain_balance);
}

/// The joint limits of the files, as constants: the UR5's ±2π on every
/// joint with its effort and velocity limits; the Panda's fourth joint
/// only bends one way.
#[test]
fn joint_limits_are_read_from_the_files() {
    // The file's 2π to 12 digits, as written there.
    #[allow(clippy::approx_constant)]
    let two_pi = 6.28318530718;
    assert_eq!(Ur5::JOINT_LIMITS[0], [-two_pi, two_pi]);
    assert_eq!(Ur5::EFFORT_LIMITS, [150.0, 150.0, 150.0, 28.0, 28.0, 28.0]);
    assert_eq!(Ur5::VELOCITY_LIMITS[0], 3.15);
    assert_eq!(PandaArm::JOINT_LIMITS[3], [-3.0718, -0.0698]);
    assert_eq!(PandaArm::EFFORT_LIMITS[6], 12.0);
}
