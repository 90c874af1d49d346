//! The heavy symmetric top about its fixed tip, Z-X-Z Euler angles
//! (precession ψ, nutation θ, spin φ): the closed forms it is checked
//! against and the runs the example prints.
//!
//! With ω3 = φ̇ + ψ̇ cos θ the spin about the symmetry axis,
//! L = ½ I1 (θ̇² + ψ̇² sin²θ) + ½ I3 ω3² − m g l cos θ. ψ and φ are cyclic,
//! so p_ψ and p_φ = I3 ω3 are conserved, and so is the energy.
//!
//! - **Steady precession.** θ̇ = 0 at θ0 needs ∂L/∂θ = 0:
//!   I1 cos θ0 Ω² − I3 ω3 Ω + m g l = 0, a quadratic in the precession
//!   rate Ω = ψ̇ with a slow and a fast root ([`Top::precession_rates`]).
//! - **Small nutation.** About steady precession, θ oscillates at
//!   ω_n² = ((I3 ω3 − 2 I1 Ω cos θ0)² + I1² Ω² sin²θ0) / I1²
//!   ([`Top::nutation_frequency`]: the second derivative of the effective
//!   potential U(θ) = (p_ψ − p_φ cos θ)² / (2 I1 sin²θ) + m g l cos θ over
//!   I1, with m g l eliminated by the steady condition; checked with SymPy).
//!
//! `examples/top.rs` prints the runs: `cargo run --release --example top`.

use lagrangian::lagrangian;
use lagrangian::nalgebra::{SVector, Vector3};
use lagrangian::runtime::Sample;
use lagrangian::runtime::input::NoInput;
use lagrangian::runtime::integrate::{SimError, Solver, Stats};

/// The heavy symmetric top: `i1`, `i3` the moments of inertia about the
/// fixed tip (transverse, axial), the centre of mass at `l` along the
/// symmetry axis; θ = 0 is upright.
#[lagrangian(
    coordinates(psi, theta, phi),
    let rot = rot_z(psi) * rot_x(theta) * rot_z(phi),
    let w = body_angular_velocity(rot),
    let inertia = diag(i1, i1, i3),
    kinetic = 0.5 * w.dot(inertia * w),
    potential = m * g * l * (rot * [0.0, 0.0, 1.0])[2],
)]
#[derive(Debug, Clone, Copy)]
pub struct Top {
    /// Mass (kg).
    pub m: f64,
    /// Gravity (m/s²).
    pub g: f64,
    /// Distance from the tip to the centre of mass (m).
    pub l: f64,
    /// Transverse moment of inertia about the tip (kg m²).
    pub i1: f64,
    /// Axial moment of inertia (kg m²).
    pub i3: f64,
}

impl Default for Top {
    /// A toy top: 0.5 kg, centre of mass 4 cm above the tip.
    fn default() -> Self {
        Self {
            m: 0.5,
            g: 9.81,
            l: 0.04,
            i1: 1.2e-3,
            i3: 4.0e-4,
        }
    }
}

/// The tilt of the example's runs (rad).
pub const THETA0: f64 = 0.5;
/// The spin ω3 about the symmetry axis of the example's runs (rad/s).
pub const SPIN: f64 = 150.0;
/// Length of the example's runs (s).
pub const T_END: f64 = 100.0;
/// The nutation amplitude of the perturbed run (rad): θ̇(0) = amplitude · ω_n.
pub const NUTATION_AMPLITUDE: f64 = 1e-4;

impl Top {
    /// The two steady precession rates (slow, fast) at tilt `theta0` and
    /// spin ω3 = `spin`, the roots of I1 cos θ0 Ω² − I3 ω3 Ω + m g l = 0;
    /// `None` when the spin is too slow for steady precession (negative
    /// discriminant) or θ0 = π/2 (one root only).
    pub fn precession_rates(&self, theta0: f64, spin: f64) -> Option<[f64; 2]> {
        let (a, b, c) = (
            self.i1 * theta0.cos(),
            -self.i3 * spin,
            self.m * self.g * self.l,
        );
        let disc = b * b - 4.0 * a * c;
        if disc < 0.0 || a == 0.0 {
            return None;
        }
        // The numerically stable pair: q = −(b + sign(b)√disc)/2, roots c/q, q/a.
        let q = -0.5 * (b + b.signum() * disc.sqrt());
        let (r1, r2) = (c / q, q / a);
        Some(if r1.abs() <= r2.abs() {
            [r1, r2]
        } else {
            [r2, r1]
        })
    }

