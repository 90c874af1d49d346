//! Constrained systems (`constraints = [...]`): each against an independent
//! model (the same pendulum in its angle, the slider-crank reduced to one
//! coordinate by hand, the four-bar by Newton–Euler with pin forces), the
//! drift-free integration, the energy balance, and the errors (a rank-
//! deficient J, an unassemblable start, a projection that does not
//! converge).

mod support;

use lagrangian::nalgebra::{SVector, Vector1, Vector2, Vector3};
use lagrangian::runtime::MassMatrixError;
use lagrangian::runtime::System;
use lagrangian::runtime::constraint::{
    AssemblyError, Constrained, ConstrainedRunError, ConstrainedSystem, Projection,
    ProjectionError, RunSettings, assemble, project, solve_kkt, solve_projected, write_csv,
};
use lagrangian::runtime::input::NoInput;
use lagrangian::runtime::integrate::{Method, Solver};
use lagrangian_models::linkages::{
    AnglePendulum, CartesianPendulum, DrivenPendulum, FourBar, ParallelBrickRods,
    ReducedSliderCrank, RollingDisk, SliderCrank, four_bar_newton_euler,
};
use support::SplitMix64;

const PENDULUM: CartesianPendulum = CartesianPendulum {
    m: 0.7,
    l: 1.3,
    g: 9.81,
};

/// γ = −D_{t,q}(J q̇ + c) against central differences of J q̇ + c along the
/// motion, (w(q + h q̇) − w(q − h q̇)) / 2h = −γ for any state: truncation
/// O(h²) ≈ 1e-10 and rounding ε/h ≈ 1e-11 at h = 1e-5 with entries of order
/// 1-10, so 1e-8 relative.
#[test]
fn gamma_is_the_time_derivative_of_the_velocity_constraints() {
    let p = FourBar::default();
    let mut rng = SplitMix64(16);
    for _ in 0..20 {
        let q: Vector3<f64> = rng.vector(-3.0, 3.0);
        let v: Vector3<f64> = rng.vector(-2.0, 2.0);
        let h = 1e-5;
        let w = |q: &Vector3<f64>| p.velocity_residual(0.0, q, &v);
        let fd = (w(&(q + h * v)) - w(&(q - h * v))) / (2.0 * h);
        let gamma = p.constraint_gamma(0.0, &q, &v);
        let scale = 1.0 + gamma.amax();
        assert!((fd + gamma).amax() < 1e-8 * scale, "{fd} vs −{gamma}");
    }
}

/// The constrained q̈ and λ of the four-bar against the Newton–Euler solve
/// of the three bars with their pin forces, at random assembled states: the
/// accelerations agree, and λ = −F_D (the loop is closed at D, so
/// Q_c = Φ_qᵀ F_D = −Φ_qᵀ λ). Both are linear solves of the same physics
/// (an 11 × 11 LU against the Schur complement): they differ by rounding,
/// amplified by the condition of the systems (about 1e3 here), so 1e-10
/// relative.
#[test]
fn four_bar_reactions_match_newton_euler() {
    let p = FourBar::default();
    let mut rng = SplitMix64(4);
    for _ in 0..25 {
        let th1 = rng.uniform(-std::f64::consts::PI, std::f64::consts::PI);
        let guess = Vector3::new(th1, 0.5, -1.8);
        let vg = Vector3::new(rng.uniform(-3.0, 3.0), 0.0, 0.0);
        let (q, v) = assemble(&p, 0.0, &guess, &vg, &[0], 1e-13).unwrap();
        assert!(p.constraint_residual(0.0, &q).amax() < 1e-13);
        assert!(p.velocity_residual(0.0, &q, &v).amax() < 1e-12);
        let torque = rng.uniform(-5.0, 5.0);
        let m = p
            .constrained_motion(0.0, &q, &v, &Vector1::new(torque))
            .unwrap();
        let (acc, fd) = four_bar_newton_euler(&p, &q, &v, torque).unwrap();
        let scale = 1.0 + acc.amax();
        assert!(
            (m.accelerations - acc).amax() < 1e-10 * scale,
            "q̈ {} vs Newton–Euler {acc}",
            m.accelerations
        );
        let fscale = 1.0 + fd[0].abs().max(fd[1].abs());
        for k in 0..2 {
            assert!(
                (m.multipliers[k] + fd[k]).abs() < 1e-10 * fscale,
                "λ {} vs −F_D {fd:?}",
                m.multipliers
            );
        }
        // The generalized reaction forces are the pin force's.
        let j = p.constraint_jacobian(0.0, &q);
        let qc = j.transpose() * Vector2::new(fd[0], fd[1]);
        assert!((m.reactions - qc).amax() < 1e-10 * fscale * 10.0);
    }
}

