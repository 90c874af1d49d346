//! The stepping interface and its events, against closed forms: a bouncing
//! ball's impact times (a geometric series), the oscillator's zero crossings
//! by direction, a terminal event, several events in one step, a pendulum
//! striking an end stop (energy × e² per impact), the dense output of every
//! method, replacing the state between steps, and the errors.

use std::f64::consts::{FRAC_PI_2, PI};

use lagrangian_runtime::integrate::event::{Direction, Event};
use lagrangian_runtime::integrate::stepper::StopReason;
use lagrangian_runtime::integrate::{Method, Output, SimError, Solver};
use lagrangian_runtime::sink::Sink;
use lagrangian_runtime::test_systems::{FnSystem, HarmonicOscillator, Pendulum, ZeroInput};
use lagrangian_runtime::{Sample, integrate::event::EventHit};
use nalgebra::SVector;

type V1 = SVector<f64, 1>;

fn s1(x: f64) -> V1 {
    V1::new(x)
}

const G: f64 = 9.81;
const OSC: HarmonicOscillator = HarmonicOscillator {
    mass: 1.0,
    stiffness: 1.0,
};

/// ẍ = −g.
const BALL: FnSystem = FnSystem {
    mass: |_, _| 1.0,
    force: |_, _| -G,
};

fn methods() -> [Method; 4] {
    [
        Method::dopri5(1e-10, 1e-12),
        Method::radau5(1e-10, 1e-12),
        Method::Rk4 { dt: 0.01 },
        Method::GaussLegendre { dt: 0.01 },
    ]
}

fn solver(method: Method, t_end: f64) -> Solver {
    Solver::builder()
        .method(method)
        .t_span(0.0, t_end)
        .build()
        .unwrap()
}

/// Steps to the end, collecting every located event.
fn hits<S, const N: usize, const M: usize>(
    stepper: &mut lagrangian_runtime::integrate::stepper::Stepper<'_, S, ZeroInput, N, M>,
) -> Vec<EventHit<N>>
where
    S: lagrangian_runtime::System<N, M> + ?Sized,
    ZeroInput: lagrangian_runtime::input::Input<N, M>,
{
    let mut all = Vec::new();
    loop {
        let reason = stepper.step().unwrap();
        all.extend_from_slice(stepper.events());
        if matches!(reason, StopReason::End | StopReason::Terminal) {
            return all;
        }
    }
}

// Dropped from h0 at rest with restitution e, the ball lands at
// t1 = √(2 h0/g) with speed v1 = g t1, and after the k-th bounce flies for
// 2 eᵏ v1/g: t_{k+1} = t_k + 2 eᵏ v1/g. The motion is a parabola between
// impacts, which every method integrates to round-off and every dense output
// reproduces (all are exact on quadratics), so the impact times carry the
// location tolerance (1e-12 s) and the shift each impact passes on to the
// next flight (at most one tolerance each): within 10 impacts × 1e-12 s,
// asserted at 1e-10 s with round-off to spare.
#[test]
fn bouncing_ball_impacts_follow_the_geometric_series() {
    let (h0, e): (f64, f64) = (1.0, 0.8);
    let t1 = (2.0 * h0 / G).sqrt();
    let v1 = G * t1;
    let mut expected = vec![t1];
    for k in 1..8 {
        let last = expected[k - 1];
        expected.push(last + 2.0 * e.powi(k as i32) * v1 / G);
    }
    for method in methods() {
        let solver = solver(method, expected[7] + 0.1);
        let mut stepper = solver
            .stepper(&BALL, &ZeroInput, s1(h0), s1(0.0))
            .unwrap()
            .with_event(
                Event::new(|_, q, _| q[0])
                    .falling()
                    .reset(move |_, q, v| (*q, -e * v)),
            )
            .unwrap();
        let impacts = hits(&mut stepper);
        assert_eq!(impacts.len(), 8, "{method:?}");
        for (k, (hit, t)) in impacts.iter().zip(&expected).enumerate() {
            let err = (hit.sample.t - t).abs();
            assert!(
                err < 1e-10,
                "{method:?} impact {k}: {} vs {t}: {err:e}",
                hit.sample.t
            );
            // Impact speed eᵏ v1, the height at the impact within the
            // location tolerance times that speed.
            let speed = e.powi(k as i32) * v1;
            assert!(
                (hit.sample.v[0] + speed).abs() < 1e-9,
                "{method:?} {k}: {}",
                hit.sample.v[0]
            );
            assert!(
                hit.sample.q[0].abs() < 1e-9,
                "{method:?} {k}: {}",
                hit.sample.q[0]
            );
            assert!(!hit.rising && hit.event == 0);
        }
        assert_eq!(stepper.stats().events, 8);
    }
}

