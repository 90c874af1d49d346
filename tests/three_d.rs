//! 3D rigid bodies through the macro: the heavy symmetric top (Z-X-Z Euler
//! angles), declared once with `body_angular_velocity` and a diagonal
//! inertia about the tip, and once with `rigid_body` and an inertia tensor
//! field about the centre of mass; its M against the closed form at random
//! states, and p_ψ, p_φ and the energy conserved over a 100 s DOPRI5 run.

use lagrangian::lagrangian;
use lagrangian::nalgebra::SVector;
use lagrangian::runtime::System;
use lagrangian::runtime::integrate::Solver;

mod support;
use support::SplitMix64;

/// The heavy symmetric top: psi precession, theta nutation, phi spin;
/// `i1`, `i3` about the fixed tip, the centre of mass at `l` along the
/// symmetry axis.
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
    pub m: f64,
    pub g: f64,
    pub l: f64,
    pub i1: f64,
    pub i3: f64,
}

/// The same top as a rigid body: its centre of mass `rot * [0, 0, l]`,
/// its inertia tensor about the centre of mass in body axes.
#[lagrangian(
    coordinates(psi, theta, phi),
    let rot = rot_z(psi) * rot_x(theta) * rot_z(phi),
    let p = rot * [0.0, 0.0, l],
    kinetic = rigid_body(m, inertia, rot, p),
    potential = m * g * p[2],
)]
#[derive(Debug, Clone, Copy)]
pub struct BodyTop {
    pub m: f64,
    pub g: f64,
    pub l: f64,
    pub inertia: [[f64; 3]; 3],
}

const TOP: Top = Top {
    m: 0.5,
    g: 9.81,
    l: 0.04,
    i1: 1.2e-3,
    i3: 4.0e-4,
};

/// `TOP` with its inertia moved to the centre of mass (parallel axes).
fn body_top() -> BodyTop {
    let a = TOP.i1 - TOP.m * TOP.l * TOP.l;
    BodyTop {
        m: TOP.m,
        g: TOP.g,
        l: TOP.l,
        inertia: [[a, 0.0, 0.0], [0.0, a, 0.0], [0.0, 0.0, TOP.i3]],
    }
}

fn closed_form_mass(theta: f64) -> [[f64; 3]; 3] {
    let (s, c) = theta.sin_cos();
    [
        [TOP.i1 * s * s + TOP.i3 * c * c, 0.0, TOP.i3 * c],
        [0.0, TOP.i1, 0.0],
        [TOP.i3 * c, 0.0, TOP.i3],
    ]
}

#[test]
fn top_mass_matrix_is_the_closed_form() {
    let mut rng = SplitMix64(0x70b);
    let body = body_top();
    for _ in 0..200 {
        let q: SVector<f64, 3> = rng.vector(-3.0, 3.0);
        let v: SVector<f64, 3> = rng.vector(-5.0, 5.0);
        let t = rng.uniform(0.0, 10.0);
        let want = closed_form_mass(q[1]);
        let got = TOP.mass_matrix(t, &q);
        let got_body = System::mass_matrix(&body, t, &q);
        for i in 0..3 {
            for j in 0..3 {
                let scale = TOP.i1;
                assert!(
                    (got[(i, j)] - want[i][j]).abs() <= 1e-15 * scale,
                    "M[{i}][{j}]"
                );
                assert!(
                    (got_body[(i, j)] - want[i][j]).abs() <= 1e-14 * scale,
                    "rigid_body M[{i}][{j}]"
                );
            }
        }
        let (e, eb) = (
            TOP.kinetic_energy(t, &q, &v) + TOP.potential_energy(t, &q),
            System::kinetic_energy(&body, t, &q, &v) + System::potential_energy(&body, t, &q),
        );
        assert!(
            (e - eb).abs() <= 1e-13 * e.abs().max(1e-3),
            "energies {e} and {eb}"
        );
    }
}

fn no_input(_: f64, _: &SVector<f64, 3>, _: &SVector<f64, 3>) -> SVector<f64, 0> {
    SVector::zeros()
}

#[test]
fn top_conserves_p_psi_p_phi_and_energy_over_100_s() {
    const RTOL: f64 = 1e-10;
    let solver = Solver::builder()
        .dopri5(RTOL, 1e-12)
        .t_span(0.0, 100.0)
        .output_dt(0.01)
        .build()
        .unwrap();
    // Tilted 0.5 rad, spinning fast about its axis, nudged in nutation.
    let q0 = SVector::from([0.0, 0.5, 0.0]);
    let v0 = SVector::from([0.3, 0.2, 150.0]);
    let (samples, stats) = solver.solve_collect(&TOP, &no_input, q0, v0).unwrap();
    let at = |s: &lagrangian::runtime::Sample<3>| {
        let p = TOP.momenta(s.t, &s.q, &s.v);
        let e = TOP.kinetic_energy(s.t, &s.q, &s.v) + TOP.potential_energy(s.t, &s.q);
        (p[0], p[2], e)
    };
    let (p_psi0, p_phi0, e0) = at(&samples[0]);
    let (mut d_psi, mut d_phi, mut d_e) = (0.0_f64, 0.0_f64, 0.0_f64);
    let (mut theta_min, mut theta_max) = (f64::INFINITY, f64::NEG_INFINITY);
    for s in &samples {
        let (p_psi, p_phi, e) = at(s);
        d_psi = d_psi.max(((p_psi - p_psi0) / p_psi0).abs());
        d_phi = d_phi.max(((p_phi - p_phi0) / p_phi0).abs());
        d_e = d_e.max(((e - e0) / e0).abs());
        theta_min = theta_min.min(s.q[1]);
        theta_max = theta_max.max(s.q[1]);
    }
    eprintln!(
        "top, 100 s, DOPRI5 rtol {RTOL:e}: {} steps; relative drift p_psi {d_psi:.2e}, \
         p_phi {d_phi:.2e}, energy {d_e:.2e}; theta in [{theta_min:.4}, {theta_max:.4}]",
        stats.steps
    );
    // It nutates: theta moves, so the run is not trivially steady.
    assert!(theta_max - theta_min > 1e-3);
    // The momenta of the cyclic coordinates are conserved exactly by the
    // equations (f_psi and f_phi combine to d/dt p = 0), so their drift is
    // the integrator's; likewise the energy's.
    for (what, d) in [("p_psi", d_psi), ("p_phi", d_phi), ("energy", d_e)] {
        assert!(d < 10.0 * RTOL, "{what} drifted by {d:e}");
    }
}