/// 100 s of the four-bar driven by a speed-regulated crank motor
/// τ = k (ω₀ − θ̇₁) (k = 50 N·m·s, ω₀ = 3 rad/s): after every projection |φ| < 1e-10 (the issue's
/// figure; the projection's tolerance is 1e-13), |J q̇ + c| likewise, and the
/// energy balance E − E₀ − W stays at the integrator's error (the
/// constraints do no work): below 1e-6 J on energies of order 100 J at
/// rtol 1e-10.
/// The generated `constrained_motion` (M's planned LDLᵀ, the Schur
/// complement and its Cholesky written out at compile time) against the
/// runtime's `solve_kkt` on the same M, f, J, γ: the same equations solved
/// by two factorizations of M (LDLᵀ against Cholesky), so they agree to
/// round-off, 1e-12 relative for entries of order 1–100; and where J loses
/// rank (the linkage stretched straight) both give the same error value.
#[test]
fn written_out_kkt_solve_matches_the_runtime_one() {
    // The generated code holds the written-out solve (not the trait's
    // default, which is `solve_kkt` itself).
    assert!(FourBar::GENERATED_RUST.contains("'kkt_failed"));
    let p = FourBar::default();
    // The runtime's solve on the generated M, f, J and γ at (q, q̇, u).
    let runtime_kkt = |q: &Vector3<f64>, v: &Vector3<f64>, u: &Vector1<f64>| {
        let (m, f) = p.mass_matrix_and_forcing(0.0, q, v, u);
        solve_kkt(
            m,
            f,
            &p.constraint_jacobian(0.0, q),
            &p.constraint_gamma(0.0, q, v),
        )
    };
    let mut rng = SplitMix64(11);
    for _ in 0..25 {
        let th1 = rng.uniform(-std::f64::consts::PI, std::f64::consts::PI);
        let q = Vector3::new(th1, rng.uniform(-1.0, 1.0), rng.uniform(-3.0, 0.0));
        let v = Vector3::new(
            rng.uniform(-3.0, 3.0),
            rng.uniform(-3.0, 3.0),
            rng.uniform(-3.0, 3.0),
        );
        let u = Vector1::new(rng.uniform(-5.0, 5.0));
        let written = p.constrained_motion(0.0, &q, &v, &u).unwrap();
        let runtime = runtime_kkt(&q, &v, &u).unwrap();
        let scale = 1.0 + runtime.accelerations.amax().max(runtime.multipliers.amax());
        assert!((written.accelerations - runtime.accelerations).amax() < 1e-12 * scale);
        assert!((written.multipliers - runtime.multipliers).amax() < 1e-12 * scale);
        assert!((written.reactions - runtime.reactions).amax() < 1e-12 * scale);
    }
    // Crank, coupler and rocker in one line: the two rows of J are parallel.
    let straight = Vector3::new(0.0, 0.0, 0.0);
    let (z, u) = (Vector3::zeros(), Vector1::new(0.0));
    let written = p.constrained_motion(0.0, &straight, &z, &u).unwrap_err();
    let runtime = runtime_kkt(&straight, &z, &u).unwrap_err();
    assert_eq!(format!("{written:?}"), format!("{runtime:?}"));
    assert!(
        matches!(written, MassMatrixError::ConstraintRankDeficient { .. }),
        "{written:?}"
    );
}

#[test]
fn four_bar_runs_100_s_without_drift() {
    let p = FourBar::default();
    let motor = |_t: f64, _q: &Vector3<f64>, v: &Vector3<f64>| Vector1::new(50.0 * (3.0 - v[0]));
    let (q0, v0) = assemble(
        &p,
        0.0,
        &Vector3::new(0.0, 0.5, -1.8),
        &Vector3::new(1.0, 0.0, 0.0),
        &[0],
        1e-13,
    )
    .unwrap();
    let settings = RunSettings {
        method: Method::dopri5(1e-10, 1e-12),
        t0: 0.0,
        t_end: 100.0,
        segment: 0.05,
        projection: Projection::default(),
    };
    let run = solve_projected(&p, &motor, q0, v0, &settings).unwrap();
    assert_eq!(run.rows.len(), 2001);
    let phi = run.max_of(|r| r.position_residual);
    let vel = run.max_of(|r| r.velocity_residual);
    let drift = run.max_of(|r| r.drift);
    let balance = run.max_of(|r| r.energy_balance.abs());
    assert!(phi < 1e-10, "max |φ| = {phi:e}");
    assert!(vel < 1e-10, "max |J q̇ + c| = {vel:e}");
    // The projection is needed: the integrator alone drifts (but only by
    // its tolerance's order within a segment).
    assert!(drift > 0.0 && drift < 1e-6, "drift per segment {drift:e}");
    assert!(balance < 1e-6, "max |E − E0 − W| = {balance:e}");
    // The motor holds the crank near 3 rad/s, so it turns ~48 times.
    let last = run.rows.last().unwrap();
    assert!(last.q[0] > 250.0, "crank at {} rad", last.q[0]);
    // The rocker rocks: its angle stays in a band (Grashof crank-rocker).
    let (lo, hi) = run.rows.iter().fold((f64::MAX, f64::MIN), |(lo, hi), r| {
        (lo.min(r.q[2]), hi.max(r.q[2]))
    });
    assert!(hi - lo < std::f64::consts::PI, "rocker band {lo}..{hi}");
}

