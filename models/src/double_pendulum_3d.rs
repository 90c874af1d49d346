//! A 3D double pendulum of two uniform rods on universal joints, two angles
//! per joint: rod 1 hangs from a fixed universal joint at the origin, rod 2
//! from a universal joint at the lower end of rod 1. Each joint turns its
//! rod by R_y(a) R_x(b) relative to the body above it (rod 2 relative to
//! rod 1), so rod i's orientation is R1 = R_y(a1) R_x(b1),
//! R2 = R1 R_y(a2) R_x(b2), and its axis points along R_i (0, 0, −1).
//!
//! The rods are solid cylinders of radius r: inertia m (l²/12 + r²/4)
//! across, m r²/2 along the axis, about their centres. R_y(a) R_x(b) has the
//! body angular velocity (ḃ, ȧ cos b, −ȧ sin b), of rank 2 for every a, b,
//! so with a nonzero axial inertia M is positive definite everywhere (the
//! cross of the joint turns the rod about its own axis at b = ±π/2).
//!
//! Checks: the energy is conserved; at small angles the motion splits into
//! the x–z plane (a1, a2) and the y–z plane (b1, b2), each the planar
//! double pendulum of two rods (absolute angles φ1, φ2), with
//! `M = [[(m1/3 + m2) l1² + m1 r²/4, m2 l1 l2 / 2], [m2 l1 l2 / 2, m2 l2²/3 + m2 r²/4]]`,
//! K = diag((m1/2 + m2) g l1, m2 g l2 / 2) and ω² the roots of
//! det(K − ω² M) = 0 ([`DoublePendulum3d::planar_frequencies`]); relative
//! angles (a2 = φ2 − φ1) do not change the frequencies.
//!
//! `examples/double_pendulum_3d.rs` prints the run:
//! `cargo run --release --example double_pendulum_3d`.

use lagrangian::lagrangian;
use lagrangian::nalgebra::SVector;
use lagrangian::runtime::Sample;
use lagrangian::runtime::input::NoInput;
use lagrangian::runtime::integrate::{SimError, Solver, Stats};
use lagrangian::runtime::linearize::{ModalError, linearize};

/// Two rods on universal joints; coordinates (a1, b1) of joint 1 and
/// (a2, b2) of joint 2 (rad), all 0 hanging straight down.
#[lagrangian(
    coordinates(a1, b1, a2, b2),
    let r1 = rot_y(a1) * rot_x(b1),
    let r2 = r1 * rot_y(a2) * rot_x(b2),
    let down = [0.0, 0.0, -1.0],
    let c1 = 0.5 * l1 * (r1 * down),
    let c2 = l1 * (r1 * down) + 0.5 * l2 * (r2 * down),
    let across1 = m1 * (l1 * l1 / 12.0 + r * r / 4.0),
    let across2 = m2 * (l2 * l2 / 12.0 + r * r / 4.0),
    kinetic = rigid_body(m1, diag(across1, across1, 0.5 * m1 * r * r), r1, c1)
        + rigid_body(m2, diag(across2, across2, 0.5 * m2 * r * r), r2, c2),
    potential = g * (m1 * c1[2] + m2 * c2[2]),
)]
#[derive(Debug, Clone, Copy)]
pub struct DoublePendulum3d {
    /// Mass of rod 1 (kg).
    pub m1: f64,
    /// Mass of rod 2 (kg).
    pub m2: f64,
    /// Length of rod 1 (m).
    pub l1: f64,
    /// Length of rod 2 (m).
    pub l2: f64,
    /// Radius of both rods (m).
    pub r: f64,
    /// Gravity (m/s²).
    pub g: f64,
}

impl Default for DoublePendulum3d {
    fn default() -> Self {
        Self {
            m1: 1.0,
            m2: 0.6,
            l1: 1.0,
            l2: 0.7,
            r: 0.02,
            g: 9.81,
        }
    }
}

