//! Hardening of the runtime's constrained systems on bad and extreme input
//! (issue 29): a rank-deficient constraint Jacobian (the four-bar at its
//! Grashof limit), `assemble`'s tolerance and guess, and the work of a
//! driven constraint in the energy balance.

use std::f64::consts::PI;

use lagrangian::nalgebra::{Vector1, Vector2, Vector3};
use lagrangian::runtime::MassMatrixError;
use lagrangian::runtime::constraint::{
    AssemblyError, Constrained, ConstrainedRunError, Projection, ProjectionError, RunSettings,
    assemble, solve_kkt, solve_projected,
};
use lagrangian::runtime::input::NoInput;
use lagrangian::runtime::integrate::{Method, SimError};
use lagrangian_models::linkages::{DrivenPendulum, FourBar, four_bar_motor};

/// The four-bar at its Grashof limit, a + d = b + c (1 + 6 = 4 + 3): at
/// crank angle π the crank, coupler and rocker are collinear, the first row
/// of J, [−a sin θ₁, −b sin θ₂, −c sin θ₃], is zero but for sin π = 1.2e-16,
/// and the linkage can change branch there.
fn limit() -> FourBar {
    FourBar {
        d: 6.0,
        ..FourBar::default()
    }
}

/// Assembled at crank angle `th1` (the coupler and rocker from a guess on
/// the elbow-down branch), crank turning at 1 rad/s.
fn assembled(p: &FourBar, th1: f64) -> (Vector3<f64>, Vector3<f64>) {
    assemble(
        p,
        0.0,
        &Vector3::new(th1, 0.5, -1.8),
        &Vector3::new(1.0, 0.0, 0.0),
        &[0],
        1e-13,
    )
    .unwrap()
}

// Before the fix both solves returned Ok with q̈ of order 1e15 (the first
// row's pivot, 7.4e-33, is the whole of its own diagonal entry, so the
// relative test passed; seen failing). Now the pivot is measured against
// S's largest diagonal entry too: 7.4e-33 / 26 is far below 1e-12, and both
// the written-out solve and `solve_kkt` refuse row 0.
#[test]
fn a_four_bar_at_its_grashof_limit_is_rank_deficient() {
    let p = limit();
    let q = Vector3::new(PI, 0.0, 0.0);
    let v = Vector3::new(1.0, -0.25, 1.0 / 3.0);
    let u = Vector1::new(0.0);
    assert!(p.constraint_residual(0.0, &q).amax() < 1e-15);
    let written = p.constrained_motion(0.0, &q, &v, &u);
    assert!(
        matches!(
            written,
            Err(MassMatrixError::ConstraintRankDeficient { row: 0, pivot }) if pivot < 1e-30
        ),
        "{written:?}"
    );
    let (m, f) = p.mass_matrix_and_forcing(0.0, &q, &v, &u);
    let runtime = solve_kkt(
        m,
        f,
        &p.constraint_jacobian(0.0, &q),
        &p.constraint_gamma(0.0, &q, &v),
    );
    assert_eq!(runtime.unwrap_err(), written.unwrap_err());
    // Away from it the same linkage is regular: 0.1 rad before the toggle
    // the first row is a sin 0.1 ≈ 0.1 long, its relative pivot about
    // 1e-3, and both solves agree with M q̈ + Jᵀ λ = f to round-off.
    let (q, v) = assembled(&p, PI - 0.1);
    let motion = p.constrained_motion(0.0, &q, &v, &u).unwrap();
    let (m, f) = p.mass_matrix_and_forcing(0.0, &q, &v, &u);
    let j = p.constraint_jacobian(0.0, &q);
    let residual = m * motion.accelerations + j.transpose() * motion.multipliers - f;
    assert!(residual.amax() < 1e-9 * (1.0 + f.amax()), "{residual}");
    let runtime = solve_kkt(m, f, &j, &p.constraint_gamma(0.0, &q, &v)).unwrap();
    assert!((runtime.accelerations - motion.accelerations).amax() < 1e-9);
}

// Driven by the crank motor (3 rad/s) from crank angle 0, the linkage
// reaches the collinear configuration near t = 1.05 s. Before the fix the
// run succeeded through it, switching branch (seen failing: `Ok` to 3 s);
// now it stops there with an error value naming the time and the state,
// whose crank angle is π to within 1e-3 rad.
#[test]
fn a_run_through_the_collinear_configuration_is_an_error() {
    let p = limit();
    let (q0, v0) = assembled(&p, 0.0);
    let settings = RunSettings {
        method: Method::dopri5(1e-10, 1e-12),
        t0: 0.0,
        t_end: 3.0,
        segment: 0.01,
        projection: Projection::default(),
    };
    let err = solve_projected(&p, &four_bar_motor::<3>, q0, v0, &settings).unwrap_err();
    let message = err.to_string();
    let (t, state) = match err {
        ConstrainedRunError::Projection(ProjectionError::Jacobian {
            t,
            state,
            source: MassMatrixError::ConstraintRankDeficient { row: 0, .. },
        }) => (t, state),
        ConstrainedRunError::Integration(run) => match run.error {
            SimError::MassMatrix {
                t,
                state,
                source: MassMatrixError::ConstraintRankDeficient { row: 0, .. },
                ..
            } => (t, state),
            other => panic!("{other}"),
        },
        ConstrainedRunError::Motion {
            t,
            state,
            source: MassMatrixError::ConstraintRankDeficient { row: 0, .. },
        } => (t, state),
        other => panic!("{other}"),
    };
    assert!(t > 0.5 && t < 2.0, "{message}");
    assert_eq!(state.len(), 6);
    assert!((state[0] - PI).abs() < 1e-3, "{message}");
    assert!(message.contains("lost rank"), "{message}");
}