/// The Cartesian pendulum against the angle pendulum over 10 s from 1.2 rad
/// at rest: x = l sin θ, y = −l cos θ within 1e-8 m. Both runs are DOPRI5 at
/// rtol 1e-12; the period is about 2.5 s, so 4 periods of phase error at
/// ~1e-11 per step leave well under 1e-8.
#[test]
fn cartesian_pendulum_matches_angle_pendulum() {
    let angle = AnglePendulum {
        m: PENDULUM.m,
        l: PENDULUM.l,
        g: PENDULUM.g,
    };
    let th0: f64 = 1.2;
    let solver = Solver::builder()
        .method(Method::dopri5(1e-12, 1e-14))
        .t_span(0.0, 10.0)
        .output_dt(0.05)
        .build()
        .unwrap();
    let (reference, _) = solver
        .solve_collect(&angle, &NoInput, Vector1::new(th0), Vector1::new(0.0))
        .unwrap();
    let q0 = Vector2::new(PENDULUM.l * th0.sin(), -PENDULUM.l * th0.cos());
    let settings = RunSettings {
        method: Method::dopri5(1e-12, 1e-14),
        t0: 0.0,
        t_end: 10.0,
        segment: 0.05,
        projection: Projection::default(),
    };
    let run = solve_projected(&PENDULUM, &NoInput, q0, Vector2::zeros(), &settings).unwrap();
    assert_eq!(run.rows.len(), reference.len());
    let mut worst: f64 = 0.0;
    for (r, s) in run.rows.iter().zip(&reference) {
        assert_eq!(r.t, s.t);
        let (x, y) = (PENDULUM.l * s.q[0].sin(), -PENDULUM.l * s.q[0].cos());
        worst = worst.max((r.q[0] - x).abs()).max((r.q[1] - y).abs());
        // λ is the rod tension over 2l: T = 2 l λ... with the sign of
        // φ = x² + y² − l², Q_c = −2λ (x, y) points inwards when λ > 0.
        assert!(r.multipliers[0] > 0.0);
    }
    assert!(worst < 1e-8, "max position difference {worst:e} m");
    // The rod tension, from λ: |Q_c| = 2 λ l = m (v²/l − g·(r/l)) with the
    // bob's speed v² = 2 g l (cos θ − cos θ₀) (energy conservation): at
    // each row, within 1e-8 N.
    for r in &run.rows {
        let cos = -r.q[1] / PENDULUM.l;
        let v2 = 2.0 * PENDULUM.g * PENDULUM.l * (cos - th0.cos());
        let tension = PENDULUM.m * (v2 / PENDULUM.l + PENDULUM.g * cos);
        let got = 2.0 * r.multipliers[0] * PENDULUM.l;
        assert!((got - tension).abs() < 1e-8, "tension {got} vs {tension}");
    }
}

