//! Hardening of the runtime on bad and extreme input (issue 29): events past
//! an accumulation point (a bouncing ball's impacts accumulate at a finite
//! time), ...

use lagrangian_runtime::integrate::event::Event;
use lagrangian_runtime::integrate::stepper::StopReason;
use lagrangian_runtime::integrate::{Method, SimError, Solver};
use lagrangian_runtime::test_systems::{FnSystem, ZeroInput};
use nalgebra::SVector;

type V1 = SVector<f64, 1>;

const G: f64 = 9.81;
/// ẍ = −g.
const BALL: FnSystem = FnSystem {
    mass: |_, _| 1.0,
    force: |_, _| -G,
};
/// Restitution of the ball's impacts.
const E: f64 = 0.8;

fn methods() -> [Method; 4] {
    [
        Method::dopri5(1e-10, 1e-12),
        Method::radau5(1e-10, 1e-12),
        Method::Rk4 { dt: 0.01 },
        Method::GaussLegendre { dt: 0.01 },
    ]
}

/// Dropped from 1 m at rest, the ball lands at t1 = √(2/g) and its k-th
/// flight lasts 2 eᵏ t1: the impacts accumulate at
/// t∞ = t1 (1 + 2e/(1 − e)) = 9 t1 = 4.0637 s.
fn accumulation_time() -> f64 {
    (2.0 / G).sqrt() * (1.0 + 2.0 * E / (1.0 - E))
}

/// Steps the ball to 10 s with the bounce `event`: the stop reason or the
/// error, and the stepper's state and accumulated event at the end.
fn bounce(
    method: Method,
    event: Event<'_, 1>,
) -> (
    Result<StopReason, SimError>,
    lagrangian_runtime::Sample<1>,
    Option<usize>,
    u64,
) {
    let solver = Solver::builder()
        .method(method)
        .t_span(0.0, 10.0)
        .build()
        .unwrap();
    let mut stepper = solver
        .stepper(&BALL, &ZeroInput, V1::new(1.0), V1::new(0.0))
        .unwrap()
        .with_event(event)
        .unwrap();
    let result = loop {
        match stepper.step() {
            Ok(r @ (StopReason::End | StopReason::Terminal)) => break Ok(r),
            Ok(_) => {}
            Err(e) => break Err(e),
        }
    };
    (
        result,
        stepper.state(),
        stepper.accumulated(),
        stepper.stats().events,
    )
}

/// How close to t∞ each method's accumulation is found, and the most speed
/// left at it. DOPRI5, RK4 and Gauss–Legendre integrate and interpolate the
/// parabolas to round-off, so their impacts follow the series until a flight
/// is shorter than 1e-9 s: within 1e-6 s of t∞ (the located times carry
/// 1e-12 s each), at a speed below g · 1e-9 s. Radau IIA's dense output
/// carries about 3e-14 m (2⁻⁴⁵, seen at each of its last impacts) of round-off
/// at the floor, so a step right after a reset can end at q ≤ 0 while the
/// ball rises: that spurious crossing, 1e-15 s after the reset, is the
/// accumulation, 7 ms before t∞ where the ball is left with 0.007 m/s: within
/// 0.01 s and 0.01 m/s (g · 1 ms).
fn closeness(method: Method) -> (f64, f64) {
    match method {
        Method::Radau5 { .. } => (1e-2, 1e-2),
        _ => (1e-6, 1e-8),
    }
}

fn ball_event<'a>() -> Event<'a, 1> {
    Event::new(|_, q, _| q[0])
        .falling()
        .reset(|_, q, v| (*q, -E * v))
}

// Before the fix every method "succeeded" at 10 s with the ball 173 m below
// the floor (seen failing: DOPRI5 after 129 impacts, Radau5 after 30). With
// the default least interval (1000 × 1e-12 s) the impact that comes less than
// 1e-9 s after the previous one is the error, named with the event, its time
// and state: the flights are 2 eᵏ t1, so that happens within the last
// 1e-9 s · e/(1 − e) · ... of t∞, and the reported time is within 1e-6 s of
// t∞ (the located times carry 1e-12 s each).
#[test]
fn a_bouncing_ball_past_its_accumulation_point_is_an_error() {
    let t_inf = accumulation_time();
    for method in methods() {
        let (result, end, _, _) = bounce(method, ball_event());
        let Err(SimError::EventAccumulation {
            t,
            ref state,
            event,
            previous,
            min_interval,
            resets,
        }) = result
        else {
            panic!("{method:?}: {result:?} at {end:?}");
        };
        let (t_tol, v_tol) = closeness(method);
        assert_eq!((event, min_interval), (0, 1e-9), "{method:?}");
        assert!(
            t - previous < 1e-9 && t >= previous,
            "{method:?}: {previous} .. {t}"
        );
        assert!((t - t_inf).abs() < t_tol, "{method:?}: {t} vs {t_inf}");
        // At the hit the ball is on the floor (within the location tolerance
        // times its speed, or Radau's round-off) and slow.
        assert!(state[0].abs() < 1e-13, "{method:?}: {state:?}");
        assert!(state[1].abs() < v_tol, "{method:?}: {state:?}");
        assert!(resets > 20, "{method:?}: {resets}");
        let message = result.unwrap_err().to_string();
        assert!(
            message.contains("event 0 accumulates at t = 4.0"),
            "{message}"
        );
    }
}

