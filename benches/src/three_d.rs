//! The 3D rigid bodies of `lagrangian-models` at the fixed test states of
//! the SymPy anchors (`benches/anchors_3d.py`, whose C is evaluated at the
//! same states), and the heavy top's M and f written by hand in closed form,
//! the baseline of `benches/three_d.rs`.

use lagrangian::nalgebra::{Matrix3, SVector, Vector3, Vector4};
use lagrangian_models::double_pendulum_3d::DoublePendulum3d;
use lagrangian_models::quadrotor::Quadrotor;
use lagrangian_models::top::Top;

/// One test state: q, q̇ and the parameters in the anchors' order (inputs
/// last, see `PARAMS` in `anchors_3d.py`).
#[derive(Debug, Clone)]
pub struct TestState<const N: usize> {
    /// Coordinates.
    pub q: SVector<f64, N>,
    /// Velocities.
    pub v: SVector<f64, N>,
    /// Parameters, then inputs.
    pub p: Vec<f64>,
}

/// The top at a generic state (spinning at 40 rad/s).
pub fn top_state() -> (Top, TestState<3>) {
    let t = Top::default();
    let p = vec![t.m, t.g, t.l, t.i1, t.i3];
    let s = TestState {
        q: Vector3::new(0.3, 0.7, -1.1),
        v: Vector3::new(2.0, -0.5, 40.0),
        p,
    };
    (t, s)
}

/// The quadrotor at a generic state, thrusts `quadrotor_input()`.
pub fn quadrotor_state() -> (Quadrotor, TestState<8>) {
    let s = Quadrotor::default();
    let u = quadrotor_input();
    let p = vec![
        s.m, s.ixx, s.iyy, s.izz, s.arm, s.drag, s.m_load, s.tether, s.g, u[0], u[1], u[2], u[3],
    ];
    let st = TestState {
        q: SVector::from([0.1, -0.2, 0.3, 0.4, 0.2, -0.3, 0.25, -0.15]),
        v: SVector::from([0.5, -0.3, 0.2, 0.1, -0.4, 0.3, 0.6, -0.2]),
        p,
    };
    (s, st)
}

/// The quadrotor's thrusts at its test state (N).
pub fn quadrotor_input() -> Vector4<f64> {
    Vector4::new(3.1, 2.9, 3.0, 3.2)
}

/// The 3D double pendulum at a generic state.
pub fn double_pendulum_3d_state() -> (DoublePendulum3d, TestState<4>) {
    let s = DoublePendulum3d::default();
    let p = vec![s.m1, s.m2, s.l1, s.l2, s.r, s.g];
    let st = TestState {
        q: SVector::from([0.4, -0.3, 0.5, 0.2]),
        v: SVector::from([0.3, -0.2, 0.5, 0.1]),
        p,
    };
    (s, st)
}

/// The heavy top's M and f by hand: with s, c = sin θ, cos θ and
/// ω3 = φ̇ + ψ̇ c, `M = [[i1 s² + i3 c², 0, i3 c], [0, i1, 0], [i3 c, 0, i3]]`,
/// f = (θ̇ s (i3 ω3 + (i3 − 2 i1) ψ̇ c), s (i1 ψ̇² c − i3 ω3 ψ̇ + m g l),
/// i3 ψ̇ θ̇ s): ∂L/∂q minus the velocity terms of d/dt ∂L/∂q̇.
#[inline]
pub fn top_closed_form(
    t: &Top,
    q: &Vector3<f64>,
    v: &Vector3<f64>,
) -> (Matrix3<f64>, Vector3<f64>) {
    let (s, c) = q[1].sin_cos();
    let (dpsi, dtheta) = (v[0], v[1]);
    let w3 = v[2] + dpsi * c;
    let i3c = t.i3 * c;
    let m = Matrix3::new(
        t.i1 * s * s + i3c * c,
        0.0,
        i3c,
        0.0,
        t.i1,
        0.0,
        i3c,
        0.0,
        t.i3,
    );
    let i3w3 = t.i3 * w3;
    let f = Vector3::new(
        dtheta * s * (i3w3 + (t.i3 - 2.0 * t.i1) * dpsi * c),
        s * (t.i1 * dpsi * dpsi * c - i3w3 * dpsi + t.m * t.g * t.l),
        t.i3 * dpsi * dtheta * s,
    );
    (m, f)
}