/// The slider-crank pushed by a piston force against the one-coordinate
/// model written out by hand: the crank angle within 1e-9 rad over 10 s
/// (the figure). The difference is the integrators' error, not the
/// models': it scales with the tolerance (with both runs at one rtol:
/// 1.0e-8 rad at 1e-12, 2.0e-9 at 1e-13, and at 1e-14 round-off's floor,
/// 1.2e-9 with DOPRI5's logarithmic step controller and 4.6e-10 with the
/// powers it replaced, the step sizes differing in their last bits), so the
/// constrained run is at DOPRI5 rtol 1e-14 and the reference, one
/// coordinate and cheap, at 1e-15: 1.4e-10 rad, measured.
#[test]
fn slider_crank_matches_the_reduced_model() {
    const RTOL: f64 = 1e-14;
    const REFERENCE_RTOL: f64 = 1e-15;
    let p = SliderCrank::default();
    let th0 = 0.3;
    let (phi0, s0) = p.closed(th0);
    // The piston pushes while the slider moves out, and gravity loads the
    // crank and rod.
    let force = |t: f64| Vector1::new(-20.0 * (2.0 * t).sin());
    let (q0, v0) = assemble(
        &p,
        0.0,
        &Vector3::new(th0, phi0 + 0.05, s0 - 0.01),
        &Vector3::new(4.0, 0.0, 0.0),
        &[0],
        1e-14,
    )
    .unwrap();
    assert!((q0[1] - phi0).abs() < 1e-13 && (q0[2] - s0).abs() < 1e-13);
    let reduced = ReducedSliderCrank(p);
    let input3 = |t: f64, _q: &Vector3<f64>, _v: &Vector3<f64>| force(t);
    let input1 = |t: f64, _q: &Vector1<f64>, _v: &Vector1<f64>| force(t);
    // Both runs are one DOPRI5 run each, with the samples every 0.02 s read
    // off the dense output (the projected run interpolates its rows too,
    // then projects them), so the two see the same kind of error.
    let solver = Solver::builder()
        .method(Method::dopri5(REFERENCE_RTOL, 1e-15))
        .t_span(0.0, 10.0)
        .output_dt(0.02)
        .build()
        .unwrap();
    let (samples, _) = solver
        .solve_collect(&reduced, &input1, Vector1::new(th0), Vector1::new(v0[0]))
        .unwrap();
    let reference: Vec<_> = samples.into_iter().skip(1).collect();
    let settings = RunSettings {
        method: Method::dopri5(RTOL, 1e-15),
        t0: 0.0,
        t_end: 10.0,
        segment: 0.02,
        projection: Projection::default(),
    };
    let run = solve_projected(&p, &input3, q0, v0, &settings).unwrap();
    assert_eq!(run.rows.len(), reference.len() + 1);
    let mut worst: f64 = 0.0;
    for (r, s) in run.rows[1..].iter().zip(&reference) {
        assert_eq!(r.t, s.t);
        worst = worst.max((r.q[0] - s.q[0]).abs());
    }
    assert!(worst < 1e-9, "crank angle differs by {worst:e} rad");
    // It is not a trivial motion: the crank turns.
    let last = run.rows.last().unwrap();
    assert!((last.q[0] - th0).abs() > 1.0, "crank at {}", last.q[0]);
    // The work of the piston force balances the energy (ideal constraints).
    let balance = run.max_of(|r| r.energy_balance.abs());
    assert!(balance < 1e-8, "max |E − E0 − W| = {balance:e}");
}

/// A linkage stretched straight (all three bars along the ground line) has
/// a Jacobian of rank 1 (its x row, ∂/∂θᵢ of Σ Lᵢ cos θᵢ, vanishes): the
/// constrained accelerations are an error naming the dependent row, never NaN, and an integration starting there fails
/// with the time and state.
#[test]
fn rank_deficient_jacobian_is_an_error() {
    let p = FourBar {
        a: 1.0,
        b: 2.0,
        c: 1.5,
        d: 4.5,
        ..FourBar::default()
    };
    let q = Vector3::zeros();
    assert!(p.constraint_residual(0.0, &q).amax() < 1e-15);
    let e = p
        .constrained_motion(0.0, &q, &Vector3::zeros(), &Vector1::new(1.0))
        .unwrap_err();
    assert!(
        matches!(e, MassMatrixError::ConstraintRankDeficient { row: 0, .. }),
        "{e:?}"
    );
    assert!(e.to_string().contains("lost rank"), "{e}");
    let adapter = ConstrainedSystem::<_, 2>::new(&p);
    let solver = Solver::builder()
        .rk4(0.01)
        .t_span(0.0, 1.0)
        .build()
        .unwrap();
    let torque = |_t: f64, _q: &Vector3<f64>, _v: &Vector3<f64>| Vector1::new(1.0);
    let err = solver
        .solve_collect(&adapter, &torque, q, Vector3::zeros())
        .unwrap_err();
    let text = err.to_string();
    assert!(
        text.contains("lost rank") && text.contains("t = 0"),
        "{text}"
    );
    // The Cartesian pendulum at the pivot (x = y = 0) likewise, at row 0.
    let e = PENDULUM
        .constrained_motion(0.0, &Vector2::zeros(), &Vector2::zeros(), &SVector::zeros())
        .unwrap_err();
    assert!(matches!(
        e,
        MassMatrixError::ConstraintRankDeficient { row: 0, .. }
    ));
    // A NaN or an infinity in the state, the input or a parameter is
    // `NonFinite`, never a NaN result nor a rank error.
    let q = Vector3::new(0.3, 0.5, -1.8);
    let four_bar = FourBar::default();
    let bad = [
        (Vector3::new(f64::NAN, 0.5, -1.8), Vector3::zeros(), 1.0),
        (q, Vector3::new(0.0, f64::INFINITY, 0.0), 1.0),
        (q, Vector3::zeros(), f64::NAN),
    ];
    for (q, v, u) in bad {
        let e = four_bar
            .constrained_motion(0.0, &q, &v, &Vector1::new(u))
            .unwrap_err();
        assert_eq!(e, MassMatrixError::NonFinite, "{q} {v} {u}");
    }
    let heavy = FourBar {
        m2: f64::INFINITY,
        ..FourBar::default()
    };
    let e = heavy
        .constrained_motion(0.0, &q, &Vector3::zeros(), &Vector1::new(1.0))
        .unwrap_err();
    assert_eq!(e, MassMatrixError::NonFinite);
}

