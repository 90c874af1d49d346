//! A 3D quadrotor carrying a point load on a tether (a spherical pendulum
//! hanging from its centre of mass), four rotor thrusts as inputs.
//!
//! Coordinates: the position (x, y, z) of the quadrotor's centre of mass,
//! its Z-Y-X Euler angles (yaw ψ, pitch θ, roll φ: R = R_z(ψ) R_y(θ) R_x(φ),
//! singular only at θ = ±π/2, far from any flight here), and the tether's
//! direction R_y(α) R_x(β) (0, 0, −1) in space axes (α = β = 0 hanging
//! straight down; singular only with the tether horizontal, β = ±π/2).
//!
//! Rotors 1–4 sit at `arm` along body +x, +y, −x, −y ("+" layout), each
//! thrust fᵢ along the body z axis at its rotor, and their drag torques
//! give the yaw moment `drag` (f1 − f2 + f3 − f4) about body z (rotors 1, 3
//! spin one way, 2, 4 the other). The generalized forces come from the
//! power: Σᵢ fᵢ (R e_z) · (d/dt of rotor i's position) plus the yaw moment
//! times ω_z (body). Hovering level at rest takes fᵢ = (m + m_load) g / 4
//! ([`Quadrotor::hover_thrust`]).
//!
//! The move, its controller and plots are in `lagrangian_jobs::quadrotor`.

use lagrangian::lagrangian;
use lagrangian::nalgebra::{Rotation3, SVector, Vector3, Vector4};

/// The quadrotor with its tethered load.
#[lagrangian(
    coordinates(x, y, z, psi, theta, phi, alpha, beta),
    inputs(f1, f2, f3, f4),
    let rot = rot_z(psi) * rot_y(theta) * rot_x(phi),
    let p = [x, y, z],
    let load = p + tether * (rot_y(alpha) * rot_x(beta) * [0.0, 0.0, -1.0]),
    let up = rot * [0.0, 0.0, 1.0],
    let w = body_angular_velocity(rot),
    kinetic = rigid_body(m, diag(ixx, iyy, izz), rot, p) + 0.5 * m_load * dt(load).norm_squared(),
    potential = g * (m * z + m_load * load[2]),
    power = f1 * up.dot(dt(p + rot * [arm, 0.0, 0.0]))
        + f2 * up.dot(dt(p + rot * [0.0, arm, 0.0]))
        + f3 * up.dot(dt(p + rot * [-arm, 0.0, 0.0]))
        + f4 * up.dot(dt(p + rot * [0.0, -arm, 0.0]))
        + drag * (f1 - f2 + f3 - f4) * w[2],
)]
#[derive(Debug, Clone, Copy)]
pub struct Quadrotor {
    /// Mass of the quadrotor (kg).
    pub m: f64,
    /// Principal moments of inertia about its centre of mass (kg m²).
    pub ixx: f64,
    /// See `ixx`.
    pub iyy: f64,
    /// See `ixx`.
    pub izz: f64,
    /// Distance from the centre to each rotor (m).
    pub arm: f64,
    /// Yaw moment per unit thrust of the rotor drag (m).
    pub drag: f64,
    /// Mass of the load (kg).
    pub m_load: f64,
    /// Tether length (m).
    pub tether: f64,
    /// Gravity (m/s²).
    pub g: f64,
}

impl Default for Quadrotor {
    /// A 1 kg quadrotor with 25 cm arms carrying 0.2 kg on a 0.8 m tether.
    fn default() -> Self {
        Self {
            m: 1.0,
            ixx: 0.01,
            iyy: 0.01,
            izz: 0.018,
            arm: 0.25,
            drag: 0.02,
            m_load: 0.2,
            tether: 0.8,
            g: 9.81,
        }
    }
}

impl Quadrotor {
    /// The thrust of each rotor that holds it level at rest: (m + m_load) g / 4.
    pub fn hover_thrust(&self) -> f64 {
        (self.m + self.m_load) * self.g / 4.0
    }

    /// The body-to-space rotation R_z(ψ) R_y(θ) R_x(φ) of `q`, by nalgebra.
    pub fn rotation(q: &SVector<f64, 8>) -> Rotation3<f64> {
        Rotation3::from_axis_angle(&Vector3::z_axis(), q[3])
            * Rotation3::from_axis_angle(&Vector3::y_axis(), q[4])
            * Rotation3::from_axis_angle(&Vector3::x_axis(), q[5])
    }

    /// The net thrust in space axes, (Σ fᵢ) R e_z, computed with nalgebra.
    pub fn thrust_force(q: &SVector<f64, 8>, u: &Vector4<f64>) -> Vector3<f64> {
        Self::rotation(q) * Vector3::z() * u.sum()
    }

    /// The thrusts for a total thrust `total` and body torques `torque`
    /// (roll, pitch, yaw): the inverse of τx = arm (f2 − f4),
    /// τy = arm (f3 − f1), τz = drag (f1 − f2 + f3 − f4), Σ fᵢ = total.
    pub fn allocate(&self, total: f64, torque: Vector3<f64>) -> Vector4<f64> {
        let (x, y, z) = (
            torque[0] / (2.0 * self.arm),
            torque[1] / (2.0 * self.arm),
            torque[2] / (4.0 * self.drag),
        );
        let base = total / 4.0;
        Vector4::new(base - y + z, base + x - z, base + y + z, base - x - z)
    }

    /// The energy T + V.
    pub fn energy(&self, q: &SVector<f64, 8>, v: &SVector<f64, 8>) -> f64 {
        self.kinetic_energy(0.0, q, v) + self.potential_energy(0.0, q)
    }

    /// The total linear momentum m ṗ + m_load ṗ_load, with the load's
    /// velocity ṗ + ℓ ḋ from the tether direction d = (−sin α cos β, sin β,
    /// −cos α cos β) differentiated by hand (not from the generated code).
    pub fn linear_momentum(&self, q: &SVector<f64, 8>, v: &SVector<f64, 8>) -> Vector3<f64> {
        let (sa, ca) = q[6].sin_cos();
        let (sb, cb) = q[7].sin_cos();
        let (da, db) = (v[6], v[7]);
        let d_dot = Vector3::new(
            -ca * cb * da + sa * sb * db,
            cb * db,
            sa * cb * da + ca * sb * db,
        );
        let p_dot = Vector3::new(v[0], v[1], v[2]);
        (self.m + self.m_load) * p_dot + self.m_load * self.tether * d_dot
    }
}
