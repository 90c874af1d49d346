//! Kinematics outputs of a hand declaration (`outputs(...)`): every
//! Jacobian and bias acceleration against central finite differences of the
//! generated value and velocity at random states, the velocity against
//! J q̇ plus the explicit-time part, frames in the three conventions, the
//! `Outputs` table, and the outputs' lines in `EQUATIONS`.
//!
//! Tolerances: central differences with step h on functions whose values
//! and derivatives are O(1) (the states are drawn in [-1.5, 1.5], the
//! parameters near 1) err by about h²·|y'''|/6 (truncation) plus
//! 1e-16·|y|/h (rounding): with h = 1e-5, ~1e-10 + 1e-11. The checks allow
//! 1e-7 relative to the largest entry compared (at least 1), a thousand
//! times that; a wrong term is O(1).

mod support;

use lagrangian::lagrangian;
use lagrangian::nalgebra::{DMatrix, DVector, Matrix3, SVector, Vector3};
use lagrangian::runtime::kinematics::{OutputError, Outputs, Pose, ReferenceFrame, Shape};
use support::SplitMix64;

#[lagrangian(
    coordinates(x, theta1, theta2),
    let tip1 = [x + l * theta1.sin(), -l * theta1.cos(), 0.0],
    let r2 = rot_z(theta2) * rot_x(0.3 * theta1),
    kinetic = 0.5 * m * (dt(x).powi(2) + dt(tip1).norm_squared()) + 0.5 * m * l * l * dt(theta2).powi(2),
    potential = m * g * tip1[1],
    outputs(
        tip1,
        height = tip1[1] + a * (w * t).sin(),
        moving = [tip1[0] * (w * t).cos(), x * t * t],
        shear = [[x, theta1 * t], [theta2.sin(), x * theta2]],
        speed = dt(tip1).norm_squared(),
        tool = frame(rot_y(w * t) * r2, tip1 + r2 * [l, 0.0, 0.0] + [0.0, 0.0, a * t * t]),
        brick = frame(identity(), [x, 0.0, 0.0]),
    ),
)]
pub struct Arm {
    pub m: f64,
    pub l: f64,
    pub g: f64,
    pub a: f64,
    pub w: f64,
}

const ARM: Arm = Arm {
    m: 1.3,
    l: 0.8,
    g: 9.81,
    a: 0.4,
    w: 1.7,
};

type V3 = SVector<f64, 3>;
const H: f64 = 1e-5;
const TOL: f64 = 1e-7;

fn close(what: &str, got: &DVector<f64>, want: &DVector<f64>) {
    let scale = got.amax().max(want.amax()).max(1.0);
    let err = (got - want).amax();
    assert!(
        err <= TOL * scale,
        "{what}: got {got}, want {want} (error {err:e})"
    );
}

fn close_m(what: &str, got: &DMatrix<f64>, want: &DMatrix<f64>) {
    let scale = got.amax().max(want.amax()).max(1.0);
    let err = (got - want).amax();
    assert!(
        err <= TOL * scale,
        "{what}: got {got}, want {want} (error {err:e})"
    );
}

fn states(seed: u64) -> impl Iterator<Item = (f64, V3, V3)> {
    let mut rng = SplitMix64(seed);
    (0..25).map(move |_| {
        let t = rng.uniform(-1.5, 1.5);
        (t, rng.vector(-1.5, 1.5), rng.vector(-1.5, 1.5))
    })
}

/// The world-aligned ω of a rotation path from central differences:
/// [ω]× ≈ (R(+h) − R(−h)) Rᵀ / 2h.
fn omega(rm: &Matrix3<f64>, r0: &Matrix3<f64>, rp: &Matrix3<f64>, h: f64) -> Vector3<f64> {
    let w = (rp - rm) * r0.transpose() / (2.0 * h);
    Vector3::new(
        w[(2, 1)] - w[(1, 2)],
        w[(0, 2)] - w[(2, 0)],
        w[(1, 0)] - w[(0, 1)],
    ) / 2.0
}