/// A four-bar whose coupler and rocker (b + c = 2) cannot reach from the
/// crank tip at θ₁ = π, (−1, 0), to D = (2.9, 0), 3.9 away: assembly fails
/// and says by how much the loop stays open (3.9 − 2 = 1.9 m at best, along
/// x).
#[test]
fn unassemblable_start_says_by_how_much() {
    let p = FourBar {
        a: 1.0,
        b: 1.0,
        c: 1.0,
        d: 2.9,
        ..FourBar::default()
    };
    let e = assemble(
        &p,
        0.0,
        &Vector3::new(std::f64::consts::PI, 0.3, -0.3),
        &Vector3::zeros(),
        &[0],
        1e-12,
    )
    .unwrap_err();
    match &e {
        AssemblyError::NotClosed {
            residual, worst, ..
        } => {
            // Gauss–Newton reaches the least-squares point, the chain
            // stretched towards D, to 1e-6 m.
            assert!((residual - 1.9).abs() < 1e-6, "{e}");
            assert_eq!(*worst, 0);
        }
        other => panic!("{other}"),
    }
    assert!(e.to_string().contains("do not close"), "{e}");
    // A fixed index out of range is an error too.
    let e = assemble(&p, 0.0, &Vector3::zeros(), &Vector3::zeros(), &[3], 1e-12).unwrap_err();
    assert!(matches!(e, AssemblyError::BadIndex { index: 3, n: 3 }));
}

/// A projection allowed no iteration from a state off the constraints does
/// not converge: an error with the time, the residual and the state.
#[test]
fn projection_that_does_not_converge_is_an_error() {
    let settings = Projection {
        position_tolerance: 1e-13,
        max_iterations: 0,
    };
    let q = Vector2::new(0.5, -1.0);
    let e = project(&PENDULUM, 2.5, &q, &Vector2::zeros(), &settings).unwrap_err();
    match &e {
        ProjectionError::NotConverged { t, residual, .. } => {
            assert_eq!(*t, 2.5);
            assert!((residual - (1.25 - 1.69f64).abs()).abs() < 1e-12);
        }
        other => panic!("{other}"),
    }
    assert!(e.to_string().contains("t = 2.5"), "{e}");
    // With iterations, Newton converges quadratically: a handful.
    let p = project(
        &PENDULUM,
        0.0,
        &q,
        &Vector2::new(1.0, 1.0),
        &Projection::default(),
    )
    .unwrap();
    assert!(p.iterations <= 6, "{} iterations", p.iterations);
    assert!(PENDULUM.constraint_residual(0.0, &p.q).amax() < 1e-13);
    assert!(PENDULUM.velocity_residual(0.0, &p.q, &p.v).amax() < 1e-13);
    // And a run whose projection cannot converge stops with that error.
    let run = solve_projected(
        &PENDULUM,
        &NoInput,
        q,
        Vector2::zeros(),
        &RunSettings {
            method: Method::Rk4 { dt: 0.01 },
            t0: 0.0,
            t_end: 1.0,
            segment: 0.1,
            projection: settings,
        },
    );
    assert!(matches!(run, Err(ConstrainedRunError::Projection(_))));
}

/// The CSV of a constrained run: the header names the residuals, the
/// multipliers and the reactions, and a row per output.
#[test]
fn csv_has_the_diagnostics() {
    let path = support::temp_path("constraints", "csv");
    let _cleanup = support::Cleanup(vec![path.clone()]);
    let q0 = Vector2::new(PENDULUM.l * 0.5f64.sin(), -PENDULUM.l * 0.5f64.cos());
    let settings = RunSettings {
        method: Method::dopri5(1e-10, 1e-12),
        t0: 0.0,
        t_end: 1.0,
        segment: 0.1,
        projection: Projection::default(),
    };
    let run = solve_projected(&PENDULUM, &NoInput, q0, Vector2::zeros(), &settings).unwrap();
    write_csv::<CartesianPendulum, 2, 0, 1>(&path, &run.rows).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "t,x,y,x_dot,y_dot,work,energy,energy_balance,position_residual,velocity_residual,\
         drift,lambda[0],reaction_x,reaction_y"
    );
    assert_eq!(lines.count(), 11);
}

