//! Robot arms declared from their URDF files (`models/robots/`, from
//! `example-robot-data`): the macro reads each file at compile time and
//! derives M(q) and f(q, q̇, τ) with the joint torques as inputs, gravity `g`
//! along −z. Checked against Pinocchio in `tests/urdf.rs`.

use lagrangian::lagrangian;

/// Universal Robots' UR5: six revolute joints, torques `tau_<joint>`.
#[lagrangian(urdf = "robots/ur5_robot.urdf")]
#[derive(Debug, Clone, Copy)]
pub struct Ur5 {
    /// Gravity, m/s².
    pub g: f64,
}

/// Franka Emika's Panda arm: seven revolute joints; the gripper's two
/// finger joints (one a `mimic` of the other) are locked shut and merged
/// into the hand.
#[lagrangian(urdf = "robots/panda.urdf", lock(panda_finger_joint1))]
#[derive(Debug, Clone, Copy)]
pub struct PandaArm {
    /// Gravity, m/s².
    pub g: f64,
}

/// The UR5 on a floating base (`floating_base`): six more coordinates
/// first, `base_x`, `base_y`, `base_z` (world slides) and `base_yaw`,
/// `base_pitch`, `base_roll` (Z-Y-X angles of the base, singular at pitch
/// ±π/2), unactuated in a real flying arm but inputs here like every
/// coordinate.
#[lagrangian(urdf = "robots/ur5_robot.urdf", floating_base)]
#[derive(Debug, Clone, Copy)]
pub struct Ur5Floating {
    /// Gravity, m/s².
    pub g: f64,
}

/// The Solo12 quadruped of `example-robot-data` with its base held fixed:
/// a tree of four three-joint legs (`fl_haa`, `fl_hfe`, `fl_kfe`, … from the
/// file's `FL_HAA`, … in snake case).
#[lagrangian(urdf = "robots/solo12.urdf")]
#[derive(Debug, Clone, Copy)]
pub struct Solo12 {
    /// Gravity, m/s².
    pub g: f64,
}
