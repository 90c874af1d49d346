//! Every failure ends the run with the matching `SimError`, its time and
//! state, and never a panic.

use lagrangian_runtime::integrate::{Method, Output, Solver};
use lagrangian_runtime::test_systems::{FnSystem, HarmonicOscillator, ZeroInput};
use lagrangian_runtime::{MassMatrixError, Sample, integrate::SimError};
use nalgebra::SVector;

type V1 = SVector<f64, 1>;

fn s1(x: f64) -> V1 {
    V1::new(x)
}

const OSC: HarmonicOscillator = HarmonicOscillator {
    mass: 1.0,
    stiffness: 1.0,
};

const METHODS: [Method; 3] = [
    Method::Rk4 { dt: 0.01 },
    Method::Dopri5 {
        rtol: 1e-8,
        atol: 1e-8,
        initial_step: None,
        max_step: Some(0.01),
    },
    Method::GaussLegendre { dt: 0.01 },
];

fn solver(method: Method, t_end: f64) -> Solver {
    Solver::builder()
        .method(method)
        .t_span(0.0, t_end)
        .build()
        .unwrap()
}

// m(t) = 1 − t/2 reaches zero at t = 2: the error comes from the first stage
// at or after t = 2, so within one step (0.01) after it, with the stage state,
// and is reported at the last accepted time, at or before 2.
#[test]
fn singular_mass_matrix_is_reported_when_it_happens() {
    let system = FnSystem {
        mass: |t, _| 1.0 - 0.5 * t,
        force: |_, _| 0.0,
    };
    for method in METHODS {
        let err = solver(method, 5.0)
            .solve_collect(&system, &ZeroInput, s1(0.0), s1(1.0))
            .unwrap_err();
        let message = err.to_string();
        println!("{method:?}: {message}");
        match err {
            SimError::MassMatrix {
                t,
                state,
                stage,
                source: MassMatrixError::NotPositiveDefinite,
            } => {
                // The stage that failed, and the last accepted time before it.
                assert!((2.0..=2.01).contains(&stage.t), "stage t = {}", stage.t);
                assert!(t <= 2.0 && t <= stage.t, "t = {t}");
                assert_eq!((state.len(), stage.state.len()), (2, 2));
                assert!(
                    message.starts_with(
                        "mass matrix is not positive definite at a stage of the step from t = "
                    ) && message.contains("the stage at t = 2"),
                    "{message}"
                );
            }
            other => panic!("{method:?}: unexpected {other:?}"),
        }
    }
}

#[test]
fn nan_input_is_reported_with_its_time() {
    let input = |t: f64, _q: &V1, _v: &V1| s1(if t >= 0.5 { f64::NAN } else { 0.0 });
    for method in METHODS {
        let err = solver(method, 1.0)
            .solve_collect(&OSC, &input, s1(1.0), s1(0.0))
            .unwrap_err();
        println!("{method:?}: {err}");
        match err {
            SimError::NonFiniteInput { t, ref input, .. } => {
                assert!((0.5..=0.51).contains(&t), "t = {t}");
                assert!(input[0].is_nan());
                assert!(
                    err.to_string()
                        .starts_with("input is not finite at t = 0.5")
                );
            }
            other => panic!("{method:?}: unexpected {other:?}"),
        }
    }
}

fn invalid_option(builder: lagrangian_runtime::integrate::SolverBuilder) -> &'static str {
    match builder.build() {
        Err(SimError::InvalidOption { option, reason }) => {
            println!("{option}: {reason}");
            option
        }
        other => panic!("expected an invalid option, got {other:?}"),
    }
}

#[test]
fn invalid_options_are_named() {
    let b = || Solver::builder().t_span(0.0, 1.0);
    assert_eq!(invalid_option(Solver::builder().t_span(0.0, 1.0)), "method");
    assert_eq!(invalid_option(Solver::builder().rk4(0.1)), "t_span");
    for dt in [0.0, -0.1, f64::NAN, f64::INFINITY] {
        assert_eq!(invalid_option(b().rk4(dt)), "dt");
        assert_eq!(invalid_option(b().gauss_legendre(dt)), "dt");
        assert_eq!(invalid_option(b().rk4(0.1).output_dt(dt)), "output_dt");
    }
    assert_eq!(
        invalid_option(Solver::builder().rk4(0.1).t_span(1.0, 1.0)),
        "t_span"
    );
    assert_eq!(
        invalid_option(Solver::builder().rk4(0.1).t_span(1.0, 0.0)),
        "t_span"
    );
    assert_eq!(
        invalid_option(Solver::builder().rk4(0.1).t_span(0.0, f64::NAN)),
        "t_span"
    );
    for rtol in [0.0, -1e-6, 1e-20, f64::NAN] {
        assert_eq!(invalid_option(b().dopri5(rtol, 1e-6)), "rtol");
    }
    for atol in [-1e-6, f64::NAN, f64::INFINITY] {
        assert_eq!(invalid_option(b().dopri5(1e-6, atol)), "atol");
    }
    let dp = |h0, h_max| Method::Dopri5 {
        rtol: 1e-6,
        atol: 1e-6,
        initial_step: h0,
        max_step: h_max,
    };
    assert_eq!(
        invalid_option(b().method(dp(Some(0.0), None))),
        "initial_step"
    );
    assert_eq!(invalid_option(b().method(dp(None, Some(-1.0)))), "max_step");
    assert_eq!(invalid_option(b().rk4(0.1).max_steps(0)), "max_steps");
    assert_eq!(
        invalid_option(b().gauss_legendre(0.1).implicit_tolerance(0.0)),
        "implicit_tolerance"
    );
    assert_eq!(
        invalid_option(b().gauss_legendre(0.1).max_iterations(0)),
        "max_iterations"
    );
    assert_eq!(
        invalid_option(b().rk4(0.1).output_times(vec![0.5, 0.2])),
        "output_times"
    );
    assert_eq!(
        invalid_option(b().rk4(0.1).output_times(vec![0.5, 1.5])),
        "output_times"
    );
    assert_eq!(
        invalid_option(b().rk4(0.1).output_times(vec![f64::NAN])),
        "output_times"
    );
    // atol = 0 is allowed (pure relative control).
    assert!(b().dopri5(1e-6, 0.0).build().is_ok());
}

