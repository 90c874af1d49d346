//! The swing-free maneuver of the brick-rod with Rayleigh dissipation:
//! viscous friction on the rail and at the pivots, and a linear air drag on
//! the rods' centres of mass,
//!
//! ```text
//! D = ½ cx ẋ² + ½ cθ (θ̇1² + θ̇2²) + ½ cd (|ṙ1|² + |ṙ2|²).
//! ```
//!
//! D is quadratic in q̇, so the dissipative forces Q_D = −∂D/∂q̇ take the power
//! Q_D·q̇ = −2D, and the energy dissipated over the run, W_thrust − ΔE, must
//! equal ∫ 2D dt. The thrust work W_thrust is integrated with the state (the
//! runtime's work integral, through a view of the system whose generalized
//! forces are the thrust alone), ∫ 2D dt by the trapezoid rule on the output
//! grid.
//!
//! Run with `cargo run --example damped_brick_rod`.

use lagrangian::nalgebra::{SMatrix, SVector, Vector3};
use lagrangian::runtime::System;
use lagrangian::runtime::{input::SwingFree, integrate::Solver};
use lagrangian_models::brick_rod::DampedBrickRods;

/// 2D at (q, q̇).
fn two_d(sys: &DampedBrickRods, q: &Vector3<f64>, v: &Vector3<f64>) -> f64 {
    // Q_D·q̇ = −2D, with Q_D the generalized forces at zero thrust.
    -sys.generalized_forces(0.0, q, v, &SVector::zeros()).dot(v)
}

/// The same equations of motion, with the thrust alone as generalized force,
/// so that the runtime's work integral is the thrust work.
struct ThrustWork(DampedBrickRods);

impl System<3, 2> for ThrustWork {
    const COORDINATES: [&'static str; 3] = DampedBrickRods::COORDINATES;
    const INPUTS: [&'static str; 2] = DampedBrickRods::INPUTS;
    fn mass_matrix(&self, t: f64, q: &Vector3<f64>) -> SMatrix<f64, 3, 3> {
        self.0.mass_matrix(t, q)
    }
    fn forcing(
        &self,
        t: f64,
        q: &Vector3<f64>,
        v: &Vector3<f64>,
        u: &SVector<f64, 2>,
    ) -> Vector3<f64> {
        self.0.forcing(t, q, v, u)
    }
    fn kinetic_energy(&self, t: f64, q: &Vector3<f64>, v: &Vector3<f64>) -> f64 {
        self.0.kinetic_energy(t, q, v)
    }
    fn potential_energy(&self, t: f64, q: &Vector3<f64>) -> f64 {
        self.0.potential_energy(t, q)
    }
    fn generalized_forces(
        &self,
        t: f64,
        q: &Vector3<f64>,
        v: &Vector3<f64>,
        u: &SVector<f64, 2>,
    ) -> Vector3<f64> {
        self.0.generalized_forces(t, q, v, u)
            - self.0.generalized_forces(t, q, v, &SVector::zeros())
    }
    fn momenta(&self, t: f64, q: &Vector3<f64>, v: &Vector3<f64>) -> Vector3<f64> {
        self.0.momenta(t, q, v)
    }
}

fn main() {
    let sys = DampedBrickRods {
        mb: 2.0,
        w: 0.3,
        l: 1.0,
        r: 0.025,
        mr: 0.5,
        g: 9.81,
        cx: 0.2,
        ctheta: 0.02,
        cd: 0.05,
    };
    let profile = SwingFree::<2>::builder::<3>(0.25)
        .distance(2.0)
        .build(&sys)
        .expect("a swing-free profile");
    let t_end = profile.profile().end() + 5.0;
    let solver = Solver::builder()
        .dopri5(1e-10, 1e-12)
        .t_span(0.0, t_end)
        .output_dt(1e-3)
        .build()
        .unwrap();
    let (s, _) = solver
        .solve_collect(
            &ThrustWork(sys),
            &profile,
            Vector3::zeros(),
            Vector3::zeros(),
        )
        .unwrap();
    let energy = |k: usize| {
        sys.kinetic_energy(s[k].t, &s[k].q, &s[k].v) + sys.potential_energy(s[k].t, &s[k].q)
    };
    let last = s.len() - 1;
    let delta_e = energy(last) - energy(0);
    let thrust_work = s[last].work;
    let dissipated = thrust_work - delta_e;
    let integral: f64 = s
        .windows(2)
        .map(|w| {
            0.5 * (w[1].t - w[0].t)
                * (two_d(&sys, &w[0].q, &w[0].v) + two_d(&sys, &w[1].q, &w[1].v))
        })
        .sum();
    println!(
        "swing-free, thrust 0.25 N, burn {:.4} s, coast {:.4} s, run to {t_end:.3} s",
        profile.burn(),
        profile.coast()
    );
    println!(
        "final x = {:.5} m, θ1 = {:+.3e} rad, θ2 = {:+.3e} rad",
        s[last].q[0], s[last].q[1], s[last].q[2]
    );
    println!("thrust work        W_thrust   = {thrust_work:.9} J");
    println!("energy change      ΔE         = {delta_e:.9} J");
    println!("dissipated         W_thrust−ΔE = {dissipated:.9} J");
    println!("trapezoid          ∫ 2D dt    = {integral:.9} J");
    println!(
        "difference                    = {:.3e} J",
        dissipated - integral
    );
}
