//! Accuracy, switch-time landing, output and statistics of the integrators,
//! on the shared test problems with known solutions.

use lagrangian_runtime::integrate::{Method, Output, Solver};
use lagrangian_runtime::test_systems::{HarmonicOscillator, PiecewiseConstant, ZeroInput};
use lagrangian_runtime::{Sample, input::Input, integrate::Stats};
use nalgebra::SVector;

fn s1(x: f64) -> SVector<f64, 1> {
    SVector::<f64, 1>::new(x)
}

const OSC: HarmonicOscillator = HarmonicOscillator {
    mass: 1.0,
    stiffness: 1.0,
};

/// Max over samples of |q − q_exact| + |v − v_exact| for the free oscillator
/// started at (1, 0).
fn free_error(samples: &[Sample<1>]) -> f64 {
    samples
        .iter()
        .map(|s| {
            let (q, v) = OSC.exact(s.t, 1.0, 0.0, 0.0);
            (s.q[0] - q).abs() + (s.v[0] - v).abs()
        })
        .fold(0.0, f64::max)
}

fn run(method: Method, t_end: f64, output: Output) -> (Vec<Sample<1>>, Stats) {
    Solver::builder()
        .method(method)
        .t_span(0.0, t_end)
        .output(output)
        .build()
        .unwrap()
        .solve_collect(&OSC, &ZeroInput, s1(1.0), s1(0.0))
        .unwrap()
}

/// Observed orders log2(e(dt)/e(dt/2)) for dt, dt/2, dt/4.
fn observed_orders(make: impl Fn(f64) -> Method, dt: f64) -> [f64; 2] {
    let e: Vec<f64> = [dt, dt / 2.0, dt / 4.0]
        .iter()
        .map(|&h| free_error(&run(make(h), 10.0, Output::Every(2.0)).0))
        .collect();
    println!("errors at dt, dt/2, dt/4: {e:?}");
    [(e[0] / e[1]).log2(), (e[1] / e[2]).log2()]
}

// Order 4 ± 0.2: at these steps (h ω = 0.2 … 0.05) the error is well inside
// the asymptotic range and far above round-off (≥ 1e-9), so the observed
// order differs from 4 only by the O(h) relative correction, a few percent.
#[test]
fn rk4_converges_at_order_4() {
    let orders = observed_orders(|dt| Method::Rk4 { dt }, 0.2);
    println!("RK4 observed orders {orders:?}");
    for p in orders {
        assert!((p - 4.0).abs() < 0.2, "observed order {p}");
    }
}

#[test]
fn gauss_legendre_converges_at_order_4() {
    let orders = observed_orders(|dt| Method::GaussLegendre { dt }, 0.4);
    println!("Gauss-Legendre observed orders {orders:?}");
    for p in orders {
        assert!((p - 4.0).abs() < 0.2, "observed order {p}");
    }
}

// Global error over 10 time units (1.6 periods) against the exact solution.
// A local-error control gives a global error of a modest multiple of the
// tolerance (the error is accumulated over the steps but rtol also bounds
// the local error per step conservatively); we require ≤ 20·tol, both at
// step ends and in dense output.
#[test]
fn dopri5_meets_its_tolerance() {
    for tol in [1e-6, 1e-8, 1e-10] {
        let method = Method::dopri5(tol, tol);
        let (steps, _) = run(method, 10.0, Output::Steps);
        let (dense, _) = run(method, 10.0, Output::Every(0.01));
        let (e_steps, e_dense) = (free_error(&steps), free_error(&dense));
        println!(
            "tol {tol:e}: {} steps, step-end error {e_steps:.3e} ({:.2} tol), dense error {e_dense:.3e} ({:.2} tol)",
            steps.len() - 1,
            e_steps / tol,
            e_dense / tol
        );
        assert!(e_steps <= 20.0 * tol, "step-end error {e_steps:e}");
        assert!(e_dense <= 20.0 * tol, "dense error {e_dense:e}");
        // Dense output (order 4) must stay comparable to the step-end error:
        // within a factor 3 of it.
        assert!(
            e_dense <= 3.0 * e_steps.max(tol * 1e-2),
            "dense {e_dense:e} vs steps {e_steps:e}"
        );
        assert_eq!(dense.len(), 1001);
    }
}

// Where an output time is a step end, DOPRI5 hands out the step-end value
// itself, bit for bit, not an interpolated one.
#[test]
fn dopri5_output_at_step_ends_is_the_step_value() {
    let method = Method::dopri5(1e-9, 1e-9);
    let (steps, _) = run(method, 5.0, Output::Steps);
    let times: Vec<f64> = steps.iter().map(|s| s.t).collect();
    let (at_times, _) = run(method, 5.0, Output::Times(times));
    assert_eq!(steps, at_times);
}