// x = cos t crosses zero at π/2 + kπ, falling at even k and rising at odd
// k: over [0, 20] three falling and three rising zeros. DOPRI5 at rtol
// 1e-12 follows cos t to about 1e-11 over 20 s, so the times agree to 1e-9.
#[test]
fn directions_select_rising_falling_or_both() {
    let solver = Solver::builder()
        .dopri5(1e-12, 1e-14)
        .t_span(0.0, 20.0)
        .build()
        .unwrap();
    for (direction, first, count) in [
        (Direction::Falling, FRAC_PI_2, 3),
        (Direction::Rising, FRAC_PI_2 + PI, 3),
        (Direction::Either, FRAC_PI_2, 6),
    ] {
        let mut stepper = solver
            .stepper(&OSC, &ZeroInput, s1(1.0), s1(0.0))
            .unwrap()
            .with_event(Event::new(|_, q, _| q[0]).direction(direction))
            .unwrap();
        let found = hits(&mut stepper);
        assert_eq!(found.len(), count, "{direction:?}");
        let step = if direction == Direction::Either {
            PI
        } else {
            2.0 * PI
        };
        for (k, hit) in found.iter().enumerate() {
            let t = first + k as f64 * step;
            assert!(
                (hit.sample.t - t).abs() < 1e-9,
                "{direction:?}: {} vs {t}",
                hit.sample.t
            );
            // The zero π/2 + kπ falls for even k, rises for odd k.
            assert_eq!(hit.rising, (hit.sample.t / PI).floor() as i64 % 2 == 1);
        }
        // Recorded events do not change the integration: it reaches t_end.
        assert_eq!(stepper.t(), 20.0);
    }
}

// A terminal event ends the run at its time with the state there: q = cos t
// reaches 0.5 at t = π/3, where q̇ = −sin(π/3). Further steps take none.
// Through `Stepper::run` the sink sees the samples up to the event and the
// event itself.
#[test]
fn a_terminal_event_ends_the_run_at_its_time() {
    for method in methods() {
        let solver = Solver::builder()
            .method(method)
            .t_span(0.0, 10.0)
            .output_dt(0.1)
            .build()
            .unwrap();
        let mut stepper = solver
            .stepper(&OSC, &ZeroInput, s1(1.0), s1(0.0))
            .unwrap()
            .with_event(Event::new(|_, q, _| q[0] - 0.5).terminal())
            .unwrap();
        struct Both {
            samples: Vec<Sample<1>>,
            events: Vec<EventHit<1>>,
        }
        impl Sink<1> for &mut Both {
            type Error = std::convert::Infallible;
            fn record(&mut self, s: &Sample<1>) -> Result<(), Self::Error> {
                self.samples.push(*s);
                Ok(())
            }
            fn event(&mut self, hit: &EventHit<1>) -> Result<(), Self::Error> {
                self.events.push(*hit);
                Ok(())
            }
        }
        let mut sink = Both {
            samples: Vec::new(),
            events: Vec::new(),
        };
        stepper.run(&mut sink).unwrap();
        let t = PI / 3.0;
        // DOPRI5 and Radau IIA at rtol 1e-10; RK4 and Gauss–Legendre at
        // dt = 0.01 with a global error of about 1e-10 by t = 1 and a
        // Hermite interpolant within (dt⁴/384)·max|x⁗| ≈ 3e-11, whose
        // derivative is within (√3/216)·dt³·max|x⁗| ≈ 8e-9.
        let tol = 1e-9;
        assert!((stepper.t() - t).abs() < tol, "{method:?}: {}", stepper.t());
        let s = stepper.state();
        assert!((s.q[0] - 0.5).abs() < tol, "{method:?}: {s:?}");
        assert!((s.v[0] + t.sin()).abs() < 1e-8, "{method:?}: {s:?}");
        assert_eq!(sink.events.len(), 1);
        assert_eq!(sink.events[0].sample, s);
        // Output times 0, 0.1, …, 1.0 lie before the event at 1.047.
        assert_eq!(sink.samples.len(), 11, "{method:?}");
        assert_eq!(stepper.step().unwrap(), StopReason::End);
        assert_eq!(stepper.t(), s.t);
    }
}

