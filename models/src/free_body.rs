//! A free rigid body with three different principal moments I1 < I2 < I3,
//! spun about its intermediate axis with a tiny perturbation: the
//! intermediate-axis (Dzhanibekov) instability, a flip of the spin every
//! half period, against Euler's equations solved by Jacobi elliptic
//! functions.
//!
//! **Parametrization.** Z-X-Z Euler angles (ψ, θ, φ) with the body's 3-axis
//! (the largest moment) as the Euler z axis and the angular momentum L
//! along space Z. Z-X-Z angles are singular only where θ = 0 or π, where
//! the body 3-axis is along ±Z, that is along ±L; cos θ = (I3 ω3) / |L|.
//! The flips turn the intermediate axis from +L to −L and back, passing
//! near the 1-axis, and the largest |I3 ω3| / |L| on the motion is
//! √(I3 (I2 − I1) / (I2 (I3 − I1))) (at ω2 = 0 on the separatrix: 0.866
//! with the default moments, θ ≥ 30°), so θ stays away from 0 and π and
//! the angles stay regular. (With the intermediate axis as the Euler z
//! axis θ would sweep from 0 to π at every flip.) No quaternion, so no
//! norm to keep.
//!
//! **Closed form** (Landau & Lifshitz §37). With energy E and |L|² = L²,
//! for L² > 2 E I2: ω2 = ω2m sn(τ, k), τ = λ t,
//! λ² = (I3 − I2)(L² − 2 E I1) / (I1 I2 I3),
//! k² = (I2 − I1)(2 E I3 − L²) / ((I3 − I2)(L² − 2 E I1)); for L² < 2 E I2
//! swap I1 and I3. ω2 changes sign twice per period T = 4 K(k) / λ: the
//! flip period. Near the separatrix (k → 1) K is computed from the
//! complementary modulus k'² = 1 − k², which is written so that nothing
//! cancels ([`flip_period`]), by the arithmetic–geometric mean. Linearized
//! about a pure spin ω about the intermediate axis, a perturbation grows as
//! e^{σ t}, σ = ω √((I2 − I1)(I3 − I2) / (I1 I3)) ([`growth_rate`]).
//!
//! `examples/free_body.rs` prints the run: `cargo run --release --example free_body`.

use lagrangian::lagrangian;
use lagrangian::nalgebra::{Matrix3, Rotation3, Vector3};
use lagrangian::runtime::Sample;
use lagrangian::runtime::input::NoInput;
use lagrangian::runtime::integrate::{SimError, Solver, Stats};

/// A free rigid body, principal moments `i1`, `i2`, `i3` about its centre
/// of mass, orientation R = R_z(ψ) R_x(θ) R_z(φ) (body to space).
#[lagrangian(
    coordinates(psi, theta, phi),
    let rot = rot_z(psi) * rot_x(theta) * rot_z(phi),
    let w = body_angular_velocity(rot),
    kinetic = 0.5 * w.dot(diag(i1, i2, i3) * w),
)]
#[derive(Debug, Clone, Copy)]
pub struct FreeBody {
    /// Smallest principal moment (kg m²).
    pub i1: f64,
    /// Intermediate principal moment (kg m²).
    pub i2: f64,
    /// Largest principal moment (kg m²).
    pub i3: f64,
}

impl Default for FreeBody {
    /// Moments 1 : 2 : 3 (×10⁻³ kg m²).
    fn default() -> Self {
        Self {
            i1: 1.0e-3,
            i2: 2.0e-3,
            i3: 3.0e-3,
        }
    }
}

/// The spin about the intermediate axis (rad/s).
pub const SPIN: f64 = 10.0;
/// The perturbation of ω1 and ω3, relative to the spin.
pub const PERTURBATION: f64 = 1e-3;
/// Length of the run (s).
pub const T_END: f64 = 60.0;