/// The generated constants: the constraints as text, the holonomic count.
#[test]
fn constants_describe_the_constraints() {
    assert_eq!(FourBar::HOLONOMIC, 2);
    assert_eq!(<FourBar as Constrained<3, 1, 2>>::CONSTRAINTS.len(), 2);
    assert!(FourBar::CONSTRAINTS[0].starts_with("phi[0] = "));
    assert!(
        CartesianPendulum::EQUATIONS.contains("phi[0] = "),
        "{}",
        CartesianPendulum::EQUATIONS
    );
    // System is still implemented, unconstrained.
    let m = <FourBar as System<3, 1>>::mass_matrix(&FourBar::default(), 0.0, &Vector3::zeros());
    assert!(m[(0, 0)] > 0.0);
}

/// The rolling disk (two nonholonomic constraints) in steady rolling on a
/// circle of radius ρ = 0.5 m at lean −0.25 rad, with the turn rate from
/// the closed-form Newton–Euler balance ([`RollingDisk::steady_turn`]):
/// the constrained accelerations of lean, heading and spin vanish (to
/// rounding: 1e-12 on accelerations whose terms are of order 10 m/s²), the
/// contact point's is the centripetal ρ Ω², and a 10 s run keeps the lean,
/// the turn rate and the circle within 1e-10 (measured: 2e-14 at rtol
/// 1e-12; the margin is for the growth of errors along a motion that is
/// only neutrally stable).
#[test]
fn rolling_disk_turns_steadily_at_the_closed_form_rate() {
    let disk = RollingDisk {
        m: 0.3,
        r: 0.1,
        g: 9.81,
    };
    let (rho, theta0) = (0.5, -0.25);
    let (omega, spin) = disk.steady_turn(rho, theta0).unwrap();
    let q0 = SVector::<f64, 5>::from([0.0, -rho, 0.0, theta0, 0.0]);
    let v0 = SVector::<f64, 5>::from([rho * omega, 0.0, omega, 0.0, spin]);
    assert!(disk.velocity_residual(0.0, &q0, &v0).amax() < 1e-15);
    assert_eq!(RollingDisk::HOLONOMIC, 0);
    let m = disk
        .constrained_motion(0.0, &q0, &v0, &SVector::zeros())
        .unwrap();
    let a = m.accelerations;
    assert!(
        a[2].abs() < 1e-12 && a[3].abs() < 1e-12 && a[4].abs() < 1e-12,
        "{a}"
    );
    assert!(
        a[0].abs() < 1e-12 && (a[1] - rho * omega * omega).abs() < 1e-12,
        "{a}"
    );
    // A slightly different lean is not steady at this rate: the check can
    // fail.
    let q1 = SVector::<f64, 5>::from([0.0, -rho, 0.0, theta0 + 0.01, 0.0]);
    let m1 = disk
        .constrained_motion(0.0, &q1, &v0, &SVector::zeros())
        .unwrap();
    assert!(m1.accelerations[3].abs() > 1e-3);
    let settings = RunSettings {
        method: Method::dopri5(1e-12, 1e-14),
        t0: 0.0,
        t_end: 10.0,
        segment: 0.05,
        projection: Projection::default(),
    };
    let run = solve_projected(&disk, &NoInput, q0, v0, &settings).unwrap();
    for r in &run.rows {
        let radius = (r.q[0] * r.q[0] + r.q[1] * r.q[1]).sqrt();
        assert!(
            (r.q[3] - theta0).abs() < 1e-10,
            "lean {} at t = {}",
            r.q[3],
            r.t
        );
        assert!(
            (r.v[2] - omega).abs() < 1e-10,
            "turn rate {} at t = {}",
            r.v[2],
            r.t
        );
        assert!(
            (radius - rho).abs() < 1e-10,
            "radius {radius} at t = {}",
            r.t
        );
        assert!(r.velocity_residual < 1e-12);
        assert!(r.energy_balance.abs() < 1e-9);
    }
    // It went around: Ω·10 s of heading.
    assert!((run.rows.last().unwrap().q[2] - 10.0 * omega).abs() < 1e-6);
}