// `assemble` refuses what it cannot have solved: before the fix a NaN or +∞
// tolerance returned Ok with the unassembled guess, a NaN guess Ok with NaN,
// and −1 claimed the loop does not close (seen failing).
#[test]
fn assemble_validates_its_tolerance_and_guess() {
    let p = FourBar::default();
    let (q, v) = (Vector3::new(0.3, 0.5, -1.8), Vector3::new(1.0, 0.0, 0.0));
    for tolerance in [f64::NAN, f64::INFINITY, -1.0, 0.0, f64::NEG_INFINITY] {
        let err = assemble(&p, 0.0, &q, &v, &[0], tolerance).unwrap_err();
        match err {
            AssemblyError::BadTolerance { tolerance: t } => {
                assert!(t.is_nan() == tolerance.is_nan() && (t.is_nan() || t == tolerance))
            }
            other => panic!("{tolerance}: {other}"),
        }
        assert!(err_text(&p, &q, &v, tolerance).contains("tolerance"));
    }
    let bad = [
        ("q_guess", Vector3::new(0.3, f64::NAN, -1.8), v, 0.0, 1),
        ("v_guess", q, Vector3::new(1.0, 0.0, f64::INFINITY), 0.0, 2),
        ("t", q, v, f64::NAN, 0),
    ];
    for (argument, q, v, t, index) in bad {
        let err = assemble(&p, t, &q, &v, &[0], 1e-13).unwrap_err();
        assert!(
            matches!(
                err,
                AssemblyError::NotFinite { argument: a, index: i, .. } if a == argument && i == index
            ),
            "{argument}: {err}"
        );
        assert!(
            err.to_string().contains(&format!("{argument}[{index}]")),
            "{err}"
        );
    }
    // The valid call closes the loop.
    let (q, _) = assemble(&p, 0.0, &q, &v, &[0], 1e-13).unwrap();
    assert!(p.constraint_residual(0.0, &q).amax() <= 1e-13);
}

fn err_text(p: &FourBar, q: &Vector3<f64>, v: &Vector3<f64>, tolerance: f64) -> String {
    assemble(p, 0.0, q, v, &[0], tolerance)
        .unwrap_err()
        .to_string()
}

// The pendulum whose pivot is driven along x: its constraint does work on
// it (Q_c · q̇ = λ · φ_t ≠ 0), which W now counts, so E − E₀ − W closes.
// Before the fix the balance of this run was off by the constraint's work,
// up to |W| = 0.51 J (seen failing); now max |E − E₀ − W| over 10 s at
// DOPRI5's rtol 1e-12 is 2.3e-12 J (measured; E is of order m g l = 3 J and
// W is integrated with the state to the run's tolerance), asserted at
// 1e-10 J, about 40 times that, with |W| itself over 0.1 J.
#[test]
fn a_driven_constraint_s_work_is_in_the_energy_balance() {
    // The generated impls: the four-bar's c is identically zero, the driven
    // pendulum's φ_t is not (checked when the test compiles).
    const { assert!(FourBar::WORKLESS && !DrivenPendulum::WORKLESS) };
    let p = DrivenPendulum {
        m: 0.4,
        l: 0.8,
        g: 9.81,
        amp: 0.1,
        omega: 5.0,
    };
    let th0: f64 = 0.4;
    let q0 = Vector2::new(p.l * th0.sin(), -p.l * th0.cos());
    let v0 = Vector2::new(p.amp * p.omega, 0.0);
    let settings = RunSettings {
        method: Method::dopri5(1e-12, 1e-14),
        t0: 0.0,
        t_end: 10.0,
        segment: 0.01,
        projection: Projection::default(),
    };
    let run = solve_projected(&p, &NoInput, q0, v0, &settings).unwrap();
    let balance = run.max_of(|r| r.energy_balance.abs());
    let work = run.max_of(|r| r.work.abs());
    println!("max |E − E0 − W| {balance:e} J, max |W| {work} J");
    assert!(balance < 1e-10, "{balance:e}");
    assert!(work > 0.1, "{work}");
}
