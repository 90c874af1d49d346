//! `Method::Radau5` through the `Solver`: the same run as
//! `integrate::radau5::Radau5` called directly, and its options validated by
//! the builder.

use lagrangian_runtime::integrate::radau5::Radau5;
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

// Same samples to the bit and the same counts, switch times included.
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
    let (direct, direct_stats) = Radau5::new(1e-9, 1e-9)
        .unwrap()
        .solve_collect(&solver, &pendulum, &input, q0, v0)
        .unwrap();
    assert_eq!(via_solver, direct);
    assert_eq!(stats, direct_stats.stats);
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
