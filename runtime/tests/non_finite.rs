//! A NaN produced by the system in the middle of a run, in q̈ or in the
//! power Q·q̇ that the work integrates. DOPRI5 does not test each stage as
//! it is evaluated: it tests the error norm (which a non-finite k₁, k₃ … k₇
//! makes non-finite), k₂ and the step's end. These tests show that this
//! costs nothing in what is reported: a NaN in any one stage rejects the
//! step exactly as an absurdly large stage would, and a model that turns
//! NaN past some state ends the run there, with that time and state, as
//! the other methods (which still test every stage state) do.

use std::cell::Cell;

use lagrangian_runtime::integrate::{Method, Output, SimError, Solver};
use lagrangian_runtime::test_systems::ZeroInput;
use lagrangian_runtime::{MassMatrixError, Sample, System};
use nalgebra::{SMatrix, SVector};

type V1 = SVector<f64, 1>;

/// Where a poisoned evaluation puts its value.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Target {
    /// q̈.
    Acceleration,
    /// Q (so the power Q·q̇ and the work).
    Force,
}

/// The oscillator q̈ = −q (Q = 0) whose evaluation number `at` (counted
/// from 1, over `accelerations_and_forces` calls) returns `value` in q̈ or
/// Q, and, with `from_negative_q`, whose model is NaN wherever q < 0 (as
/// `0·√q` would make it), in q̈ or Q.
struct Poisoned {
    count: Cell<u64>,
    at: u64,
    value: f64,
    into: Target,
    from_negative_q: bool,
}

impl Poisoned {
    fn new(at: u64, value: f64, into: Target) -> Self {
        Poisoned {
            count: Cell::new(0),
            at,
            value,
            into,
            from_negative_q: false,
        }
    }

    fn nan_for_negative_q(into: Target) -> Self {
        Poisoned {
            from_negative_q: true,
            ..Poisoned::new(0, f64::NAN, into)
        }
    }

    /// The (q̈, Q) of evaluation number `count`, at q.
    fn values(&self, q: f64) -> (f64, f64) {
        let n = self.count.get() + 1;
        self.count.set(n);
        let (mut a, mut force) = (-q, 0.0);
        let bad = if n == self.at {
            Some(self.value)
        } else if self.from_negative_q {
            Some(0.0 * q.sqrt())
        } else {
            None
        };
        if let Some(bad) = bad {
            match self.into {
                Target::Acceleration => a += bad,
                Target::Force => force += bad,
            }
        }
        (a, force)
    }
}