/// The brick-rod with its rods' lower ends joined by a bar (a
/// parallelogram) from an asymmetric guess (θ₁ = 2e-3, θ₂ = 0 rad): assembly
/// makes it symmetric, and the motion is the symmetric mode alone, whose
/// period, measured between zero crossings of θ₁ (linear interpolation
/// across a crossing errs by O(h³) there, since θ̈ = 0 at θ = 0), is the
/// rigid-body closed form within 1e-6 relative; the amplitude's
/// nonlinear correction, θ₀²/16 ≈ 6e-8, is below it. The antisymmetric mode
/// of the free rods has a period over 1 % away, so a run that kept any of it
/// would fail.
#[test]
fn parallelogram_brick_rod_keeps_only_the_symmetric_mode() {
    let p = ParallelBrickRods::from(lagrangian_models::brick_rod::BrickRodParams::default());
    let (q0, v0) = assemble(
        &p,
        0.0,
        &Vector3::new(0.0, 2e-3, 0.0),
        &Vector3::zeros(),
        &[0, 1],
        1e-15,
    )
    .unwrap();
    assert!((q0[2] - q0[1]).abs() < 1e-15 && q0[1] == 2e-3);
    let settings = RunSettings {
        method: Method::dopri5(1e-12, 1e-15),
        t0: 0.0,
        t_end: 20.0,
        segment: 0.002,
        projection: Projection::default(),
    };
    let run = solve_projected(&p, &NoInput, q0, v0, &settings).unwrap();
    let mut crossings = Vec::new();
    for w in run.rows.windows(2) {
        let (a, b) = (w[0].q[1], w[1].q[1]);
        if a > 0.0 && b <= 0.0 || a < 0.0 && b >= 0.0 {
            crossings.push(w[0].t + (w[1].t - w[0].t) * a / (a - b));
        }
        assert!((w[1].q[1] - w[1].q[2]).abs() < 1e-14);
    }
    let half_periods = crossings.len() - 1;
    let period = 2.0 * (crossings[half_periods] - crossings[0]) / half_periods as f64;
    let expected = p.symmetric_period();
    assert!(
        ((period - expected) / expected).abs() < 1e-6,
        "period {period} s vs closed form {expected} s"
    );
    let anti = p.antisymmetric_period();
    assert!(
        ((anti - expected) / expected).abs() > 0.01,
        "{anti} vs {expected}"
    );
    // The symmetric mode moves the brick (its momentum balances the rods).
    let swing = run.max_of(|r| r.q[0].abs());
    assert!(swing > 1e-4, "brick swing {swing}");
    assert!(run.max_of(|r| r.energy_balance.abs()) < 1e-12);
}

/// A rheonomic constraint (the pendulum's pivot driven along x): c = φ_t
/// against a central difference of φ in t, and γ against central
/// differences of J q̇ + c along (1, q̇) in (t, q), both within 1e-8
/// relative (h = 1e-5: truncation ~1e-10, rounding ~1e-11). Then the run
/// against the same pendulum in its angle, written out by hand: with the
/// pivot at x_p(t), l θ̈ = −g sin θ − ẍ_p cos θ; θ = atan2(x − x_p, −y)
/// within 1e-8 rad over 10 s (DOPRI5 rtol 1e-12 both).
#[test]
fn driven_pivot_is_a_rheonomic_constraint() {
    let p = DrivenPendulum {
        m: 0.4,
        l: 0.8,
        g: 9.81,
        amp: 0.1,
        omega: 5.0,
    };
    let mut rng = SplitMix64(7);
    let h = 1e-5;
    for _ in 0..20 {
        let t = rng.uniform(0.0, 3.0);
        let q: Vector2<f64> = rng.vector(-1.0, 1.0);
        let v: Vector2<f64> = rng.vector(-2.0, 2.0);
        let dphi =
            (p.constraint_residual(t + h, &q) - p.constraint_residual(t - h, &q)) / (2.0 * h);
        let c = p.constraint_bias(t, &q);
        assert!((dphi - c).amax() < 1e-8 * (1.0 + c.amax()), "{dphi} vs {c}");
        let w = |s: f64| p.velocity_residual(t + s, &(q + s * v), &v);
        let fd = (w(h) - w(-h)) / (2.0 * h);
        let gamma = p.constraint_gamma(t, &q, &v);
        assert!(
            (fd + gamma).amax() < 1e-8 * (1.0 + gamma.amax()),
            "{fd} vs −{gamma}"
        );
    }
    // The run, from θ = 0.4 rad with the pivot at rest at t = 0 (ẋ_p = aω).
    let th0: f64 = 0.4;
    let q0 = Vector2::new(p.l * th0.sin(), -p.l * th0.cos());
    let v0 = Vector2::new(p.amp * p.omega, 0.0);
    assert!(p.velocity_residual(0.0, &q0, &v0).amax() < 1e-15);
    let angle = |t: f64, q: &Vector1<f64>, v: &Vector1<f64>| {
        let xpp = -p.amp * p.omega * p.omega * (p.omega * t).sin();
        Vector2::new(v[0], (-p.g * q[0].sin() - xpp * q[0].cos()) / p.l)
    };
    // RK4 at 1e-4 s for the angle ODE (error ~ (ωh)⁴ per unit time ≈ 1e-13).
    let (mut th, mut om, dt) = (Vector1::new(th0), Vector1::new(0.0), 1e-4);
    let settings = RunSettings {
        method: Method::dopri5(1e-12, 1e-14),
        t0: 0.0,
        t_end: 10.0,
        segment: 0.01,
        projection: Projection::default(),
    };
    let run = solve_projected(&p, &NoInput, q0, v0, &settings).unwrap();
    let mut k = 0u64;
    let mut worst: f64 = 0.0;
    for r in &run.rows[1..] {
        while k < (r.t / dt).round() as u64 {
            let t = k as f64 * dt;
            let k1 = angle(t, &th, &om);
            let k2 = angle(
                t + dt / 2.0,
                &(th + dt / 2.0 * Vector1::new(k1[0])),
                &(om + dt / 2.0 * Vector1::new(k1[1])),
            );
            let k3 = angle(
                t + dt / 2.0,
                &(th + dt / 2.0 * Vector1::new(k2[0])),
                &(om + dt / 2.0 * Vector1::new(k2[1])),
            );
            let k4 = angle(
                t + dt,
                &(th + dt * Vector1::new(k3[0])),
                &(om + dt * Vector1::new(k3[1])),
            );
            th[0] += dt / 6.0 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]);
            om[0] += dt / 6.0 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]);
            k += 1;
        }
        let xp = p.amp * (p.omega * r.t).sin();
        let got = (r.q[0] - xp).atan2(-r.q[1]);
        worst = worst.max((got - th[0]).abs());
        assert!(r.position_residual < 1e-12);
    }
    assert!(worst < 1e-8, "angle differs by {worst:e} rad");
}