// Several events in one RK4 step of 0.5 s: cos t passes 0.5 at π/3 and 0.4
// at acos(0.4), both inside [1.0, 1.5]; added in the other order, they are
// reported earliest first. A terminal event between two recorded ones cuts
// the step: the later recorded one is not reported. RK4 at dt = 0.5 is
// within 6e-4 of cos t there and its Hermite interpolant within
// (dt⁴/384)·max|x⁗| = 1.6e-4, so the times agree to 2e-3.
#[test]
fn several_events_in_one_step_come_earliest_first() {
    let solver = solver(Method::Rk4 { dt: 0.5 }, 3.0);
    let mut stepper = solver.stepper(&OSC, &ZeroInput, s1(1.0), s1(0.0)).unwrap();
    stepper.add_event(Event::new(|_, q, _| q[0] - 0.4)).unwrap();
    stepper.add_event(Event::new(|_, q, _| q[0] - 0.5)).unwrap();
    let first = stepper.step().unwrap();
    assert_eq!((first, stepper.events().len()), (StopReason::Step, 0));
    assert_eq!(stepper.t(), 0.5);
    stepper.step().unwrap();
    assert_eq!(stepper.step().unwrap(), StopReason::Event);
    let found: Vec<(usize, f64)> = stepper
        .events()
        .iter()
        .map(|h| (h.event, h.sample.t))
        .collect();
    assert_eq!(found.len(), 2);
    assert_eq!((found[0].0, found[1].0), (1, 0));
    assert!((found[0].1 - PI / 3.0).abs() < 2e-3, "{found:?}");
    assert!((found[1].1 - 0.4f64.acos()).abs() < 2e-3, "{found:?}");
    assert_eq!(stepper.t(), 1.5);

    let mut stepper = solver.stepper(&OSC, &ZeroInput, s1(1.0), s1(0.0)).unwrap();
    for (level, terminal) in [(0.35, false), (0.45, true), (0.55, false)] {
        let e = Event::new(move |_, q: &V1, _| q[0] - level);
        stepper
            .add_event(if terminal { e.terminal() } else { e })
            .unwrap();
    }
    // 0.55 at t = 0.99 in the step [0.5, 1], recorded; 0.45 at 1.10,
    // terminal, and 0.35 at 1.21 in [1, 1.5]: the last is dropped.
    let mut order = Vec::new();
    let mut reasons = Vec::new();
    loop {
        let reason = stepper.step().unwrap();
        order.extend(stepper.events().iter().map(|h| h.event));
        reasons.push(reason);
        if reason == StopReason::Terminal {
            break;
        }
    }
    assert_eq!(order, [2, 1]);
    assert_eq!(
        reasons,
        [StopReason::Step, StopReason::Event, StopReason::Terminal]
    );
    assert!((stepper.t() - 0.45f64.acos()).abs() < 2e-3);
}

