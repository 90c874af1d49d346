//! Radau IIA of order 5 (`integrate::radau5`): accuracy on problems with
//! known solutions, the stiff spring-mass chain against its modal solution,
//! the energy balance, switch-time landing, errors, and the right-hand-side
//! evaluations against DOPRI5 at the same accuracy.

use lagrangian_runtime::integrate::{Method, Output, Solver, Stats};
use lagrangian_runtime::test_systems::{
    FnSystem, HarmonicOscillator, Pendulum, PiecewiseConstant, ZeroInput,
};
use lagrangian_runtime::{Jacobians, MassMatrixError, Sample, System, integrate::SimError};
use nalgebra::{SMatrix, SVector};

type V1 = SVector<f64, 1>;

fn s1(x: f64) -> V1 {
    V1::new(x)
}

/// Radau IIA at (rtol, atol) over [0, t_end] with `output`.
fn radau(rtol: f64, atol: f64, t_end: f64, output: Output) -> Solver {
    Solver::builder()
        .radau5(rtol, atol)
        .t_span(0.0, t_end)
        .output(output)
        .build()
        .unwrap()
}

const OSC: HarmonicOscillator = HarmonicOscillator {
    mass: 1.0,
    stiffness: 1.0,
};

// At rtol 1e-10 over 5 periods, Radau's global error on the oscillator stays
// within 1e-8 at every output (dense output included), and shrinks with the
// tolerance.
#[test]
fn harmonic_oscillator_matches_the_exact_solution() {
    let mut last = f64::INFINITY;
    for rtol in [1e-6, 1e-8, 1e-10] {
        let (samples, stats) = radau(rtol, rtol, 10.0 * std::f64::consts::PI, Output::Every(0.1))
            .solve_collect(&OSC, &ZeroInput, s1(1.0), s1(0.0))
            .unwrap();
        let err = samples
            .iter()
            .map(|s| {
                let (q, v) = OSC.exact(s.t, 1.0, 0.0, 0.0);
                (s.q[0] - q).abs().max((s.v[0] - v).abs())
            })
            .fold(0.0, f64::max);
        println!("rtol {rtol:e}: max error {err:e}, {stats:?}");
        assert_eq!(samples.len(), 316);
        assert!(err < 100.0 * rtol, "rtol {rtol:e}: error {err:e}");
        assert!(err < last, "error did not shrink with the tolerance");
        last = err;
        assert!(stats.jacobians >= 1 && stats.lu_decompositions >= stats.jacobians);
        assert!(stats.implicit_iterations >= stats.steps);
    }
    assert!(last < 1e-8);
}

/// A chain of `N` unit masses on a line, each tied to the next by a spring:
/// k[0] ties mass 0 to the wall, k[i] ties mass i − 1 to mass i. The input
/// is a force on the last mass. M q̈ = −K q + u e_N.
#[derive(Clone, Copy)]
struct Chain<const N: usize> {
    k: [f64; N],
    /// Whether `jacobians` is the exact one (otherwise the default central
    /// differences).
    exact_jacobians: bool,
}

impl<const N: usize> Chain<N> {
    fn stiffness(&self) -> SMatrix<f64, N, N> {
        let mut kk = SMatrix::<f64, N, N>::zeros();
        for i in 0..N {
            kk[(i, i)] += self.k[i];
            if i > 0 {
                kk[(i - 1, i - 1)] += self.k[i];
                kk[(i - 1, i)] -= self.k[i];
                kk[(i, i - 1)] -= self.k[i];
            }
        }
        kk
    }

    /// Eigenvalues ω² and orthonormal mode shapes of K (dense, since
    /// nalgebra's eigen-decomposition needs type-level dimensions).
    fn eigen(&self) -> nalgebra::SymmetricEigen<f64, nalgebra::Dyn> {
        let kk = self.stiffness();
        nalgebra::DMatrix::from_iterator(N, N, kk.iter().copied()).symmetric_eigen()
    }

    /// The modal solution from (q0, v0) at t = 0: with K φ_k = ω_k² φ_k
    /// (unit masses, orthonormal φ_k), q(t) = Σ φ_k (a_k cos ω_k t +
    /// b_k/ω_k sin ω_k t), a_k = φ_kᵀ q0, b_k = φ_kᵀ v0.
    fn exact(
        &self,
        t: f64,
        q0: &SVector<f64, N>,
        v0: &SVector<f64, N>,
    ) -> (SVector<f64, N>, SVector<f64, N>) {
        let eig = self.eigen();
        let (mut q, mut v) = (SVector::zeros(), SVector::zeros());
        for k in 0..N {
            let phi = eig.eigenvectors.column(k);
            let w = eig.eigenvalues[k].sqrt();
            let (a, b) = (phi.dot(q0), phi.dot(v0));
            let (s, c) = (w * t).sin_cos();
            q += phi * (a * c + b / w * s);
            v += phi * (-a * w * s + b * c);
        }
        (q, v)
    }