#[test]
fn jacobians_velocities_and_biases_of_vector_outputs_match_finite_differences() {
    for (t, q, v) in states(0x0a75) {
        for name in ["tip1", "height", "moving", "shear"] {
            let k = Arm::output_index(name).unwrap();
            let value = |t: f64, q: &V3| ARM.output_value(k, t, q, &v).unwrap();
            // ∂y/∂q_j by central differences of the value.
            let j = ARM.output_jacobian(k, t, &q).unwrap();
            let mut fd = DMatrix::zeros(j.nrows(), 3);
            for c in 0..3 {
                let e = V3::ith(c, H);
                fd.set_column(c, &((value(t, &(q + e)) - value(t, &(q - e))) / (2.0 * H)));
            }
            close_m(&format!("{name} Jacobian"), &j, &fd);
            // The velocity: J q̇ plus ∂y/∂t (central differences in t), and
            // along the motion q + q̇ s.
            let vel = ARM.output_velocity(k, t, &q, &v).unwrap();
            let dt = (value(t + H, &q) - value(t - H, &q)) / (2.0 * H);
            close(
                &format!("{name} velocity = J q̇ + ∂y/∂t"),
                &vel,
                &(&j * v + dt),
            );
            let along = (value(t + H, &(q + v * H)) - value(t - H, &(q - v * H))) / (2.0 * H);
            close(&format!("{name} velocity along the motion"), &vel, &along);
            // The bias: the velocity's derivative along the motion at q̈ = 0.
            let bias = ARM.output_bias_acceleration(k, t, &q, &v).unwrap();
            let vel_at = |s: f64| ARM.output_velocity(k, t + s, &(q + v * s), &v).unwrap();
            close(
                &format!("{name} bias"),
                &bias,
                &((vel_at(H) - vel_at(-H)) / (2.0 * H)),
            );
        }
    }
}

#[test]
fn without_explicit_time_the_velocity_is_j_qdot() {
    for (t, q, v) in states(0x71b1) {
        let j = ARM.tip1_jacobian(t, &q);
        let vel = ARM.tip1_velocity(t, &q, &v);
        // The same sums in another order: within a few ulps of the entries.
        assert!((vel - j * v).amax() <= 1e-15 * (j.amax() * v.amax()).max(1.0) * 4.0);
        let jb = ARM.brick_jacobian(t, &q, ReferenceFrame::World);
        assert_eq!(ARM.brick_velocity(t, &q, &v, ReferenceFrame::World), jb * v);
    }
}

#[test]
fn typed_methods_agree_with_the_trait() {
    let (t, q, v) = (0.3, V3::new(0.2, -0.7, 1.1), V3::new(0.5, 0.9, -1.3));
    let tip: V3 = ARM.tip1(t, &q);
    assert_eq!(
        tip,
        V3::new(0.2 + 0.8 * (-0.7f64).sin(), -0.8 * (-0.7f64).cos(), 0.0)
    );
    let h: f64 = ARM.height(t, &q);
    assert_eq!(h, ARM.output_value(1, t, &q, &v).unwrap()[0]);
    let s = ARM.shear(t, &q);
    assert_eq!(s[(0, 1)], -0.7 * t);
    let js = ARM.shear_jacobian(t, &q);
    assert_eq!(js.shape(), (4, 3));
    // Column-major: entry (1, 0) of the matrix, sin θ₂, is row 1; its ∂/∂θ₂ = cos θ₂.
    assert_eq!(js[(1, 2)], 1.1f64.cos());
    let speed: f64 = ARM.speed(t, &q, &v);
    let tipv = ARM.tip1_velocity(t, &q, &v);
    assert!((speed - tipv.norm_squared()).abs() < 1e-14);
    assert_eq!(ARM.frame_pose(5, t, &q).unwrap(), ARM.tool(t, &q));
}

#[test]
fn the_table_names_every_output_and_refuses_what_an_output_lacks() {
    let names: Vec<(&str, Shape, bool)> = Arm::OUTPUTS
        .iter()
        .map(|s| (s.name, s.shape, s.depends_on_velocity))
        .collect();
    assert_eq!(
        names,
        [
            ("tip1", Shape::Vector(3), false),
            ("height", Shape::Scalar, false),
            ("moving", Shape::Vector(2), false),
            ("shear", Shape::Matrix(2, 2), false),
            ("speed", Shape::Scalar, true),
            ("tool", Shape::Frame, false),
            ("brick", Shape::Frame, false),
        ]
    );
    let q = V3::new(0.1, 0.2, 0.3);
    let speed = Arm::output_index("speed").unwrap();
    assert_eq!(
        ARM.output_jacobian(speed, 0.0, &q),
        Err(OutputError::DependsOnVelocity {
            name: "speed",
            quantity: "Jacobian"
        })
    );
    assert!(matches!(
        ARM.frame_pose(0, 0.0, &q),
        Err(OutputError::NotAFrame { name: "tip1", .. })
    ));
    // A state that is not finite is an error, not NaN.
    let nan = V3::new(f64::NAN, 0.0, 0.0);
    assert!(matches!(
        ARM.output_value(0, 0.0, &nan, &q),
        Err(OutputError::NonFinite { name: "tip1", .. })
    ));
}