#[test]
fn output_dt_rows_are_multiples_of_dt_and_end_at_t_end() {
    for method in [
        Method::Rk4 { dt: 0.07 },
        Method::dopri5(1e-8, 1e-8),
        Method::GaussLegendre { dt: 0.07 },
    ] {
        let (s, _) = run(method, 1.0, Output::Every(0.1));
        assert_eq!(s.len(), 11);
        for (k, sample) in s.iter().enumerate().take(10) {
            assert_eq!(sample.t, k as f64 * 0.1);
        }
        assert_eq!(s[10].t, 1.0);
        let (s, _) = run(method, 1.0, Output::Every(0.3));
        let t: Vec<f64> = s.iter().map(|s| s.t).collect();
        assert_eq!(t, [0.0, 0.3, 0.6, 0.3 * 3.0, 1.0]);
        // Rows t0 + k dt are computed by multiplication: after 10^4 rows of
        // 0.001 the time is 10.0 exactly, not 10.000000000000185.
        let (s, _) = run(method, 10.0, Output::Every(0.001));
        assert_eq!(s.len(), 10_001);
        assert_eq!(s[5_000].t, 5_000.0 * 0.001);
        assert_eq!(s[10_000].t, 10.0);
        assert!(s.windows(2).all(|w| w[0].t < w[1].t));
    }
}

/// Piecewise-constant force, and the exact solution by composing the
/// constant-force solutions over the pieces.
fn forced_problem() -> PiecewiseConstant<1> {
    PiecewiseConstant {
        times: vec![1.3, 2.7, 4.1],
        values: vec![s1(0.0), s1(1.0), s1(-1.0), s1(0.0)],
    }
}

fn forced_exact(force: &PiecewiseConstant<1>, t: f64) -> (f64, f64) {
    let (mut t_start, mut q, mut v) = (0.0, 1.0, 0.0);
    for &s in force.times.iter().filter(|&&s| s < t) {
        (q, v) = OSC.exact(s - t_start, q, v, force.at(t_start)[0]);
        t_start = s;
    }
    OSC.exact(t - t_start, q, v, force.at(t_start)[0])
}

/// The same force, but the input is left-continuous (takes the old value at
/// the switch instant itself). The integrators must give the same answer.
struct LeftContinuous(PiecewiseConstant<1>);

impl Input<1, 1> for LeftContinuous {
    fn input(&self, t: f64, _q: &SVector<f64, 1>, _v: &SVector<f64, 1>) -> SVector<f64, 1> {
        let i = self.0.times.partition_point(|&s| s < t);
        self.0.values[i]
    }
    fn switch_times(&self) -> Vec<f64> {
        self.0.times.clone()
    }
}

fn forced_error(force: &PiecewiseConstant<1>, samples: &[Sample<1>]) -> f64 {
    samples
        .iter()
        .map(|s| {
            let (q, v) = forced_exact(force, s.t);
            (s.q[0] - q).abs() + (s.v[0] - v).abs()
        })
        .fold(0.0, f64::max)
}

// Each switch time appears bit for bit as a step end, no step straddles one,
// and the solution matches the exact piecewise one to the method's accuracy:
// DOPRI5 at tol 1e-10 within 20·tol (as for the free oscillator), the
// order-4 methods at dt = 0.01 within 1e-9 (their smooth-problem error at
// that step is ~1e-10; stepping over a jump would cost O(dt·ΔF) = 1e-2).
#[test]
fn switch_times_are_landed_on_exactly() {
    let force = forced_problem();
    let cases = [
        (Method::dopri5(1e-10, 1e-10), 2e-9),
        (Method::Rk4 { dt: 0.01 }, 1e-9),
        (Method::GaussLegendre { dt: 0.01 }, 1e-9),
    ];
    for (method, tol) in cases {
        let solver = Solver::builder()
            .method(method)
            .t_span(0.0, 6.0)
            .build()
            .unwrap();
        for left in [false, true] {
            let (samples, _) = if left {
                solver.solve_collect(&OSC, &LeftContinuous(force.clone()), s1(1.0), s1(0.0))
            } else {
                solver.solve_collect(&OSC, &force, s1(1.0), s1(0.0))
            }
            .unwrap();
            for &s in &force.times {
                assert!(
                    samples.iter().any(|x| x.t == s),
                    "{method:?}: no step ends on {s}"
                );
                assert!(
                    samples.windows(2).all(|w| !(w[0].t < s && s < w[1].t)),
                    "{method:?}: a step straddles {s}"
                );
            }
            let err = forced_error(&force, &samples);
            println!("{method:?} left-continuous={left}: max error {err:.3e}");
            assert!(err < tol, "{method:?}: error {err:e}");
        }
    }
}