// The terminal stop a user can choose: the run ends at the accumulation with
// `StopReason::Terminal`, the ball on the floor, never below it.
#[test]
fn an_accumulation_can_be_a_terminal_stop() {
    let t_inf = accumulation_time();
    for method in methods() {
        let (result, end, accumulated, _) = bounce(method, ball_event().stop_at_accumulation());
        assert_eq!(result.unwrap(), StopReason::Terminal, "{method:?}");
        assert_eq!(accumulated, Some(0), "{method:?}");
        let (t_tol, v_tol) = closeness(method);
        assert!((end.t - t_inf).abs() < t_tol, "{method:?}: {}", end.t);
        assert!(
            end.q[0].abs() < 1e-13 && end.v[0].abs() < v_tol,
            "{method:?}: {end:?}"
        );
    }
}

// With the accumulation check turned off (least interval 0) the run must
// still not succeed below the floor: the reset located on the far side of the
// surface, whose next step leaves the ball there, is `EventGuardViolated`
// (seen failing before the fix: `Ok(End)` at q = −173 m for all four). The
// error comes at the end of that next step (DOPRI5, exact on the parabola,
// takes it to 10 s in one), naming the reset's time.
#[test]
fn a_guard_left_violated_is_an_error_never_success() {
    for method in methods() {
        let (result, end, _, _) = bounce(method, ball_event().min_interval(0.0));
        match result {
            Err(SimError::EventGuardViolated {
                t,
                state,
                event,
                reset_at,
                g,
            }) => {
                assert_eq!(event, 0);
                assert!(t > reset_at && g <= 0.0 && state[0] == g, "{method:?}");
                let (t_tol, _) = closeness(method);
                assert!(
                    (reset_at - accumulation_time()).abs() < t_tol,
                    "{method:?}: {t} {reset_at} {g}"
                );
            }
            other => panic!("{method:?}: {other:?} at {end:?}"),
        }
    }
}

// The settings are checked when the event is added.
#[test]
fn a_negative_or_nan_least_interval_is_refused() {
    let solver = Solver::builder()
        .dopri5(1e-8, 1e-10)
        .t_span(0.0, 1.0)
        .build()
        .unwrap();
    for bad in [-1.0, f64::NAN, f64::INFINITY] {
        let mut stepper = solver
            .stepper(&BALL, &ZeroInput, V1::new(1.0), V1::new(0.0))
            .unwrap();
        let err = stepper
            .add_event(ball_event().min_interval(bad))
            .unwrap_err();
        assert!(
            matches!(
                &err,
                SimError::InvalidOption {
                    option: "min_interval",
                    ..
                }
            ),
            "{bad}: {err}"
        );
    }
}

// A force that becomes NaN at t = 1 s: the error is reported at the last
// accepted time (at or before 1 s, the start of the step that met the NaN) with
// the state there, and names the stage's trial time, at or after 1 s. Before
// the fix `time()` was the trial time (1.65 s by Radau5: seen failing).
#[test]
fn a_failed_stage_is_reported_at_the_last_accepted_time() {
    const NAN_AFTER_1: FnSystem = FnSystem {
        mass: |_, _| 1.0,
        force: |t, _| if t >= 1.0 { f64::NAN } else { -1.0 },
    };
    for method in methods() {
        let solver = Solver::builder()
            .method(method)
            .t_span(0.0, 3.0)
            .build()
            .unwrap();
        let mut stepper = solver
            .stepper(&NAN_AFTER_1, &ZeroInput, V1::new(0.0), V1::new(0.0))
            .unwrap();
        let (accepted, err) = loop {
            let before = stepper.state();
            match stepper.step() {
                // Gauss–Legendre's stages are inside the step: it reaches 1 s.
                Ok(_) => assert!(stepper.t() <= 1.0, "{method:?}: stepped to {}", stepper.t()),
                Err(e) => break (before, e),
            }
        };
        let time = err.time().unwrap();
        assert!(time <= 1.0, "{method:?}: reported at {time}: {err}");
        let message = err.to_string();
        match err {
            SimError::MassMatrix {
                t,
                state,
                stage,
                source: lagrangian_runtime::MassMatrixError::NonFinite,
            } => {
                assert_eq!(t, accepted.t, "{method:?}");
                assert_eq!(state, vec![accepted.q[0], accepted.v[0]], "{method:?}");
                assert!((1.0..=3.0).contains(&stage.t), "{method:?}: {}", stage.t);
                assert_eq!(stage.state.len(), 2);
                assert!(message.contains("the last accepted time"), "{message}");
            }
            other => panic!("{method:?}: {other:?}"),
        }
    }
}
