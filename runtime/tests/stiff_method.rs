//! `Method::Radau5` through the `Solver`: the same run as stepping it by
//! hand, and its options validated by the builder.

use lagrangian_runtime::integrate::stepper::StopReason;
use lagrangian_runtime::integrate::{Method, Output, Solver};
use lagrangian_runtime::test_systems::{Pendulum, PiecewiseConstant};
use nalgebra::SVector;

fn method(rtol: f64, atol: f64) -> Method {
    Method::Radau5 {
        rtol,
        atol,
        initial_step: None,
        max_step: None,
    }
}

// `solve` is the stepper's loop: stepping by hand and interpolating at the
// output times gives the same samples to the bit and the same counts,
// switch times included.
#[test]
fn solver_dispatch_matches_the_direct_call() {
    let pendulum = Pendulum {
        mass: 1.0,
        length: 1.0,
        gravity: 9.81,
    };
    let input = PiecewiseConstant {
        times: vec![0.7, 2.3],
        values: vec![
            SVector::from([0.0]),
            SVector::from([3.0]),
            SVector::from([0.0]),
        ],
    };
    let solver = Solver::builder()
        .method(method(1e-9, 1e-9))
        .t_span(0.0, 4.0)
        .output(Output::Every(0.25))
        .build()
        .unwrap();
    let q0 = SVector::from([0.4]);
    let v0 = SVector::from([0.0]);
    let (via_solver, stats) = solver.solve_collect(&pendulum, &input, q0, v0).unwrap();
    let mut stepper = solver.stepper(&pendulum, &input, q0, v0).unwrap();
    let mut by_hand = vec![stepper.state()];
    let mut next = 1;
    let mut switches = 0;
    loop {
        let reason = stepper.step().unwrap();
        switches += usize::from(reason == StopReason::Switch);
        while next <= 16 && f64::from(next) * 0.25 <= stepper.t() {
            let t = f64::from(next) * 0.25;
            by_hand.push(if t == stepper.t() {
                stepper.state()
            } else {
                stepper.interpolate(t).unwrap()
            });
            next += 1;
        }
        if reason == StopReason::End {
            break;
        }
    }
    assert_eq!(switches, 2);
    assert_eq!(via_solver, by_hand);
    let mut hand_stats = stepper.stats();
    hand_stats.outputs = 17;
    assert_eq!(stats, hand_stats);
    assert_eq!(via_solver.len(), 17);
    assert!(stats.implicit_iterations > 0);
}

#[test]
fn builder_rejects_bad_radau_options() {
    let build = |m: Method| Solver::builder().method(m).t_span(0.0, 1.0).build();
    for (m, option) in [
        (method(0.0, 1e-9), "`rtol`"),
        (method(1e-6, f64::NAN), "`atol`"),
        (
            Method::Radau5 {
                rtol: 1e-6,
                atol: 1e-9,
                initial_step: Some(-1.0),
                max_step: None,
            },
            "`initial_step`",
        ),
        (
            Method::Radau5 {
                rtol: 1e-6,
                atol: 1e-9,
                initial_step: None,
                max_step: Some(0.0),
            },
            "`max_step`",
        ),
    ] {
        let e = build(m).unwrap_err().to_string();
        assert!(e.contains(option), "{e}");
    }
    assert!(build(method(1e-6, 1e-9)).is_ok());
}