    /// The small-nutation angular frequency ω_n (rad/s) about steady
    /// precession at `theta0`, spin `spin`, precession rate `omega`.
    pub fn nutation_frequency(&self, theta0: f64, spin: f64, omega: f64) -> f64 {
        let (s, c) = theta0.sin_cos();
        let a = self.i3 * spin - 2.0 * self.i1 * omega * c;
        let b = self.i1 * omega * s;
        (a * a + b * b).sqrt() / self.i1
    }

    /// The energy T + V at (q, q̇).
    pub fn energy(&self, q: &Vector3<f64>, v: &Vector3<f64>) -> f64 {
        self.kinetic_energy(0.0, q, v) + self.potential_energy(0.0, q)
    }
}

/// The state of steady precession at tilt `theta0`, spin ω3 = `spin` and
/// precession rate `omega`: q = (0, θ0, 0), q̇ = (Ω, 0, ω3 − Ω cos θ0).
pub fn steady_precession(theta0: f64, spin: f64, omega: f64) -> (Vector3<f64>, Vector3<f64>) {
    (
        Vector3::new(0.0, theta0, 0.0),
        Vector3::new(omega, 0.0, spin - omega * theta0.cos()),
    )
}

/// What one run of the top kept and measured.
#[derive(Debug, Clone, Copy)]
pub struct TopRun {
    /// Largest relative change of p_ψ, p_φ and the energy over the run.
    pub drift: [f64; 3],
    /// Largest |θ − θ(0)| (rad).
    pub theta_excursion: f64,
    /// Largest |ψ̇ − ψ̇(0)| (rad/s).
    pub precession_excursion: f64,
    /// The period of θ measured from the zero crossings of θ̇ (twice the mean
    /// time between successive crossings, from the first to the last), and
    /// how many crossings; `None` with fewer than three.
    pub nutation_period: Option<(f64, usize)>,
    /// Solver statistics.
    pub stats: Stats,
}

/// Integrates the top from (q0, v0) over `t_end` s with DOPRI5 at `rtol`
/// (atol `rtol` × 1e-2), output every `output_dt` s.
pub fn run(
    top: &Top,
    q0: Vector3<f64>,
    v0: Vector3<f64>,
    t_end: f64,
    rtol: f64,
    output_dt: f64,
) -> Result<TopRun, SimError> {
    let solver = Solver::builder()
        .dopri5(rtol, rtol * 1e-2)
        .t_span(0.0, t_end)
        .output_dt(output_dt)
        .build()?;
    let conserved = |q: &SVector<f64, 3>, v: &SVector<f64, 3>| {
        let p = top.momenta(0.0, q, v);
        [p[0], p[2], top.energy(q, v)]
    };
    let c0 = conserved(&q0, &v0);
    let mut drift = [0.0_f64; 3];
    let (mut theta_excursion, mut precession_excursion) = (0.0_f64, 0.0_f64);
    // Zero crossings of θ̇, linearly interpolated between samples.
    let mut previous: Option<(f64, f64)> = None;
    let mut crossings: Vec<f64> = Vec::new();
    let stats = solver.solve(top, &NoInput, q0, v0, |x: &Sample<3>| {
        let c = conserved(&x.q, &x.v);
        for k in 0..3 {
            drift[k] = drift[k].max(((c[k] - c0[k]) / c0[k]).abs());
        }
        theta_excursion = theta_excursion.max((x.q[1] - q0[1]).abs());
        precession_excursion = precession_excursion.max((x.v[0] - v0[0]).abs());
        if let Some((t0, w0)) = previous
            && w0 != 0.0
            && (w0 < 0.0) != (x.v[1] < 0.0)
        {
            crossings.push(t0 + (x.t - t0) * w0 / (w0 - x.v[1]));
        }
        previous = Some((x.t, x.v[1]));
        Ok::<(), std::convert::Infallible>(())
    })?;
    let nutation_period = (crossings.len() >= 3).then(|| {
        let n = crossings.len();
        (2.0 * (crossings[n - 1] - crossings[0]) / (n - 1) as f64, n)
    });
    Ok(TopRun {
        drift,
        theta_excursion,
        precession_excursion,
        nutation_period,
        stats,
    })
}
