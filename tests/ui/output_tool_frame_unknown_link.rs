use lagrangian::lagrangian;

// The path is relative to trybuild's crate, `target/tests/trybuild/lagrangian`.
#[lagrangian(
    urdf = "../../../../models/robots/ur5_robot.urdf",
    frame(tool, wrist_4_link, [0.0, 0.0, 0.1], [0.0, 0.0, 0.0]),
)]
pub struct Ur5 {
    pub g: f64,
}

fn main() {}