// A pendulum released from θ0 strikes an end stop at θ = 0 (the bottom),
// where its potential energy is the least: every impact multiplies the
// energy above the bottom, here all kinetic, by e² (θ̇ → −e θ̇). The stop is
// met from the positive side each time (the pendulum bounces back). At
// rtol 1e-12 the energy between impacts is conserved to about 1e-11 of E0,
// and the reset is at the located time, within 1e-12 s, so each ratio holds
// to 1e-8.
#[test]
fn a_pendulum_striking_an_end_stop_keeps_e_squared_of_its_energy() {
    let pendulum = Pendulum {
        mass: 1.0,
        length: 1.0,
        gravity: G,
    };
    let e = 0.7;
    let energy = |s: &Sample<1>| pendulum.energy(s.q[0], s.v[0]) - pendulum.energy(0.0, 0.0);
    let solver = Solver::builder()
        .dopri5(1e-12, 1e-14)
        .t_span(0.0, 6.0)
        .build()
        .unwrap();
    let mut stepper = solver
        .stepper(&pendulum, &ZeroInput, s1(0.8), s1(0.0))
        .unwrap()
        .with_event(
            Event::new(|_, q, _| q[0])
                .falling()
                .reset(move |_, q, v| (*q, -e * v)),
        )
        .unwrap();
    let mut before = energy(&stepper.state());
    let mut impacts = 0;
    loop {
        let reason = stepper.step().unwrap();
        if reason == StopReason::Event {
            let hit = stepper.events()[0];
            let at = energy(&hit.sample);
            let after = energy(&stepper.state());
            assert!(
                (at - before).abs() < 1e-8 * before,
                "conserved: {at} vs {before}"
            );
            assert!(
                (after / at - e * e).abs() < 1e-8,
                "impact {impacts}: {after} / {at} = {}",
                after / at
            );
            assert!(stepper.state().q[0] >= 0.0);
            before = after;
            impacts += 1;
        }
        if reason == StopReason::End {
            break;
        }
    }
    assert!(impacts >= 4, "{impacts} impacts");
}

// The dense output of the last step against cos t, inside every method's
// step: DOPRI5 and Radau IIA to their tolerance, the Hermite interpolant of
// RK4 and Gauss–Legendre (dt = 0.01) within dt⁴/384 ≈ 3e-11 plus the
// methods' error; outside the step an error naming it.
#[test]
fn interpolate_follows_the_solution_inside_the_last_step() {
    for method in methods() {
        let solver = solver(method, 2.0);
        let mut stepper = solver.stepper(&OSC, &ZeroInput, s1(1.0), s1(0.0)).unwrap();
        assert_eq!(stepper.interpolate(0.0).unwrap().q[0], 1.0);
        for _ in 0..5 {
            stepper.step().unwrap();
        }
        let (a, b) = stepper.last_step().unwrap();
        for theta in [0.1, 0.37, 0.5, 0.93] {
            let t = a + theta * (b - a);
            let s = stepper.interpolate(t).unwrap();
            assert!(
                (s.q[0] - t.cos()).abs() < 1e-9,
                "{method:?} at {t}: {}",
                s.q[0]
            );
            assert!(
                (s.v[0] + t.sin()).abs() < 1e-8,
                "{method:?} at {t}: {}",
                s.v[0]
            );
        }
        assert_eq!(stepper.interpolate(b).unwrap(), stepper.state());
        match stepper.interpolate(b + 0.5 * (b - a)) {
            Err(SimError::OutsideLastStep { from, to, .. }) => assert_eq!((from, to), (a, b)),
            other => panic!("{other:?}"),
        }
    }
}