// Energy balance: E(t) − E(0) − W(t), with the work W integrated with the
// state. With DOPRI5 at tol 1e-12 it stays below 1e-10 (energies are O(1)).
#[test]
fn work_closes_the_energy_balance() {
    let force = forced_problem();
    let (samples, _) = Solver::builder()
        .dopri5(1e-12, 1e-12)
        .t_span(0.0, 6.0)
        .output_dt(0.01)
        .build()
        .unwrap()
        .solve_collect(&OSC, &force, s1(1.0), s1(0.0))
        .unwrap();
    let e0 = OSC.energy(1.0, 0.0);
    let worst = samples
        .iter()
        .map(|s| (OSC.energy(s.q[0], s.v[0]) - e0 - s.work).abs())
        .fold(0.0, f64::max);
    let final_work = samples.last().unwrap().work;
    println!("energy balance residual {worst:.3e}, final work {final_work}");
    assert!(final_work.abs() > 0.1, "the force does work");
    assert!(worst < 1e-10, "residual {worst:e}");
}

// Snapshot of the counts for fixed problems, so that a silent change of
// algorithm (tableau, controller, stopping rule) is caught.
#[test]
fn stats_snapshot() {
    let (_, rk4) = run(Method::Rk4 { dt: 0.01 }, 10.0, Output::Every(0.5));
    assert_eq!(
        rk4,
        Stats {
            steps: 1000,
            rejected_steps: 0,
            rhs_evaluations: 4000,
            implicit_iterations: 0,
            outputs: 21,
            ..Stats::default()
        }
    );
    let (_, dp) = run(Method::dopri5(1e-8, 1e-8), 10.0, Output::Every(0.5));
    let (_, gl) = run(Method::GaussLegendre { dt: 0.1 }, 10.0, Output::Every(0.5));
    let force = forced_problem();
    let (_, dp_forced) = Solver::builder()
        .dopri5(1e-8, 1e-8)
        .t_span(0.0, 6.0)
        .build()
        .unwrap()
        .solve_collect(&OSC, &force, s1(1.0), s1(0.0))
        .unwrap();
    println!("dopri5 {dp:?}\ngauss-legendre {gl:?}\ndopri5 forced {dp_forced:?}");
    assert_eq!(dp, SNAPSHOT_DOPRI5);
    assert_eq!(gl, SNAPSHOT_GAUSS_LEGENDRE);
    assert_eq!(dp_forced, SNAPSHOT_DOPRI5_FORCED);
}

// DOPRI5: 6 evaluations per step (FSAL) plus 2 for the initial-step guess
// (k1 and HINIT's Euler probe): 97 · 6 + 2 = 584.
const SNAPSHOT_DOPRI5: Stats = Stats {
    steps: 97,
    rejected_steps: 0,
    rhs_evaluations: 584,
    implicit_iterations: 0,
    outputs: 21,
    jacobians: 0,
    lu_decompositions: 0,
    events: 0,
};
// Gauss–Legendre: 2 evaluations per iteration, plus f(t0, y0) for the first
// guess; 8 iterations per step at h = 0.1 to reach 1e-14.
const SNAPSHOT_GAUSS_LEGENDRE: Stats = Stats {
    steps: 100,
    rejected_steps: 0,
    rhs_evaluations: 1603,
    implicit_iterations: 801,
    outputs: 21,
    jacobians: 0,
    lu_decompositions: 0,
    events: 0,
};
// Forced: 3 switch times, each restarting FSAL with one extra evaluation:
// 64 · 6 + 2 + 3 = 389.
const SNAPSHOT_DOPRI5_FORCED: Stats = Stats {
    steps: 64,
    rejected_steps: 0,
    rhs_evaluations: 389,
    implicit_iterations: 0,
    outputs: 65,
    jacobians: 0,
    lu_decompositions: 0,
    events: 0,
};

// The shared pendulum's period formula against the known value: an
// amplitude of 1 rad lengthens the period by 6.633% (series
// 1 + θ²/16 + 11θ⁴/3072 + 173θ⁶/737280 + …, summed to 1e-6), and DOPRI5 at
// tol 1e-10 returns to the start after one period to 1e-7.
#[test]
fn pendulum_period_is_exact() {
    let pendulum = lagrangian_runtime::test_systems::Pendulum {
        mass: 1.0,
        length: 1.0,
        gravity: 1.0,
    };
    let period = pendulum.period(1.0);
    let series = 1.0 + 1.0 / 16.0 + 11.0 / 3072.0 + 173.0 / 737_280.0 + 22_931.0 / 1_321_205_760.0;
    assert!(
        (period / (2.0 * std::f64::consts::PI) - series).abs() < 2e-6,
        "{period}"
    );
    let (samples, _) = Solver::builder()
        .dopri5(1e-10, 1e-10)
        .t_span(0.0, period)
        .output_times(vec![period])
        .build()
        .unwrap()
        .solve_collect(&pendulum, &ZeroInput, s1(1.0), s1(0.0))
        .unwrap();
    assert!(
        (samples[0].q[0] - 1.0).abs() < 1e-7 && samples[0].v[0].abs() < 1e-7,
        "{:?}",
        samples[0]
    );
}