// q̈ = q² from q = 1 blows up in finite time (t* ≈ 2.97): DOPRI5 shrinks its
// step until it underflows; the fixed-step methods overflow to a non-finite
// state or forcing (which solve_spd reports as NonFinite), or (Gauss–Legendre)
// stop converging. Never a panic, and always before t_end = 10.
#[test]
fn blow_up_is_an_error_not_a_panic() {
    let system = FnSystem {
        mass: |_, _| 1.0,
        force: |_, q| q * q,
    };
    for method in METHODS {
        let err = solver(method, 10.0)
            .solve_collect(&system, &ZeroInput, s1(1.0), s1(0.0))
            .unwrap_err();
        println!("{method:?}: {err}");
        let t = err.time().unwrap();
        assert!(t > 2.5 && t < 3.5, "t = {t}");
        match (method, &err) {
            (Method::Dopri5 { .. }, SimError::StepSizeTooSmall { .. }) => {}
            (Method::Rk4 { .. }, SimError::NonFiniteState { .. })
            | (
                Method::Rk4 { .. },
                SimError::MassMatrix {
                    source: MassMatrixError::NonFinite,
                    ..
                },
            ) => {}
            (Method::GaussLegendre { .. }, SimError::NonFiniteState { .. })
            | (
                Method::GaussLegendre { .. },
                SimError::MassMatrix {
                    source: MassMatrixError::NonFinite,
                    ..
                },
            )
            | (Method::GaussLegendre { .. }, SimError::ImplicitNotConverged { .. }) => {}
            _ => panic!("{method:?}: unexpected {err:?}"),
        }
    }
}

// A stiff spring (ω = 1000) with h ω = 10: the fixed-point iteration diverges.
#[test]
fn implicit_iteration_failure_is_reported() {
    let stiff = HarmonicOscillator {
        mass: 1.0,
        stiffness: 1e6,
    };
    let err = solver(Method::GaussLegendre { dt: 0.01 }, 1.0)
        .solve_collect(&stiff, &ZeroInput, s1(1.0), s1(0.0))
        .unwrap_err();
    println!("{err}");
    assert!(
        matches!(err, SimError::ImplicitNotConverged { t, .. } if t == 0.0),
        "{err:?}"
    );
}

#[test]
fn step_budget_is_enforced() {
    for method in METHODS {
        let solver = Solver::builder()
            .method(method)
            .t_span(0.0, 1.0)
            .max_steps(10)
            .build()
            .unwrap();
        let err = solver
            .solve_collect(&OSC, &ZeroInput, s1(1.0), s1(0.0))
            .unwrap_err();
        println!("{method:?}: {err}");
        match err {
            SimError::MaxStepsExceeded {
                t, max_steps: 10, ..
            } => {
                assert!((t - 0.1).abs() < 1e-12, "t = {t}")
            }
            other => panic!("{method:?}: unexpected {other:?}"),
        }
    }
}

#[test]
fn sink_error_stops_the_run() {
    for method in METHODS {
        let mut rows = 0;
        let err = Solver::builder()
            .method(method)
            .t_span(0.0, 1.0)
            .output(Output::Every(0.25))
            .build()
            .unwrap()
            .solve(&OSC, &ZeroInput, s1(1.0), s1(0.0), |s: &Sample<1>| {
                rows += 1;
                if s.t >= 0.5 { Err("disk full") } else { Ok(()) }
            })
            .unwrap_err();
        assert_eq!(rows, 3);
        assert_eq!(err.stats.outputs, 3);
        assert_eq!(
            err.error.to_string(),
            "output sink failed at t = 0.5 s: disk full"
        );
    }
}

#[test]
fn non_finite_initial_state_is_rejected() {
    let err = solver(METHODS[0], 1.0)
        .solve_collect(&OSC, &ZeroInput, s1(f64::NAN), s1(0.0))
        .unwrap_err();
    assert!(
        matches!(err, SimError::NonFiniteState { t, .. } if t == 0.0),
        "{err:?}"
    );
}