// Replacing the state with itself after every step changes no bit of the
// solution (f(t, y) evaluated anew equals the first-same-as-last stage) but
// costs one evaluation per step: the FSAL stage was dropped. For DOPRI5:
// 6 per attempt, one k₁ per step, and HINIT's probe.
#[test]
fn set_state_drops_what_the_method_carries_over() {
    let solver = Solver::builder()
        .dopri5(1e-9, 1e-12)
        .t_span(0.0, 10.0)
        .build()
        .unwrap();
    let (plain, plain_stats) = solver
        .solve_collect(&OSC, &ZeroInput, s1(1.0), s1(0.0))
        .unwrap();
    let mut stepper = solver.stepper(&OSC, &ZeroInput, s1(1.0), s1(0.0)).unwrap();
    let mut replaced = vec![stepper.state()];
    loop {
        let reason = stepper.step().unwrap();
        let s = stepper.state();
        stepper.set_state(s.q, s.v).unwrap();
        replaced.push(s);
        if reason == StopReason::End {
            break;
        }
    }
    assert_eq!(plain, replaced);
    let stats = stepper.stats();
    assert_eq!(stats.steps, plain_stats.steps);
    assert_eq!(
        stats.rhs_evaluations,
        7 * stats.steps + 6 * stats.rejected_steps + 1
    );
    assert_eq!(
        plain_stats.rhs_evaluations,
        6 * stats.steps + 6 * stats.rejected_steps + 2
    );
}

// A correction after every accepted step, as a constraint projection does:
// rescaling (q, q̇) onto the oscillator's energy level q² + q̇² = 1 keeps
// the energy to round-off over 200 periods for every method, where RK4 at
// dt = 0.05 alone drifts by 1e-6, and the phase stays within the methods'
// accuracy.
#[test]
fn a_projection_after_every_step_is_expressible() {
    let t_end = 400.0 * PI;
    for method in [
        Method::Rk4 { dt: 0.05 },
        Method::dopri5(1e-8, 1e-10),
        Method::radau5(1e-8, 1e-10),
        Method::GaussLegendre { dt: 0.05 },
    ] {
        let solver = solver(method, t_end);
        let mut stepper = solver.stepper(&OSC, &ZeroInput, s1(1.0), s1(0.0)).unwrap();
        let mut worst: f64 = 0.0;
        loop {
            let reason = stepper.step().unwrap();
            let s = stepper.state();
            let r = (s.q[0] * s.q[0] + s.v[0] * s.v[0]).sqrt();
            stepper.set_state(s.q / r, s.v / r).unwrap();
            let p = stepper.state();
            worst = worst.max((p.q[0] * p.q[0] + p.v[0] * p.v[0] - 1.0).abs());
            if reason == StopReason::End {
                break;
            }
        }
        let end = stepper.state();
        assert!(worst < 1e-15, "{method:?}: {worst:e}");
        assert!(
            (end.q[0] - 1.0).abs() < 1e-3,
            "{method:?}: q = {}",
            end.q[0]
        );
    }
    let (samples, _) = solver(Method::Rk4 { dt: 0.05 }, t_end)
        .solve_collect(&OSC, &ZeroInput, s1(1.0), s1(0.0))
        .unwrap();
    let end = samples.last().unwrap();
    assert!((end.q[0] * end.q[0] + end.v[0] * end.v[0] - 1.0).abs() > 1e-7);
}

