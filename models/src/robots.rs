//! Robot arms declared from their URDF files (`models/robots/`, from
//! `example-robot-data`): the macro reads each file at compile time and
//! derives M(q) and f(q, q̇, τ) with the joint torques as inputs, gravity `g`
//! along −z. Checked against Pinocchio in `tests/urdf.rs`.

use lagrangian::lagrangian;

/// Universal Robots' UR5: six revolute joints, torques `tau_<joint>`.
/// Outputs: every link's frame `link_<name>`, the centre of mass `com`, and
/// a tool frame `tool` fixed to `wrist_3_link` (15 cm out along its z axis,
/// slightly offset and turned, so that the checks against Pinocchio see
/// every term).
#[lagrangian(
    urdf = "robots/ur5_robot.urdf",
    frame(tool, wrist_3_link, [0.01, -0.02, 0.15], [0.1, -0.2, 0.3])
)]
#[derive(Debug, Clone, Copy)]
pub struct Ur5 {
    /// Gravity, m/s².
    pub g: f64,
}

/// Franka Emika's Panda arm: seven revolute joints; the gripper's two
/// finger joints (one a `mimic` of the other) are locked shut and merged
/// into the hand. Outputs: the links' frames, `com`, and the tool frame
/// `tool` between the fingertips (Franka's flange-to-TCP offset: 10.34 cm
/// along the hand's z, turned −45° about it).
#[lagrangian(
    urdf = "robots/panda.urdf",
    lock(panda_finger_joint1),
    frame(tool, panda_hand, [0.0, 0.0, 0.1034], [0.0, 0.0, -0.785398163397448])
)]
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
/// file's `FL_HAA`, … in snake case). Outputs: the links' frames, `com`,
/// and `tool`, the front-left foot's contact point (1.6 cm below
/// `FL_FOOT`'s origin).
#[lagrangian(
    urdf = "robots/solo12.urdf",
    frame(tool, "FL_FOOT", [0.0, 0.0, -0.016], [0.0, 0.0, 0.0])
)]
#[derive(Debug, Clone, Copy)]
pub struct Solo12 {
    /// Gravity, m/s².
    pub g: f64,
}
