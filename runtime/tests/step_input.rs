//! An input that is constant between its switch times
//! (`Input::constant_between_switches`) is evaluated by DOPRI5 once per
//! step instead of at each stage. These tests show that it gives the run
//! bit for bit that evaluating it at every stage gives, that it is indeed
//! evaluated once per step, and that a non-finite value is still the error
//! it was, with the same time and state.

use std::cell::Cell;

use lagrangian_runtime::Sample;
use lagrangian_runtime::input::{BangCoastBang, Input};
use lagrangian_runtime::integrate::{SimError, Solver};
use lagrangian_runtime::test_systems::{HarmonicOscillator, PiecewiseConstant};
use nalgebra::SVector;

type V1 = SVector<f64, 1>;

/// `inner` with its calls counted, claiming constancy between switch times
/// or not (the trait's default) as `constant` says.
struct Counted<'a, I> {
    inner: &'a I,
    constant: bool,
    calls: Cell<u64>,
}

impl<'a, I> Counted<'a, I> {
    fn new(inner: &'a I, constant: bool) -> Self {
        Counted {
            inner,
            constant,
            calls: Cell::new(0),
        }
    }
}

impl<I: Input<1, 1>> Input<1, 1> for Counted<'_, I> {
    fn input(&self, t: f64, q: &V1, v: &V1) -> V1 {
        self.calls.set(self.calls.get() + 1);
        self.inner.input(t, q, v)
    }

    fn switch_times(&self) -> Vec<f64> {
        self.inner.switch_times()
    }

    fn constant_between_switches(&self) -> bool {
        self.constant
    }
}

const OSCILLATOR: HarmonicOscillator = HarmonicOscillator {
    mass: 1.5,
    stiffness: 4.0,
};

fn solver() -> Solver {
    Solver::builder()
        .dopri5(1e-10, 1e-12)
        .t_span(0.0, 12.0)
        .output_dt(0.01)
        .build()
        .expect("valid solver")
}

fn run<I: Input<1, 1>>(input: &I) -> Result<Vec<Sample<1>>, SimError> {
    solver()
        .solve_collect(&OSCILLATOR, input, V1::new(0.3), V1::new(-0.1))
        .map(|(samples, _)| samples)
}

#[test]
fn the_step_input_gives_the_bits_of_the_stage_inputs() {
    // A bang-coast-bang force from t = 0.5 s (switches at 0.5, 1.75, 3.25,
    // 4.5 s), and the same force with a jump at every switch time.
    let profile = BangCoastBang::<1>::new(0.8, 1.25, 1.5)
        .and_then(|p| p.starting_at(0.5))
        .expect("valid profile");
    let steps = PiecewiseConstant {
        times: vec![1.0, 2.0, 2.5, 7.0],
        values: [0.4, -1.2, 3.0, 0.0, -0.7].map(V1::new).to_vec(),
    };
    for (name, shared, each) in [
        (
            "bang-coast-bang",
            run(&Counted::new(&profile, true)),
            run(&Counted::new(&profile, false)),
        ),
        (
            "piecewise constant",
            run(&Counted::new(&steps, true)),
            run(&Counted::new(&steps, false)),
        ),
    ] {
        let (shared, each) = (shared.expect("runs"), each.expect("runs"));
        assert_eq!(shared.len(), 1201, "{name}");
        // Every sample the same to the bit (`Sample`'s `==` on f64 is
        // exact: q, q̇, the work and the time).
        assert_eq!(shared, each, "{name}");
        // The forcing did act: the work is not zero.
        assert!(shared[1200].work.abs() > 1e-3, "{name}");
    }
}

#[test]
fn a_constant_input_is_evaluated_once_per_step() {
    let profile = BangCoastBang::<1>::new(0.8, 1.25, 1.5)
        .and_then(|p| p.starting_at(0.5))
        .expect("valid profile");
    let (shared, each) = (Counted::new(&profile, true), Counted::new(&profile, false));
    let stats = solver()
        .solve(
            &OSCILLATOR,
            &shared,
            V1::new(0.3),
            V1::new(-0.1),
            |_: &Sample<1>| Ok::<(), std::convert::Infallible>(()),
        )
        .expect("runs");
    run(&each).expect("runs");
    let attempts = stats.steps + stats.rejected_steps;
    // Once per accepted step (all attempts of a step share it), plus the
    // initial step's Euler probe; at every evaluation without the claim.
    assert_eq!(shared.calls.get(), stats.steps + 1, "{stats:?}");
    assert_eq!(each.calls.get(), stats.rhs_evaluations, "{stats:?}");
    assert!(attempts >= stats.steps && stats.steps > 50, "{stats:?}");
}

#[test]
fn a_non_finite_constant_input_is_the_same_error() {
    // NaN from t = 2: the step that starts on the switch time fails at its
    // first stage whether the input is evaluated there or once for the step.
    let nan_after_two = PiecewiseConstant {
        times: vec![2.0],
        values: vec![V1::new(0.5), V1::new(f64::NAN)],
    };
    let shared = run(&Counted::new(&nan_after_two, true)).unwrap_err();
    let each = run(&Counted::new(&nan_after_two, false)).unwrap_err();
    let SimError::NonFiniteInput { t, state, input } = &shared else {
        panic!("not a non-finite input: {shared}");
    };
    assert_eq!(*t, 2.0, "{shared}");
    assert!(
        input[0].is_nan() && state.iter().all(|x| x.is_finite()),
        "{shared}"
    );
    assert_eq!(shared.to_string(), each.to_string());
}