// Errors: a g that is not finite, at adding or during the run, names the
// event, the time and the state; a reset to a non-finite state is an error
// at the event time; the event tolerance must be positive and finite.
#[test]
fn event_errors_name_the_event_time_and_state() {
    let solver = solver(Method::dopri5(1e-9, 1e-12), 5.0);
    let mut stepper = solver.stepper(&OSC, &ZeroInput, s1(1.0), s1(0.0)).unwrap();
    match stepper.add_event(Event::new(|_, q, _| q[0].ln() - 1.0 / q[0].ln())) {
        Err(SimError::EventNotFinite {
            t,
            state,
            event,
            value,
        }) => {
            assert_eq!((t, event), (0.0, 0));
            assert_eq!(state, [1.0, 0.0]);
            assert!(value.is_infinite());
        }
        other => panic!("{other:?}"),
    }
    stepper
        .add_event(Event::new(|t, q, _| if t > 1.0 { f64::NAN } else { q[0] }))
        .unwrap();
    let e = loop {
        match stepper.step() {
            Ok(_) => {}
            Err(e) => break e,
        }
    };
    let message = e.to_string();
    match e {
        SimError::EventNotFinite {
            t, state, event, ..
        } => {
            assert!(t > 1.0 && t < 2.0, "{t}");
            assert_eq!(event, 0);
            assert_eq!(state.len(), 2);
            assert!((state[0] - t.cos()).abs() < 1e-6);
        }
        other => panic!("{other:?}"),
    }
    assert!(
        message.starts_with("event 0 is not finite at t = 1."),
        "{message}"
    );

    let mut stepper = solver
        .stepper(&OSC, &ZeroInput, s1(1.0), s1(0.0))
        .unwrap()
        .with_event(Event::new(|_, q, _| q[0]).reset(|_, q, _| (*q, s1(f64::NAN))))
        .unwrap();
    let e = loop {
        match stepper.step() {
            Ok(_) => {}
            Err(e) => break e,
        }
    };
    match e {
        SimError::NonFiniteState { t, .. } => assert!((t - FRAC_PI_2).abs() < 1e-7, "{t}"),
        other => panic!("{other:?}"),
    }

    for bad in [-1e-9, 0.0, f64::NAN, f64::INFINITY] {
        let e = Solver::builder()
            .dopri5(1e-9, 1e-12)
            .t_span(0.0, 1.0)
            .event_tolerance(bad)
            .build()
            .unwrap_err()
            .to_string();
        assert!(e.contains("`event_tolerance`"), "{bad}: {e}");
    }
}

// The event tolerance is what the location reaches: a coarse one moves the
// reported time by up to itself, the default one is within round-off of
// π/2 on an accurate run.
#[test]
fn the_event_tolerance_bounds_the_location() {
    for tol in [1e-3, 1e-6, 1e-12] {
        let solver = Solver::builder()
            .dopri5(1e-12, 1e-14)
            .t_span(0.0, 3.0)
            .output(Output::Steps)
            .event_tolerance(tol)
            .build()
            .unwrap();
        let mut stepper = solver
            .stepper(&OSC, &ZeroInput, s1(1.0), s1(0.0))
            .unwrap()
            .with_event(Event::new(|_, q, _| q[0]))
            .unwrap();
        let found = hits(&mut stepper);
        assert_eq!(found.len(), 1);
        // Within the tolerance plus DOPRI5's error (about 1e-12 here).
        let err = (found[0].sample.t - FRAC_PI_2).abs();
        assert!(err <= tol + 1e-11, "tol {tol:e}: {err:e}");
    }
}

// Why each step stopped: RK4 at dt = 0.1 lands on the output time 0.25 and
// the input's switch time 0.35, and says so; the last step says End, and so
// do further calls, which take no step.
#[test]
fn stop_reasons_name_outputs_switches_and_the_end() {
    use lagrangian_runtime::test_systems::PiecewiseConstant;
    let input = PiecewiseConstant {
        times: vec![0.35],
        values: vec![s1(0.0), s1(1.0)],
    };
    let solver = Solver::builder()
        .rk4(0.1)
        .t_span(0.0, 0.6)
        .output_times([0.25])
        .build()
        .unwrap();
    let mut stepper = solver.stepper(&OSC, &input, s1(1.0), s1(0.0)).unwrap();
    let mut seen = Vec::new();
    loop {
        let reason = stepper.step().unwrap();
        seen.push((stepper.t(), reason));
        if reason == StopReason::End {
            break;
        }
    }
    use StopReason::{End, Output, Step, Switch};
    let expected = [
        (0.1, Step),
        (0.2, Step),
        (0.25, Output),
        (0.3, Step),
        (0.35, Switch),
        (0.4, Step),
        (0.5, Step),
        (0.6, End),
    ];
    assert_eq!(seen.len(), expected.len(), "{seen:?}");
    for ((t, r), (te, re)) in seen.iter().zip(expected) {
        assert!((t - te).abs() < 1e-12 && *r == re, "{seen:?}");
    }
    let steps = stepper.stats().steps;
    assert_eq!(stepper.step().unwrap(), End);
    assert_eq!(stepper.stats().steps, steps);
}