/// The documented errors of assembly and of a constrained run that no other
/// test reaches (issue 29): velocities that the free coordinates cannot
/// satisfy, settings that are not a run, and an output row whose motion
/// cannot be solved, each with what, where and when.
#[test]
fn velocities_settings_and_motion_errors_say_which() {
    let p = FourBar::default();
    let (q, _) = assemble(
        &p,
        0.0,
        &Vector3::new(0.0, 0.5, -1.8),
        &Vector3::new(1.0, 0.0, 0.0),
        &[0],
        1e-13,
    )
    .unwrap();
    // The loop closes with q₀ and q₁ fixed, but two velocity constraints
    // cannot be met by q̇₂ alone.
    let e = assemble(&p, 0.5, &q, &Vector3::new(1.0, 0.0, 0.0), &[0, 1], 1e-12).unwrap_err();
    let AssemblyError::Velocities { t, q: at, source } = &e else {
        panic!("{e}")
    };
    assert_eq!(*t, 0.5);
    assert_eq!(at.as_slice(), q.as_slice());
    assert!(
        matches!(source, MassMatrixError::ConstraintRankDeficient { .. }),
        "{source:?}"
    );
    assert!(
        e.to_string()
            .starts_with("cannot assemble the velocities at t = 0.5 s"),
        "{e}"
    );
    // Settings that are not a run.
    let motor = |_t: f64, _q: &Vector3<f64>, _v: &Vector3<f64>| Vector1::new(1.0);
    let good = RunSettings {
        method: Method::Rk4 { dt: 0.01 },
        t0: 0.0,
        t_end: 1.0,
        segment: 0.1,
        projection: Projection::default(),
    };
    for (bad, says) in [
        (
            RunSettings { t_end: 0.0, ..good },
            "need t0 < t_end and a positive segment (t0 = 0, t_end = 0, segment = 0.1)",
        ),
        (
            RunSettings {
                segment: 0.0,
                ..good
            },
            "segment = 0)",
        ),
        (
            RunSettings {
                segment: f64::NAN,
                ..good
            },
            "segment = NaN)",
        ),
        (
            RunSettings {
                segment: 1e-10,
                ..good
            },
            "10000000000 segments: at most 1e9",
        ),
    ] {
        let e = solve_projected(&p, &motor, q, Vector3::zeros(), &bad).unwrap_err();
        assert!(matches!(e, ConstrainedRunError::Invalid(_)), "{e}");
        assert!(e.to_string().contains(says), "{e}");
    }
    // An input that is NaN from the start: the first row's motion cannot be
    // solved, at t0 with the (projected) state.
    let nan = |_t: f64, _q: &Vector3<f64>, _v: &Vector3<f64>| Vector1::new(f64::NAN);
    let e = solve_projected(
        &p,
        &nan,
        q,
        Vector3::zeros(),
        &RunSettings {
            t0: 0.25,
            t_end: 1.0,
            ..good
        },
    )
    .unwrap_err();
    let ConstrainedRunError::Motion { t, state, source } = &e else {
        panic!("{e}")
    };
    assert_eq!(*t, 0.25);
    assert_eq!(state.len(), 6);
    assert!(
        (state[0] - q[0]).abs() < 1e-12 && state[3..] == [0.0; 3],
        "{state:?}"
    );
    assert_eq!(*source, MassMatrixError::NonFinite);
    assert!(
        e.to_string()
            .starts_with("the constrained motion failed at t = 0.25 s"),
        "{e}"
    );
}