#[test]
fn frames_match_finite_differences_of_their_pose() {
    for (t, q, v) in states(0xf4a3) {
        for name in ["tool", "brick"] {
            let k = Arm::output_index(name).unwrap();
            let pose = |t: f64, q: &V3| ARM.frame_pose(k, t, q).unwrap();
            let p0 = pose(t, &q);
            assert!((p0.rotation.transpose() * p0.rotation - Matrix3::identity()).amax() < 1e-14);
            // The world-aligned Jacobian column by column: ∂p/∂q_c and the
            // angular velocity of R along q_c.
            let j = ARM
                .frame_jacobian(k, t, &q, ReferenceFrame::LocalWorldAligned)
                .unwrap();
            for c in 0..3 {
                let e = V3::ith(c, H);
                let (pm, pp) = (pose(t, &(q - e)), pose(t, &(q + e)));
                let lin = (pp.position - pm.position) / (2.0 * H);
                let ang = omega(&pm.rotation, &p0.rotation, &pp.rotation, H);
                let col: Vec<f64> = lin.iter().chain(ang.iter()).copied().collect();
                close(
                    &format!("{name} Jacobian column {c}"),
                    &DVector::from_iterator(6, j.column(c).iter().copied()),
                    &DVector::from_vec(col),
                );
            }
            // The velocity along the motion, in world-aligned axes.
            let at = |s: f64| pose(t + s, &(q + v * s));
            let (pm, pp) = (at(-H), at(H));
            let lin = (pp.position - pm.position) / (2.0 * H);
            let ang = omega(&pm.rotation, &p0.rotation, &pp.rotation, H);
            let vel = |s: f64| {
                ARM.frame_velocity(
                    k,
                    t + s,
                    &(q + v * s),
                    &v,
                    ReferenceFrame::LocalWorldAligned,
                )
                .unwrap()
            };
            let fd: Vec<f64> = lin.iter().chain(ang.iter()).copied().collect();
            close(
                &format!("{name} velocity"),
                &DVector::from_iterator(6, vel(0.0).iter().copied()),
                &DVector::from_vec(fd),
            );
            // Classical bias: d/dt of (ṗ, ω) along the motion at q̈ = 0.
            let bias = ARM
                .frame_bias_acceleration(k, t, &q, &v, ReferenceFrame::LocalWorldAligned)
                .unwrap();
            close(
                &format!("{name} bias"),
                &DVector::from_iterator(6, bias.iter().copied()),
                &DVector::from_iterator(6, ((vel(H) - vel(-H)) / (2.0 * H)).iter().copied()),
            );
            // In every convention, the velocity is J q̇ plus what the
            // explicit time adds (the velocity at q̇ = 0).
            for reference in [
                ReferenceFrame::World,
                ReferenceFrame::Local,
                ReferenceFrame::LocalWorldAligned,
            ] {
                let j = ARM.frame_jacobian(k, t, &q, reference).unwrap();
                let v_ref = ARM.frame_velocity(k, t, &q, &v, reference).unwrap();
                let rest = ARM
                    .frame_velocity(k, t, &q, &V3::zeros(), reference)
                    .unwrap();
                let err = (v_ref - (j * v + rest)).amax();
                assert!(
                    err <= 1e-14 * v_ref.amax().max(1.0) * 8.0,
                    "{name} {reference:?}"
                );
            }
        }
    }
}

#[test]
fn a_frame_output_is_a_pose() {
    let q = V3::new(0.4, 0.0, 0.0);
    let brick: Pose = ARM.brick(0.0, &q);
    assert_eq!(brick.rotation, Matrix3::identity());
    assert_eq!(brick.position, Vector3::new(0.4, 0.0, 0.0));
}

#[test]
fn equations_list_every_output_entry() {
    let eq = Arm::EQUATIONS;
    for label in [
        "tip1[0] = ",
        "tip1[2] = 0",
        "height = ",
        "moving[1] = ",
        "shear[1][0] = ",
        "speed = ",
        "tool.R[2][2] = ",
        "tool.p[0] = ",
        "brick.R[0][0] = 1",
        "brick.p[0] = x",
    ] {
        assert!(
            eq.lines().any(|l| l.starts_with(label)),
            "no line `{label}…` in\n{eq}"
        );
    }
    assert!(Arm::EQUATIONS_LATEX.contains("\\mathrm{tool}.R_{3,3}"));
}