/// The body angular velocity ω (`Rᵀ Ṙ = [ω]ₓ`) of Z-X-Z angles, in closed form.
pub fn body_omega(q: &Vector3<f64>, v: &Vector3<f64>) -> Vector3<f64> {
    let (st, ct) = q[1].sin_cos();
    let (sp, cp) = q[2].sin_cos();
    Vector3::new(
        v[0] * st * sp + v[1] * cp,
        v[0] * st * cp - v[1] * sp,
        v[0] * ct + v[2],
    )
}

/// The rotation R_z(ψ) R_x(θ) R_z(φ), by nalgebra.
pub fn rotation(q: &Vector3<f64>) -> Rotation3<f64> {
    Rotation3::from_axis_angle(&Vector3::z_axis(), q[0])
        * Rotation3::from_axis_angle(&Vector3::x_axis(), q[1])
        * Rotation3::from_axis_angle(&Vector3::z_axis(), q[2])
}

impl FreeBody {
    /// The inertia tensor in body axes.
    pub fn inertia(&self) -> Matrix3<f64> {
        Matrix3::from_diagonal(&Vector3::new(self.i1, self.i2, self.i3))
    }

    /// The angular momentum in space axes, L = R I ω.
    pub fn space_momentum(&self, q: &Vector3<f64>, v: &Vector3<f64>) -> Vector3<f64> {
        rotation(q) * (self.inertia() * body_omega(q, v))
    }

    /// The state at t = 0: body 2-axis along space Z (θ = π/2, ψ = φ = 0),
    /// ω = (ε, ω2, ε) in body axes with ε = `perturbation` · `spin`.
    pub fn initial(&self, spin: f64, perturbation: f64) -> (Vector3<f64>, Vector3<f64>) {
        let q = Vector3::new(0.0, std::f64::consts::FRAC_PI_2, 0.0);
        // At θ = π/2, φ = 0: ω1 = θ̇, ω2 = ψ̇, ω3 = φ̇.
        let eps = perturbation * spin;
        (q, Vector3::new(spin, eps, eps))
    }
}

/// K(k) from the complementary modulus k' = √(1 − k²): π / (2 AGM(1, k')).
///
/// The mean converges quadratically (six steps from k' = 1e-6 to round-off);
/// the loop stops once a and b are within a few ulps, which rounding may
/// never make equal, or after 64 steps.
pub fn complete_elliptic_k(k_prime: f64) -> f64 {
    let (mut a, mut b) = (1.0_f64, k_prime);
    for _ in 0..64 {
        if (a - b).abs() <= 4.0 * f64::EPSILON * a {
            break;
        }
        (a, b) = (0.5 * (a + b), (a * b).sqrt());
    }
    std::f64::consts::PI / (a + b)
}

/// The period T = 4 K(k) / λ of ω2 (two flips) for moments `i` (ascending)
/// and body angular velocity `w`; `None` on the separatrix (L² = 2 E I2).
pub fn flip_period(i: [f64; 3], w: Vector3<f64>) -> Option<f64> {
    let [i1, i2, i3] = i;
    // L² − 2 E Iₖ = Σⱼ Iⱼ (Iⱼ − Iₖ) ωⱼ², written without cancellation.
    let excess = |k: f64| {
        i1 * (i1 - k) * w[0] * w[0] + i2 * (i2 - k) * w[1] * w[1] + i3 * (i3 - k) * w[2] * w[2]
    };
    let middle = excess(i2);
    if middle == 0.0 {
        return None;
    }
    // For L² < 2 E I2 the roles of I1 and I3 swap.
    let (a, c) = if middle > 0.0 { (i1, i3) } else { (i3, i1) };
    let lambda = ((c - i2) * excess(a) / (i1 * i2 * i3)).sqrt();
    // k'² = (I3 − I1)(L² − 2 E I2) / ((I3 − I2)(L² − 2 E I1)).
    let k_prime = ((c - a) * middle / ((c - i2) * excess(a))).sqrt();
    Some(4.0 * complete_elliptic_k(k_prime) / lambda)
}

