//! An elastic pendulum (a mass on a spring that can swing) tuned to the 1:2
//! resonance, spring frequency √(k/m) twice the pendulum frequency
//! √(g/r_eq) at the stretched rest length r_eq = r0 + m g / k. Started with the
//! spring stretched and a tiny swing, the energy flows from the spring into
//! the swing and back. Prints the spring and swing energies over time and the
//! largest fraction of the energy the swing takes.
//!
//! `examples/elastic_pendulum.rs` prints it: `cargo run --release --example elastic_pendulum`.

use lagrangian::lagrangian;
use lagrangian::nalgebra::{SVector, Vector2};
use lagrangian::runtime::integrate::Solver;

/// Mass m at distance r from the pivot, angle θ from the downward vertical,
/// on a spring of stiffness k and rest length r0.
#[lagrangian(
    coordinates(r, theta),
    let bob = [r * theta.sin(), -r * theta.cos()],
    kinetic = 0.5 * m * dt(bob).norm_squared(),
    potential = 0.5 * k * (r - r0).powi(2) + m * g * bob[1],
    // Symbolic Jacobians for the linearization about equilibrium.
    jacobians,
)]
#[derive(Debug, Clone, Copy)]
pub struct ElasticPendulum {
    /// Mass (kg).
    pub m: f64,
    /// Spring stiffness (N/m).
    pub k: f64,
    /// Unstretched length (m).
    pub r0: f64,
    /// Gravity (m/s²).
    pub g: f64,
}

impl ElasticPendulum {
    /// Tuned to 1:2 with r_eq = 1 m: k/m = 4 g/r_eq, r0 = r_eq − m g / k.
    pub fn resonant() -> Self {
        let (m, g, r_eq) = (1.0, 9.81, 1.0);
        let k = 4.0 * m * g / r_eq;
        Self {
            m,
            k,
            r0: r_eq - m * g / k,
            g,
        }
    }

    /// Rest length under gravity, r0 + m g / k.
    pub fn r_eq(&self) -> f64 {
        self.r0 + self.m * self.g / self.k
    }

    /// Spring-mode energy ½ m ṙ² + ½ k (r − r_eq)² (J).
    pub fn spring_energy(&self, q: &Vector2<f64>, v: &Vector2<f64>) -> f64 {
        0.5 * self.m * v[0].powi(2) + 0.5 * self.k * (q[0] - self.r_eq()).powi(2)
    }

    /// Swing-mode energy ½ m r² θ̇² + m g r_eq (1 − cos θ) (J).
    pub fn swing_energy(&self, q: &Vector2<f64>, v: &Vector2<f64>) -> f64 {
        0.5 * self.m * (q[0] * v[1]).powi(2) + self.m * self.g * self.r_eq() * (1.0 - q[1].cos())
    }
}

/// Samples (t, spring energy, swing energy) of a run from r = r_eq + `stretch`,
/// θ = `swing`, at rest.
pub fn exchange(
    s: &ElasticPendulum,
    stretch: f64,
    swing: f64,
    t_end: f64,
) -> Result<Vec<(f64, f64, f64)>, lagrangian::runtime::integrate::SimError> {
    let solver = Solver::builder()
        .dopri5(1e-11, 1e-13)
        .t_span(0.0, t_end)
        .output_dt(0.05)
        .build()?;
    let no_input = |_: f64, _: &Vector2<f64>, _: &Vector2<f64>| SVector::<f64, 0>::zeros();
    let q0 = Vector2::new(s.r_eq() + stretch, swing);
    let (samples, _) = solver.solve_collect(s, &no_input, q0, Vector2::zeros())?;
    Ok(samples
        .iter()
        .map(|x| (x.t, s.spring_energy(&x.q, &x.v), s.swing_energy(&x.q, &x.v)))
        .collect())
}