    /// The mode shapes sorted by frequency, each signed so that its
    /// largest-magnitude entry is positive (as `benches/stiff_chain_scipy.py`
    /// does), and the frequencies.
    fn modes(&self) -> (SMatrix<f64, N, N>, SVector<f64, N>) {
        let eig = self.eigen();
        let mut order: Vec<usize> = (0..N).collect();
        order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
        let mut phi = SMatrix::<f64, N, N>::from_fn(|i, j| eig.eigenvectors[(i, order[j])]);
        for mut col in phi.column_iter_mut() {
            let big = col
                .iter()
                .copied()
                .fold(0.0f64, |a, x| if x.abs() > a.abs() { x } else { a });
            col *= big.signum();
        }
        let w = SVector::<f64, N>::from_fn(|j, _| eig.eigenvalues[order[j]].sqrt());
        (phi, w)
    }
}

impl<const N: usize> System<N, 1> for Chain<N> {
    const COORDINATES: [&'static str; N] = ["x"; N];
    const INPUTS: [&'static str; 1] = ["force"];
    fn mass_matrix(&self, _t: f64, _q: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        SMatrix::identity()
    }
    fn forcing(
        &self,
        _t: f64,
        q: &SVector<f64, N>,
        _v: &SVector<f64, N>,
        u: &SVector<f64, 1>,
    ) -> SVector<f64, N> {
        let mut f = -(self.stiffness() * q);
        f[N - 1] += u[0];
        f
    }
    fn kinetic_energy(&self, _t: f64, _q: &SVector<f64, N>, v: &SVector<f64, N>) -> f64 {
        0.5 * v.norm_squared()
    }
    fn potential_energy(&self, _t: f64, q: &SVector<f64, N>) -> f64 {
        0.5 * q.dot(&(self.stiffness() * q))
    }
    fn generalized_forces(
        &self,
        _t: f64,
        _q: &SVector<f64, N>,
        _v: &SVector<f64, N>,
        u: &SVector<f64, 1>,
    ) -> SVector<f64, N> {
        let mut f = SVector::zeros();
        f[N - 1] = u[0];
        f
    }
    fn momenta(&self, _t: f64, _q: &SVector<f64, N>, v: &SVector<f64, N>) -> SVector<f64, N> {
        *v
    }
    fn jacobians(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        v: &SVector<f64, N>,
        u: &SVector<f64, 1>,
    ) -> Jacobians<N, 1> {
        if !self.exact_jacobians {
            return lagrangian_runtime::linearize::finite_difference_jacobians(
                self, t, q, v, u, 1e-6,
            );
        }
        let mut forcing_u = SMatrix::<f64, N, 1>::zeros();
        forcing_u[N - 1] = 1.0;
        Jacobians {
            forcing_q: -self.stiffness(),
            forcing_v: SMatrix::zeros(),
            forcing_u,
            mass_q: [SMatrix::zeros(); N],
        }
    }
}

/// Stiffness ratio 1e6: soft springs of 1 N/m, stiff ones of 1e6 N/m, so
/// the frequencies spread from 0.47 rad/s to 1414 rad/s.
const CHAIN: Chain<4> = Chain {
    k: [1.0, 1e6, 1.0, 1e6],
    exact_jacobians: true,
};
const CHAIN_T_END: f64 = 20.0;

/// The chain started on its two slow modes (the fast ones are not excited,
/// so the solution is smooth and only the explicit method's stability limit
/// h ω_max ≲ 3.3 sees the stiff springs).
fn chain_start() -> (SVector<f64, 4>, SVector<f64, 4>) {
    let (phi, w) = CHAIN.modes();
    let q0 = phi.column(0) + 0.5 * phi.column(1);
    let v0 = 0.3 * w[1] * phi.column(1);
    (q0, v0)
}

/// Max over the outputs of |q − q_exact| + |q̇ − q̇_exact| (∞-norm).
fn chain_error(samples: &[Sample<4>]) -> f64 {
    let (q0, v0) = chain_start();
    samples
        .iter()
        .map(|s| {
            let (q, v) = CHAIN.exact(s.t, &q0, &v0);
            (s.q - q).amax().max((s.v - v).amax())
        })
        .fold(0.0, f64::max)
}

fn chain_radau(system: &Chain<4>, rtol: f64) -> (Vec<Sample<4>>, Stats) {
    let (q0, v0) = chain_start();
    radau(rtol, rtol, CHAIN_T_END, Output::Every(0.5))
        .solve_collect(system, &ZeroInput, q0, v0)
        .unwrap()
}

fn chain_dopri5(rtol: f64) -> (Vec<Sample<4>>, Stats) {
    let (q0, v0) = chain_start();
    Solver::builder()
        .dopri5(rtol, rtol)
        .t_span(0.0, CHAIN_T_END)
        .output_dt(0.5)
        .build()
        .unwrap()
        .solve_collect(&CHAIN, &ZeroInput, q0, v0)
        .unwrap()
}

// The modal solution itself: it starts at (q0, v0), and with the slow modes
// only the fast ones stay at round-off.
#[test]
fn chain_modal_solution_is_consistent() {
    let (phi, w) = CHAIN.modes();
    println!("frequencies {w:?}");
    assert!(w[3] / w[0] > 2000.0 && w[3] > 1400.0);
    let ratio = (w[3] / w[0]).powi(2);
    println!("stiffness ratio ω_max²/ω_min² = {ratio:e}");
    let (q0, v0) = chain_start();
    println!("q0 = {:?}, v0 = {:?}", q0.as_slice(), v0.as_slice());
    let (q, v) = CHAIN.exact(0.0, &q0, &v0);
    assert!((q - q0).amax() < 1e-14 && (v - v0).amax() < 1e-12);
    assert!(phi.column(3).dot(&q0).abs() < 1e-14);
}

// Accuracy stated: rtol = atol = 1e-8 gives a global error below 1e-6 on
// the stiff chain over 20 s; the finite-difference Jacobian (the default of
// `System::jacobians`) gives the same accuracy.
#[test]
fn stiff_chain_matches_its_modal_solution() {
    for exact_jacobians in [true, false] {
        let system = Chain {
            exact_jacobians,
            ..CHAIN
        };
        let (samples, stats) = chain_radau(&system, 1e-8);
        let err = chain_error(&samples);
        println!("exact Jacobians {exact_jacobians}: error {err:e}, {stats:?}");
        assert_eq!(samples.len(), 41);
        assert_eq!(samples[40].t, CHAIN_T_END);
        assert!(err < 1e-6, "error {err:e}");
    }
}

/// DOPRI5's tolerance for the same accuracy as Radau at 1e-8: DOPRI5's step
/// is held at the stability limit h ω_max ≈ 3.3 whatever the tolerance, and
/// its error is the fast modes it lets grow to the tolerance (measured on this
/// chain: 1.9e-4 at rtol 1e-7, 2.1e-6 at 1e-9, 2.0e-7 at 1e-10, with about
/// 195,000 evaluations each).
const DOPRI_RTOL: f64 = 1e-10;

// The goal of issue 13: at least 10× fewer right-hand-side evaluations than
// DOPRI5 at the same accuracy on a stiff case. Both runs reach a global error
// below 3e-7 against the modal solution (as measured: Radau 1.2e-7 with 903
// evaluations, DOPRI5 2.0e-7 with 190,982); the counts are deterministic.
#[test]
fn stiff_chain_needs_ten_times_fewer_evaluations_than_dopri5() {
    let (radau, radau_stats) = chain_radau(&CHAIN, 1e-8);
    let (dopri, dopri_stats) = chain_dopri5(DOPRI_RTOL);
    let (e_radau, e_dopri) = (chain_error(&radau), chain_error(&dopri));
    let ratio = dopri_stats.rhs_evaluations as f64 / radau_stats.rhs_evaluations as f64;
    println!(
        "Radau5: error {e_radau:e}, {} RHS, {} steps ({} rejected), {} Jacobians, {} LU; \
         DOPRI5: error {e_dopri:e}, {} RHS, {} steps ({} rejected); ratio {ratio:.1}",
        radau_stats.rhs_evaluations,
        radau_stats.steps,
        radau_stats.rejected_steps,
        radau_stats.jacobians,
        radau_stats.lu_decompositions,
        dopri_stats.rhs_evaluations,
        dopri_stats.steps,
        dopri_stats.rejected_steps,
    );
    assert!(e_radau < 3e-7 && e_dopri < 3e-7);
    assert!(ratio >= 10.0, "only {ratio:.1}× fewer evaluations");
}

// A piecewise torque on the pendulum: every step lands on the switch times
// (they appear among the step outputs), and the energy balance
// E(t) − E(0) − W(t) stays within 1e-9 of E(0)'s scale throughout.
#[test]
fn energy_balance_holds_and_switch_times_are_landed_on() {
    let pendulum = Pendulum {
        mass: 1.0,
        length: 1.0,
        gravity: 9.81,
    };
    let input = PiecewiseConstant {
        times: vec![0.7, 2.3, 4.05],
        values: vec![s1(0.0), s1(3.0), s1(-1.5), s1(0.0)],
    };
    let (samples, stats) = radau(1e-10, 1e-10, 6.0, Output::Steps)
        .solve_collect(&pendulum, &input, s1(0.4), s1(0.0))
        .unwrap();
    println!("{stats:?}");
    for &ts in &input.times {
        assert!(samples.iter().any(|s| s.t == ts), "no step ends on {ts}");
    }
    let e0 = pendulum.energy(0.4, 0.0);
    let worst = samples
        .iter()
        .map(|s| (pendulum.energy(s.q[0], s.v[0]) - e0 - s.work).abs())
        .fold(0.0, f64::max);
    let work = samples.last().unwrap().work;
    println!("energy balance worst {worst:e}, work at the end {work}");
    assert!(work.abs() > 0.1, "the torque did work");
    assert!(worst < 1e-9 * e0.abs().max(1.0), "energy balance {worst:e}");
    // With output at every step, one sample per accepted step and t0.
    assert_eq!(samples.len() as u64, stats.steps + 1);
}

// Output times falling inside steps come from the collocation polynomial:
// as accurate as the step ends.
#[test]
fn dense_output_is_as_accurate_as_the_steps() {
    let times: Vec<f64> = (0..=200).map(|i| 0.0371 * i as f64).collect();
    let (samples, _) = radau(1e-9, 1e-9, 7.42, Output::Times(times.clone()))
        .solve_collect(&OSC, &ZeroInput, s1(1.0), s1(0.0))
        .unwrap();
    assert_eq!(samples.iter().map(|s| s.t).collect::<Vec<_>>(), times);
    let err = samples
        .iter()
        .map(|s| (s.q[0] - OSC.exact(s.t, 1.0, 0.0, 0.0).0).abs())
        .fold(0.0, f64::max);
    println!("dense output error {err:e}");
    assert!(err < 1e-7, "{err:e}");
}

// m(t) = 1 − t/2 turns singular at t = 2: the run ends with the mass-matrix
// error at the first stage time past 2 (the steps are long here, q̈ = 0),
// with the state.
#[test]
fn singular_mass_matrix_is_an_error_with_time_and_state() {
    let system = FnSystem {
        mass: |t, _| 1.0 - 0.5 * t,
        force: |_, _| 0.0,
    };
    let err = radau(1e-8, 1e-8, 5.0, Output::Steps)
        .solve_collect(&system, &ZeroInput, s1(0.0), s1(1.0))
        .unwrap_err();
    println!("{err}");
    match err {
        SimError::MassMatrix {
            t,
            state,
            stage,
            source: MassMatrixError::NotPositiveDefinite,
        } => {
            // The failed stage, and the last accepted time before it.
            assert!((2.0..2.5).contains(&stage.t), "stage t = {}", stage.t);
            assert!(t <= 2.0 && t <= stage.t, "t = {t}");
            assert_eq!((state.len(), stage.state.len()), (2, 2));
        }
        other => panic!("unexpected {other:?}"),
    }
}

// q̈ = q³ from q = 1 blows up at t = √2 ≈ 1.414: the Newton iteration stops
// converging and the step shrinks until it is too small, an error with the
// time near the blow-up and the state; no NaN reaches the sink.
#[test]
fn blow_up_ends_in_an_error_not_nan() {
    let system = FnSystem {
        mass: |_, _| 1.0,
        force: |_, q| q * q * q,
    };
    let mut all_finite = true;
    let err = radau(1e-8, 1e-8, 3.0, Output::Steps)
        .solve(
            &system,
            &ZeroInput,
            s1(1.0),
            s1(1.0 / 2f64.sqrt()),
            |s: &Sample<1>| {
                all_finite &= s.q[0].is_finite() && s.v[0].is_finite();
                Ok::<(), std::convert::Infallible>(())
            },
        )
        .unwrap_err();
    println!("{err}");
    assert!(all_finite);
    let t = err.error.time().unwrap();
    assert!((1.3..1.5).contains(&t), "t = {t}");
    assert!(matches!(
        err.error,
        SimError::ImplicitNotConverged { .. }
            | SimError::StepSizeTooSmall { .. }
            | SimError::NonFiniteState { .. }
    ));
}

// The step budget is honoured: accepted plus rejected attempts.
#[test]
fn step_budget_is_an_error() {
    let err = Solver::builder()
        .radau5(1e-10, 1e-10)
        .t_span(0.0, 100.0)
        .max_steps(20)
        .build()
        .unwrap()
        .solve(&OSC, &ZeroInput, s1(1.0), s1(0.0), |_: &Sample<1>| {
            Ok::<(), std::convert::Infallible>(())
        })
        .unwrap_err();
    assert!(matches!(
        err.error,
        SimError::MaxStepsExceeded { max_steps: 20, .. }
    ));
    assert_eq!(err.stats.steps + err.stats.rejected_steps, 20);
}

// The Jacobian and LU counts are part of the run's `Stats` (and zero for
// the other methods).
#[test]
fn radau_reports_jacobians_and_factorizations() {
    let (_, stats) = radau(1e-8, 1e-8, 1.0, Output::Every(0.5))
        .solve_collect(&OSC, &ZeroInput, s1(1.0), s1(0.0))
        .unwrap();
    assert!(matches!(
        radau(1e-8, 1e-8, 1.0, Output::Steps).method(),
        Method::Radau5 { .. }
    ));
    assert!(stats.jacobians > 0 && stats.implicit_iterations > 0);
    assert!(stats.lu_decompositions >= stats.jacobians, "{stats:?}");
    let (_, dopri) = Solver::builder()
        .dopri5(1e-8, 1e-8)
        .t_span(0.0, 1.0)
        .build()
        .unwrap()
        .solve_collect(&OSC, &ZeroInput, s1(1.0), s1(0.0))
        .unwrap();
    assert_eq!((dopri.jacobians, dopri.lu_decompositions), (0, 0));
}

// A high-gain LQR (R = 1e-8) on the inverted pendulum makes the closed loop
// stiff (poles near −1 and −1e4 s⁻¹): Radau takes the feedback's ∂u/∂(q, q̇)
// into its Jacobian and follows DOPRI5 (rtol 1e-10) to 2e-7 rad (measured
// 7.1e-8) with at least 10× fewer evaluations (measured 182×).
#[test]
fn high_gain_feedback_is_integrated_with_few_evaluations() {
    use lagrangian_runtime::lqr::Lqr;
    use nalgebra::DMatrix;
    let pendulum = Pendulum {
        mass: 1.0,
        length: 1.0,
        gravity: 9.81,
    };
    let up = s1(std::f64::consts::PI);
    let lqr = Lqr::design(
        &pendulum,
        0.0,
        up,
        s1(0.0),
        s1(0.0),
        &DMatrix::identity(2, 2),
        &DMatrix::from_element(1, 1, 1e-8),
    )
    .unwrap();
    let poles: Vec<f64> = lqr
        .care()
        .closed_loop_eigenvalues
        .iter()
        .map(|l| l.re)
        .collect();
    println!(
        "K = {:?}, closed-loop poles {poles:?}",
        lqr.gain().as_slice()
    );
    let q0 = up - s1(0.3);
    let (reference, dopri) = Solver::builder()
        .dopri5(1e-10, 1e-10)
        .t_span(0.0, 5.0)
        .output_dt(0.25)
        .build()
        .unwrap()
        .solve_collect(&pendulum, &lqr, q0, s1(0.0))
        .unwrap();
    let (radau, stats) = radau(1e-8, 1e-8, 5.0, Output::Every(0.25))
        .solve_collect(&pendulum, &lqr, q0, s1(0.0))
        .unwrap();
    let worst = radau
        .iter()
        .zip(&reference)
        .map(|(a, b)| (a.q[0] - b.q[0]).abs())
        .fold(0.0, f64::max);
    let ratio = dopri.rhs_evaluations as f64 / stats.rhs_evaluations as f64;
    println!(
        "max |Δθ| {worst:e}; Radau5 {} RHS, {} steps, {} Jacobians, {} Newton iterations; \
         DOPRI5 {} RHS; ratio {ratio:.1}",
        stats.rhs_evaluations,
        stats.steps,
        stats.jacobians,
        stats.implicit_iterations,
        dopri.rhs_evaluations
    );
    assert!(worst < 2e-7, "Δθ {worst:e}");
    assert!(ratio >= 10.0, "ratio {ratio:.1}");
}