/// The linearized growth rate σ = ω √((I2 − I1)(I3 − I2) / (I1 I3)) of a
/// perturbation of a spin ω about the intermediate axis.
pub fn growth_rate(i: [f64; 3], spin: f64) -> f64 {
    let [i1, i2, i3] = i;
    spin * ((i2 - i1) * (i3 - i2) / (i1 * i3)).sqrt()
}

/// What the run kept and measured.
#[derive(Debug, Clone)]
pub struct FreeBodyRun {
    /// Largest |L_space − L_space(0)| / |L(0)|.
    pub momentum_drift: f64,
    /// Largest relative change of the energy.
    pub energy_drift: f64,
    /// The times ω2 changed sign (linearly interpolated between samples).
    pub flips: Vec<f64>,
    /// The smallest and largest θ on the run (rad).
    pub theta_range: (f64, f64),
    /// The growth rate of |(ω1, ω3)| measured while it grows from 10× to
    /// 100× its initial size (1/s), a least-squares slope of its logarithm.
    pub measured_growth: Option<f64>,
    /// Solver statistics.
    pub stats: Stats,
}

impl FreeBodyRun {
    /// The measured period of ω2: twice the mean time between flips.
    pub fn period(&self) -> Option<f64> {
        let n = self.flips.len();
        (n >= 3).then(|| 2.0 * (self.flips[n - 1] - self.flips[0]) / (n - 1) as f64)
    }
}

/// Integrates the body from (q0, v0) over `t_end` s with DOPRI5 at `rtol`,
/// output every `output_dt` s.
pub fn run(
    body: &FreeBody,
    q0: Vector3<f64>,
    v0: Vector3<f64>,
    t_end: f64,
    rtol: f64,
    output_dt: f64,
) -> Result<FreeBodyRun, SimError> {
    let solver = Solver::builder()
        .dopri5(rtol, rtol * 1e-2)
        .t_span(0.0, t_end)
        .output_dt(output_dt)
        .build()?;
    let energy = |q: &Vector3<f64>, v: &Vector3<f64>| body.kinetic_energy(0.0, q, v);
    let (l0, e0) = (body.space_momentum(&q0, &v0), energy(&q0, &v0));
    let w0 = body_omega(&q0, &v0);
    let perp0 = w0[0].hypot(w0[2]);
    let mut out = FreeBodyRun {
        momentum_drift: 0.0,
        energy_drift: 0.0,
        flips: Vec::new(),
        theta_range: (f64::INFINITY, f64::NEG_INFINITY),
        measured_growth: None,
        stats: Stats::default(),
    };
    let mut previous = (0.0, w0[1]);
    let mut growing = true;
    // Least-squares sums of (t, ln |ω⊥|) over the growth window.
    let (mut n, mut st, mut sy, mut stt, mut sty) = (0.0, 0.0, 0.0, 0.0, 0.0);
    out.stats = solver.solve(body, &NoInput, q0, v0, |x: &Sample<3>| {
        let w = body_omega(&x.q, &x.v);
        let dl = (body.space_momentum(&x.q, &x.v) - l0).norm() / l0.norm();
        out.momentum_drift = out.momentum_drift.max(dl);
        out.energy_drift = out.energy_drift.max(((energy(&x.q, &x.v) - e0) / e0).abs());
        out.theta_range = (out.theta_range.0.min(x.q[1]), out.theta_range.1.max(x.q[1]));
        let (t0, w2) = previous;
        if w2 != 0.0 && (w2 < 0.0) != (w[1] < 0.0) {
            out.flips.push(t0 + (x.t - t0) * w2 / (w2 - w[1]));
        }
        previous = (x.t, w[1]);
        let perp = w[0].hypot(w[2]);
        if growing && perp > 100.0 * perp0 {
            growing = false;
        }
        if growing && perp > 10.0 * perp0 {
            let y = perp.ln();
            (n, st, sy, stt, sty) = (n + 1.0, st + x.t, sy + y, stt + x.t * x.t, sty + x.t * y);
        }
        Ok::<(), std::convert::Infallible>(())
    })?;
    if n >= 3.0 {
        out.measured_growth = Some((n * sty - st * sy) / (n * stt - st * st));
    }
    Ok(out)
}