impl System<1, 1> for Poisoned {
    const COORDINATES: [&'static str; 1] = ["x"];
    const INPUTS: [&'static str; 1] = ["u"];
    fn mass_matrix(&self, _t: f64, _q: &V1) -> SMatrix<f64, 1, 1> {
        SMatrix::<f64, 1, 1>::new(1.0)
    }
    fn forcing(&self, _t: f64, q: &V1, _v: &V1, _u: &V1) -> V1 {
        V1::new(-q[0])
    }
    fn kinetic_energy(&self, _t: f64, _q: &V1, v: &V1) -> f64 {
        0.5 * v[0] * v[0]
    }
    fn potential_energy(&self, _t: f64, q: &V1) -> f64 {
        0.5 * q[0] * q[0]
    }
    fn generalized_forces(&self, _t: f64, _q: &V1, _v: &V1, _u: &V1) -> V1 {
        V1::zeros()
    }
    fn momenta(&self, _t: f64, _q: &V1, v: &V1) -> V1 {
        *v
    }
    // What the integrators call: a hand-written model may return NaN here,
    // although generated ones report an error instead.
    fn accelerations_and_forces(
        &self,
        _t: f64,
        q: &V1,
        _v: &V1,
        _u: &V1,
    ) -> Result<(V1, V1), MassMatrixError> {
        let (a, force) = self.values(q[0]);
        Ok((V1::new(a), V1::new(force)))
    }
}

fn dopri5(t_end: f64) -> Solver {
    Solver::builder()
        .dopri5(1e-9, 1e-12)
        .t_span(0.0, t_end)
        .output(Output::Steps)
        .build()
        .unwrap()
}

/// Every accepted step of a run from (1, 0).
fn steps(solver: &Solver, system: &Poisoned) -> Result<Vec<Sample<1>>, SimError> {
    solver
        .solve_collect(system, &ZeroInput, V1::new(1.0), V1::new(0.0))
        .map(|(samples, _)| samples)
}

fn bits(samples: &[Sample<1>]) -> Vec<[u64; 4]> {
    samples
        .iter()
        .map(|s| {
            [
                s.t.to_bits(),
                s.q[0].to_bits(),
                s.v[0].to_bits(),
                s.work.to_bits(),
            ]
        })
        .collect()
}

// A NaN in one stage, whichever: evaluations 1 and 2 are the start's k₁ and
// the initial step's trial, and each attempted step then makes six (k₂ … k₇,
// FSAL), so 39 … 44 are the six stages of the seventh attempt. A NaN there,
// in q̈ or only in Q (the work), rejects that attempt exactly as a stage q̈
// of 1e300 does (an infinite error: step ÷ 5), so the runs are the same to
// the bit; the NaN reaches no accepted state (the work stays exactly 0).
// The one exception is Q at k₂ (evaluation 39): DOPRI5 reads k₂'s power
// nowhere (b₂ = 0, the dense output has no k₂, the stage states carry no
// W), so that NaN changes nothing and the run is the clean one.
#[test]
fn a_nan_in_any_stage_rejects_that_step() {
    let solver = dopri5(3.0);
    let clean = steps(&solver, &Poisoned::new(0, 0.0, Target::Acceleration)).unwrap();
    for at in 39..=44 {
        let huge = steps(&solver, &Poisoned::new(at, 1e300, Target::Acceleration)).unwrap();
        assert_ne!(bits(&huge), bits(&clean), "evaluation {at} rejected a step");
        for into in [Target::Acceleration, Target::Force] {
            let nan = steps(&solver, &Poisoned::new(at, f64::NAN, into)).unwrap();
            let unread = at == 39 && matches!(into, Target::Force);
            assert_eq!(
                bits(&nan),
                if unread { bits(&clean) } else { bits(&huge) },
                "NaN in {into:?} at evaluation {at}"
            );
            assert!(nan.iter().all(|s| s.work == 0.0));
            let last = nan.last().unwrap();
            assert_eq!(last.t, 3.0);
            assert!((last.q[0] - 3.0f64.cos()).abs() < 1e-8, "{}", last.q[0]);
        }
    }
}

// A model that is NaN for q < 0 (q = cos t crosses 0 at t = π/2): every
// method stops there, with the time and the state of the crossing. DOPRI5
// shrinks its steps onto the crossing until they fall below its floor
// (`StepSizeTooSmall` at the last accepted state, the crossing of the
// numerical solution, within its error of π/2); RK4 and Gauss–Legendre,
// which test each stage state, report the first one that is not finite (or
// a stage iteration that fails on it), within one step (0.01 s) of π/2. The
// same whether the NaN is in q̈ or only in the power Q·q̇.
#[test]
fn a_model_that_turns_nan_mid_run_is_reported_where_it_does() {
    use std::f64::consts::FRAC_PI_2;
    for into in [Target::Acceleration, Target::Force] {
        let system = Poisoned::nan_for_negative_q(into);
        let e = steps(&dopri5(5.0), &system).unwrap_err();
        println!("DOPRI5, NaN in {into:?}: {e}");
        match &e {
            SimError::StepSizeTooSmall { t, state, .. } => {
                assert!((t - FRAC_PI_2).abs() < 1e-8, "t = {t}");
                assert!((state[0] - t.cos()).abs() < 1e-9, "{state:?}");
                assert!((state[1] + t.sin()).abs() < 1e-9, "{state:?}");
            }
            other => panic!("{into:?}: {other:?}"),
        }
        for method in [Method::Rk4 { dt: 0.01 }, Method::GaussLegendre { dt: 0.01 }] {
            let solver = Solver::builder()
                .method(method)
                .t_span(0.0, 5.0)
                .build()
                .unwrap();
            let e = solver
                .solve_collect(
                    &Poisoned::nan_for_negative_q(into),
                    &ZeroInput,
                    V1::new(1.0),
                    V1::new(0.0),
                )
                .unwrap_err();
            println!("{method:?}, NaN in {into:?}: {e}");
            let t = e.time().unwrap();
            assert!((t - FRAC_PI_2).abs() <= 0.01, "{method:?}: t = {t}");
            assert!(
                matches!(
                    e,
                    SimError::NonFiniteState { .. } | SimError::ImplicitNotConverged { .. }
                ),
                "{method:?}: {e:?}"
            );
        }
    }
}