/// The initial angles (a1, b1, a2, b2) of the large-amplitude run (rad), at rest.
pub const INITIAL: [f64; 4] = [1.0, 0.6, -0.8, 0.9];
/// Length of the run (s).
pub const T_END: f64 = 100.0;

impl DoublePendulum3d {
    /// The two angular frequencies (rad/s, ascending) of the planar double
    /// pendulum of these rods, the roots of det(K − ω² M) = 0.
    pub fn planar_frequencies(&self) -> [f64; 2] {
        let (m1, m2, l1, l2, r, g) = (self.m1, self.m2, self.l1, self.l2, self.r, self.g);
        let m11 = (m1 / 3.0 + m2) * l1 * l1 + m1 * r * r / 4.0;
        let m12 = 0.5 * m2 * l1 * l2;
        let m22 = m2 * l2 * l2 / 3.0 + m2 * r * r / 4.0;
        let (k1, k2) = ((0.5 * m1 + m2) * g * l1, 0.5 * m2 * g * l2);
        // det M ω⁴ − (m11 k2 + m22 k1) ω² + k1 k2 = 0.
        let (a, b, c) = (m11 * m22 - m12 * m12, m11 * k2 + m22 * k1, k1 * k2);
        let disc = (b * b - 4.0 * a * c).sqrt();
        // The smaller root as c / q avoids the cancellation of b − disc.
        let q = 0.5 * (b + disc);
        [(c / q).sqrt(), (q / a).sqrt()]
    }

    /// The four small-oscillation frequencies about hanging straight down,
    /// ascending, from the runtime's modal analysis of the linearization
    /// (central differences of the generated f).
    pub fn modal_frequencies(&self) -> Result<[f64; 4], ModalError> {
        let z = SVector::<f64, 4>::zeros();
        let modes = linearize(self, 0.0, &z, &z, &SVector::<f64, 0>::zeros())?.modes()?;
        let mut out = [0.0; 4];
        for (o, m) in out.iter_mut().zip(&modes.modes) {
            *o = m.omega;
        }
        Ok(out)
    }
}

/// What the large-amplitude run kept.
#[derive(Debug, Clone, Copy)]
pub struct EnergyRun {
    /// Largest |E − E0| (J).
    pub max_error: f64,
    /// The scale: E0 − V(hanging straight down), the energy above rest (J).
    pub scale: f64,
    /// Largest |b1| and |b2| (rad), to show the motion is 3D.
    pub max_b: [f64; 2],
    /// Solver statistics.
    pub stats: Stats,
}

/// Integrates from `q0` at rest over `t_end` s with DOPRI5 at `rtol`.
pub fn energy_run(
    s: &DoublePendulum3d,
    q0: SVector<f64, 4>,
    t_end: f64,
    rtol: f64,
) -> Result<EnergyRun, SimError> {
    let solver = Solver::builder()
        .dopri5(rtol, rtol * 1e-2)
        .t_span(0.0, t_end)
        .output_dt(0.01)
        .build()?;
    let energy = |q: &SVector<f64, 4>, v: &SVector<f64, 4>| {
        s.kinetic_energy(0.0, q, v) + s.potential_energy(0.0, q)
    };
    let v0 = SVector::zeros();
    let e0 = energy(&q0, &v0);
    // The energy above hanging straight down at rest, its natural scale.
    let scale = e0 - s.potential_energy(0.0, &SVector::zeros());
    let mut out = EnergyRun {
        max_error: 0.0,
        scale,
        max_b: [0.0; 2],
        stats: Stats::default(),
    };
    out.stats = solver.solve(s, &NoInput, q0, v0, |x: &Sample<4>| {
        out.max_error = out.max_error.max((energy(&x.q, &x.v) - e0).abs());
        out.max_b = [
            out.max_b[0].max(x.q[1].abs()),
            out.max_b[1].max(x.q[3].abs()),
        ];
        Ok::<(), std::convert::Infallible>(())
    })?;
    Ok(out)
}
