//! Radau IIA on a generated stiff system with symbolic Jacobians: a
//! pendulum on a very stiff spring (k/m = 1e6 s⁻², against g/l ≈ 10 s⁻²),
//! declared with `jacobians`, so the runtime's Radau5 takes ∂f/∂q, ∂f/∂q̇ and
//! ∂M/∂q (M = diag(m, m r²) depends on r) from the macro.

use lagrangian::lagrangian;
use lagrangian::nalgebra::Vector2;
use lagrangian::runtime::integrate::Method;
use lagrangian::runtime::test_systems::ZeroInput;
use lagrangian::runtime::{Sample, integrate::Solver};

/// A point mass `m` on a spring of stiffness `k` and rest length `r0`,
/// swinging in a vertical plane; r the spring length, θ from the downward
/// vertical.
#[lagrangian(
    coordinates(r, theta),
    let bob = [r * theta.sin(), -r * theta.cos(), 0.0],
    kinetic = 0.5 * m * dt(bob).norm_squared(),
    potential = 0.5 * k * (r - r0).powi(2) + m * g * bob[1],
    jacobians,
)]
pub struct StiffPendulum {
    pub m: f64,
    pub k: f64,
    pub r0: f64,
    pub g: f64,
}

const P: StiffPendulum = StiffPendulum {
    m: 1.0,
    k: 1e6,
    r0: 1.0,
    g: 9.81,
};
const T_END: f64 = 10.0;

/// From θ = 0.5 at rest, the spring at its static stretch m g cos θ / k, so
/// the fast radial mode starts nearly unexcited.
fn start() -> (Vector2<f64>, Vector2<f64>) {
    let theta: f64 = 0.5;
    (
        Vector2::new(P.r0 + P.m * P.g * theta.cos() / P.k, theta),
        Vector2::zeros(),
    )
}

fn schedule(method: Method) -> Solver {
    Solver::builder()
        .method(method)
        .t_span(0.0, T_END)
        .output_dt(0.25)
        .build()
        .unwrap()
}

fn energy(s: &Sample<2>) -> f64 {
    P.kinetic_energy(s.t, &s.q, &s.v) + P.potential_energy(s.t, &s.q)
}

// The macro's Jacobians are the ones Radau uses: they agree with central
// differences of the generated M and f at the start.
#[test]
fn symbolic_jacobians_agree_with_finite_differences() {
    let (q, v) = start();
    let v = v + Vector2::new(0.01, 0.3);
    let u = lagrangian::nalgebra::SVector::<f64, 0>::zeros();
    let j = P.jacobians(0.0, &q, &v);
    let fd = lagrangian::runtime::linearize::finite_difference_jacobians(&P, 0.0, &q, &v, &u, 1e-6);
    let scale = j.forcing_q.amax();
    assert!((j.forcing_q - fd.forcing_q).amax() < 1e-6 * scale);
    assert!((j.forcing_v - fd.forcing_v).amax() < 1e-6);
    assert!((j.mass_q[0] - fd.mass_q[0]).amax() < 1e-8);
    assert!(j.mass_q[0][(1, 1)] > 1.9, "∂M/∂r = diag(0, 2 m r)");
}

// Radau at rtol 1e-8 against DOPRI5 at 1e-10 (the reference): the swing
// agrees to 1e-6 rad at every output (measured 1.8e-7), the energy is kept
// to 2e-7 of its scale (measured 9.5e-8 relative: Radau's tolerance is
// 0.1 rtol^(2/3) ≈ 4.6e-7, and it damps what little the fast radial mode
// carries), and Radau needs at least 10× fewer right-hand-side evaluations
// (measured 38.7×).
#[test]
fn radau_follows_dopri5_with_ten_times_fewer_evaluations() {
    let (q0, v0) = start();
    let (reference, dopri) = schedule(Method::dopri5(1e-10, 1e-10))
        .solve_collect(&P, &ZeroInput, q0, v0)
        .unwrap();
    let (radau, stats) = schedule(Method::radau5(1e-8, 1e-8))
        .solve_collect(&P, &ZeroInput, q0, v0)
        .unwrap();
    assert_eq!(radau.len(), reference.len());
    let worst = radau
        .iter()
        .zip(&reference)
        .map(|(a, b)| (a.q[1] - b.q[1]).abs())
        .fold(0.0, f64::max);
    let e0 = energy(&radau[0]);
    let drift = radau
        .iter()
        .map(|s| (energy(s) - e0).abs())
        .fold(0.0, f64::max);
    let ratio = dopri.rhs_evaluations as f64 / stats.rhs_evaluations as f64;
    println!(
        "max |Δθ| {worst:e}, energy drift {drift:e} (E0 = {e0}); Radau5 {} RHS, {} steps, \
         {} Jacobians, {} LU; DOPRI5 {} RHS, {} steps; ratio {ratio:.1}",
        stats.rhs_evaluations,
        stats.steps,
        stats.jacobians,
        stats.lu_decompositions,
        dopri.rhs_evaluations,
        dopri.steps
    );
    assert!(worst < 1e-6, "Δθ {worst:e}");
    assert!(drift < 2e-7 * e0.abs().max(1.0), "energy drift {drift:e}");
    assert!(ratio >= 10.0, "ratio {ratio:.1}");
}
