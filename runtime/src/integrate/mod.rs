//! Integrators for [`System`]s driven by an [`Input`].
//!
//! The equations of motion M(t, q) q̈ = f(t, q, q̇, u) are integrated as the
//! first-order system y = (q, q̇, W) with
//!
//! ```text
//! q' = q̇,   q̇' = System::accelerations(t, q, q̇, u),   W' = Q(t, q, q̇, u) · q̇,
//! ```
//!
//! where u = [`Input::input`]`(t, q, q̇)` and Q are the generalized forces. The
//! work W is integrated with the same method as the state, so the energy
//! balance E(t) − E(0) − W(t) measures the integration error alone.
//!
//! Three methods, chosen with [`Method`]:
//!
//! - [`Method::Rk4`]: the classic fixed-step Runge–Kutta method of order 4.
//! - [`Method::Dopri5`]: Dormand–Prince 5(4) with error control, PI step-size
//!   control and dense output of order 4, after Hairer's `dopri5` code.
//! - [`Method::GaussLegendre`]: the 2-stage Gauss–Legendre collocation method,
//!   order 4, implicit and symplectic, for long runs whose energy error must
//!   stay bounded.
//!
//! Every method lands exactly on the input's [`Input::switch_times`] (a step
//! that would cross one is shortened to end on it) and on `t_end`. Inside a
//! step that ends on a switch time the input is evaluated just below it (at the
//! previous `f64`), and a step that starts on one evaluates it just above, so
//! a jump is seen on the correct side whichever way the input treats the
//! switch instant itself.
//!
//! [`Solver::solve`] hands the samples at the requested [`Output`] times, in
//! order, to a [`Sink`] (a closure, a `Vec`, a recorder, a CSV writer), so
//! long runs can stream to disk with bounded memory, and returns the run's
//! [`Stats`]; [`Solver::stepper`] gives the same integration one step at a
//! time, with dense output, events ([`event`]) and a state that may be
//! replaced between steps ([`stepper`]). `solve` is that stepper's loop, so
//! both give the same bits:
//!
//! ```
//! use lagrangian_runtime::integrate::{Method, Solver};
//! use lagrangian_runtime::test_systems::{HarmonicOscillator, ZeroInput};
//! use nalgebra::SVector;
//!
//! let solver = Solver::builder()
//!     .method(Method::dopri5(1e-10, 1e-12))
//!     .t_span(0.0, 10.0)
//!     .output_dt(0.5)
//!     .build()?;
//! let oscillator = HarmonicOscillator { mass: 1.0, stiffness: 1.0 };
//! let (samples, stats) = solver.solve_collect(&oscillator, &ZeroInput, SVector::<f64, 1>::new(1.0), SVector::<f64, 1>::new(0.0))?;
//! assert_eq!(samples.len(), 21);
//! assert_eq!(samples[20].t, 10.0);
//! assert!((samples[20].q[0] - 10.0f64.cos()).abs() < 1e-8);
//! assert!(stats.steps > 0);
//! # Ok::<(), lagrangian_runtime::integrate::SimError>(())
//! ```

mod builder;
mod dopri5;
mod error;
pub mod event;
mod fixed;
mod gauss_legendre;
mod kind;
pub mod radau5;
mod rk4;
pub(crate) mod state;
mod stats;
pub mod stepper;

use nalgebra::SVector;

use crate::{Prepared, Sample, System, input::Input, sink::Sink};
pub use builder::SolverBuilder;
use error::Num;
pub use error::{FailedStage, RunError, SimError, SinkError};
use state::{State, next_down, next_up};
pub use stats::Stats;
use stepper::Stepper;

pub use kind::{MethodKind, UnknownMethod};

/// Default step budget (accepted plus rejected steps) of a run.
pub const DEFAULT_MAX_STEPS: u64 = 10_000_000;
/// Default tolerance of the implicit stage iteration: it stops when
/// h·|ΔK_i| ≤ tol·(1 + |y_i|) for every component i.
pub const DEFAULT_IMPLICIT_TOLERANCE: f64 = 1e-14;
/// Default maximum number of implicit stage iterations per step.
pub const DEFAULT_MAX_ITERATIONS: u32 = 50;
/// The smallest relative tolerance [`SolverBuilder::build`] accepts for
/// [`Method::Dopri5`]: one unit of round-off.
pub const MIN_RTOL: f64 = f64::EPSILON;
/// The adaptive step size may not fall below this times max(|t|, |t_end|).
pub const MIN_STEP_FACTOR: f64 = 1e-14;
/// The most output intervals [`Output::Every`] may ask for (a run of that
/// many samples would take days and, written out, terabytes).
pub const MAX_OUTPUT_INTERVALS: f64 = 1e12;
/// Default tolerance, in seconds, to which events are located on the dense
/// output ([`SolverBuilder::event_tolerance`]).
pub const DEFAULT_EVENT_TOLERANCE: f64 = 1e-12;

/// Which integrator to use, with its own settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Method {
    /// Classic Runge–Kutta of order 4 with fixed step `dt` (shortened to land
    /// on switch times, output times and `t_end`).
    Rk4 {
        /// Step size, > 0.
        dt: f64,
    },
    /// Dormand–Prince 5(4), adaptive, with dense output of order 4.
    Dopri5 {
        /// Relative tolerance, ≥ machine epsilon.
        rtol: f64,
        /// Absolute tolerance, ≥ 0.
        atol: f64,
        /// Initial step; `None` chooses it as Hairer's `hinit` does.
        initial_step: Option<f64>,
        /// Largest step; `None` means `t_end − t0`.
        max_step: Option<f64>,
    },
    /// 2-stage Gauss–Legendre (order 4, symplectic), fixed step `dt`, with
    /// the stage equations solved by fixed-point iteration (see
    /// [`SolverBuilder::implicit_tolerance`]).
    GaussLegendre {
        /// Step size, > 0.
        dt: f64,
    },
    /// Radau IIA of order 5 (implicit, L-stable, adaptive) for stiff
    /// systems, after Hairer's RADAU5: see [`radau5`] (its Jacobian and LU
    /// counts are in [`Stats`]).
    Radau5 {
        /// Relative tolerance, ≥ 10 ε.
        rtol: f64,
        /// Absolute tolerance, ≥ 0.
        atol: f64,
        /// Initial step; `None` is [`radau5::DEFAULT_INITIAL_STEP`].
        initial_step: Option<f64>,
        /// Largest step; `None` means `t_end − t0`.
        max_step: Option<f64>,
    },
}

impl Method {
    /// [`Method::Dopri5`] with automatic initial step and no step limit.
    pub fn dopri5(rtol: f64, atol: f64) -> Self {
        Method::Dopri5 {
            rtol,
            atol,
            initial_step: None,
            max_step: None,
        }
    }

    /// [`Method::Radau5`] with the default initial step and no step limit.
    pub fn radau5(rtol: f64, atol: f64) -> Self {
        Method::Radau5 {
            rtol,
            atol,
            initial_step: None,
            max_step: None,
        }
    }
}

/// When the sink is called.
#[derive(Debug, Clone, PartialEq)]
pub enum Output {
    /// At `t0` and after every accepted step.
    Steps,
    /// Every `dt` from `t0`: t0 + k·dt, computed by multiplication (no
    /// accumulated round-off), and last exactly `t_end`; at most
    /// [`MAX_OUTPUT_INTERVALS`] intervals.
    Every(f64),
    /// At the given times: finite, strictly ascending, within [t0, t_end].
    Times(Vec<f64>),
}

/// Validated output schedule.
#[derive(Debug, Clone, PartialEq)]
enum OutputPlan {
    Steps,
    Every { dt: f64, intervals: u64 },
    Times(Vec<f64>),
}

/// A validated integrator configuration, ready to run any number of times.
#[derive(Debug, Clone, PartialEq)]
pub struct Solver {
    method: Method,
    t0: f64,
    t_end: f64,
    output: OutputPlan,
    max_steps: u64,
    implicit_tolerance: f64,
    max_iterations: u32,
    event_tolerance: f64,
}

impl Solver {
    /// Starts a [`SolverBuilder`].
    pub fn builder() -> SolverBuilder {
        SolverBuilder::new()
    }

    /// The integrator.
    pub fn method(&self) -> Method {
        self.method
    }

    /// Start time.
    pub fn t0(&self) -> f64 {
        self.t0
    }

    /// End time.
    pub fn t_end(&self) -> f64 {
        self.t_end
    }

    /// Integrates from (q0, v0) at `t0` (work 0) to `t_end`, handing the
    /// samples at every output time to `sink` in time order, and returns the
    /// run's [`Stats`].
    ///
    /// The sink is any [`Sink`]: a closure `|s: &Sample<N>| -> Result<(), E>`
    /// (the argument typed, since the bound is the trait), `&mut Vec<Sample<N>>`,
    /// a [`Recorder`](crate::trajectory::Recorder), a
    /// [`CsvSink`](crate::csv::CsvSink), or a pair or triple of them.
    ///
    /// This is [`Solver::stepper`] followed by [`Stepper::run`], the one
    /// run loop of every method. A sink error stops the run with
    /// [`SimError::Sink`]; any error of the system, the input or the
    /// integration stops it with the matching [`SimError`] variant, inside a
    /// [`RunError`] with the [`Stats`] up to the failure; nothing panics.
    ///
    /// ```
    /// use lagrangian_runtime::Sample;
    /// use lagrangian_runtime::integrate::Solver;
    /// use lagrangian_runtime::test_systems::{HarmonicOscillator, ZeroInput};
    /// use nalgebra::SVector;
    ///
    /// let solver = Solver::builder().rk4(0.01).t_span(0.0, 1.0).max_steps(10).build()?;
    /// let oscillator = HarmonicOscillator { mass: 1.0, stiffness: 1.0 };
    /// let v = SVector::<f64, 1>::new;
    /// let e = solver
    ///     .solve(&oscillator, &ZeroInput, v(1.0), v(0.0), |_: &Sample<1>| Ok::<(), std::io::Error>(()))
    ///     .unwrap_err();
    /// assert_eq!(e.stats.steps, 10);
    /// assert!(e.to_string().ends_with("after 10 steps (0 rejected, 40 right-hand-side evaluations)"), "{e}");
    /// # Ok::<(), lagrangian_runtime::integrate::SimError>(())
    /// ```
    pub fn solve<S, I, K, const N: usize, const M: usize>(
        &self,
        system: &S,
        input: &I,
        q0: SVector<f64, N>,
        v0: SVector<f64, N>,
        sink: K,
    ) -> Result<Stats, RunError>
    where
        S: System<N, M> + ?Sized,
        I: Input<N, M> + ?Sized,
        K: Sink<N>,
        K::Error: Into<SinkError>,
    {
        let mut stepper = self
            .stepper(system, input, q0, v0)
            .map_err(|error| RunError {
                error,
                stats: Box::default(),
            })?;
        stepper.run(sink)
    }

    /// An integrator for `system` and `input` from (q0, v0) at `t0` (work 0),
    /// advanced one accepted step at a time by [`Stepper::step`]: see
    /// [`stepper`] for the interface (events, dense output,
    /// replacing the state between steps).
    ///
    /// Fails when (q0, v0) is not finite or the input's switch times are not.
    pub fn stepper<'a, S, I, const N: usize, const M: usize>(
        &'a self,
        system: &'a S,
        input: &'a I,
        q0: SVector<f64, N>,
        v0: SVector<f64, N>,
    ) -> Result<Stepper<'a, S, I, N, M>, SimError>
    where
        S: System<N, M> + ?Sized,
        I: Input<N, M> + ?Sized,
    {
        let y0 = State {
            q: q0,
            v: v0,
            w: 0.0,
        };
        if !y0.is_finite() {
            return Err(SimError::NonFiniteState {
                t: self.t0,
                state: y0.state_vec(),
                work: 0.0,
            });
        }
        let (switches, t0_is_switch) = prepare_switches(input.switch_times(), self.t0, self.t_end)?;
        let run = Run {
            rhs: Rhs {
                system,
                input,
                prepared: system.prepared_values(),
                stats: Stats::default(),
            },
            switches,
            next_switch: 0,
            outputs: OutputCursor {
                plan: &self.output,
                next: 0,
                t0: self.t0,
                t_end: self.t_end,
            },
            t0: self.t0,
            t_end: self.t_end,
            max_steps: self.max_steps,
        };
        let method = match self.method {
            Method::Rk4 { dt } => stepper::MethodState::Fixed(fixed::Fixed::new(
                fixed::FixedKind::Rk4(rk4::Rk4),
                dt,
                self.t0,
                self.t_end,
                &y0,
            )),
            Method::GaussLegendre { dt } => stepper::MethodState::Fixed(fixed::Fixed::new(
                fixed::FixedKind::GaussLegendre(gauss_legendre::GaussLegendre::new(
                    self.implicit_tolerance,
                    self.max_iterations,
                )),
                dt,
                self.t0,
                self.t_end,
                &y0,
            )),
            Method::Dopri5 {
                rtol,
                atol,
                initial_step,
                max_step,
            } => stepper::MethodState::Dopri5(dopri5::Dopri5::new(
                dopri5::Options {
                    rtol,
                    atol,
                    initial_step,
                    max_step: max_step.unwrap_or(self.t_end - self.t0),
                },
                &y0,
            )),
            Method::Radau5 {
                rtol,
                atol,
                initial_step,
                max_step,
            } => {
                let radau = radau5::Radau5::from_method(rtol, atol, initial_step, max_step)?;
                stepper::MethodState::Radau5(radau5::Radau5State::boxed(
                    radau.options(self.t0, self.t_end),
                    &y0,
                ))
            }
        };
        Ok(Stepper::new(
            run,
            method,
            y0,
            t0_is_switch,
            self.event_tolerance,
        ))
    }

    /// [`Solver::solve`] into memory: all samples, in time order, and the
    /// stats (the same as `solve` with a `&mut Vec<Sample<N>>` sink).
    pub fn solve_collect<S, I, const N: usize, const M: usize>(
        &self,
        system: &S,
        input: &I,
        q0: SVector<f64, N>,
        v0: SVector<f64, N>,
    ) -> Result<(Vec<Sample<N>>, Stats), SimError>
    where
        S: System<N, M> + ?Sized,
        I: Input<N, M> + ?Sized,
    {
        let mut samples = Vec::new();
        let stats = self.solve(system, input, q0, v0, &mut samples)?;
        Ok((samples, stats))
    }
}

/// Sorted, deduplicated switch times in (t0, t_end], and whether t0 is one.
fn prepare_switches(
    mut times: Vec<f64>,
    t0: f64,
    t_end: f64,
) -> Result<(Vec<f64>, bool), SimError> {
    if let Some(bad) = times.iter().find(|t| !t.is_finite()) {
        return Err(SimError::invalid(
            "switch_times",
            format!("the input returned a non-finite switch time {bad}"),
        ));
    }
    times.sort_by(f64::total_cmp);
    times.dedup();
    let t0_is_switch = times.contains(&t0);
    times.retain(|&t| t > t0 && t <= t_end);
    Ok((times, t0_is_switch))
}

/// The right-hand side of the first-order system, with its counters.
pub(crate) struct Rhs<'a, S: ?Sized, I: ?Sized> {
    system: &'a S,
    input: &'a I,
    /// The system's values of its parameters alone, computed once per run
    /// ([`System::prepared_values`]; nothing, for a system without them,
    /// whose prepared call is the plain one).
    prepared: Prepared,
    pub stats: Stats,
}

impl<S: ?Sized, I: ?Sized> Rhs<'_, S, I> {
    /// y' at time `t`, with the input evaluated at `t_input` (equal to `t`,
    /// or one ulp beside it at a switch time).
    #[inline]
    pub fn eval<const N: usize, const M: usize>(
        &mut self,
        t: f64,
        t_input: f64,
        y: &State<N>,
    ) -> Result<State<N>, SimError>
    where
        S: System<N, M>,
        I: Input<N, M>,
    {
        if !y.is_finite() {
            return Err(non_finite_state(t, y));
        }
        self.stage(t, t_input, None, y)
    }

    /// The input that every stage of a step from (t, y) may share: when
    /// [`Input::constant_between_switches`], u at `t_input` (the step's
    /// start, one ulp above it on a switch time), tested finite; `None`
    /// otherwise (each stage evaluates its own). A step never crosses a
    /// switch time, so its stages' input times all lie in the open interval
    /// `t_input` is in, and the values are the same.
    #[inline(always)]
    pub fn step_input<const N: usize, const M: usize>(
        &self,
        t: f64,
        t_input: f64,
        y: &State<N>,
    ) -> Result<Option<SVector<f64, M>>, SimError>
    where
        I: Input<N, M>,
    {
        if !self.input.constant_between_switches() {
            return Ok(None);
        }
        let u = self.input.input(t_input, &y.q, &y.v);
        if !crate::all_finite(&u) {
            return Err(input_failure(t, y, &u));
        }
        Ok(Some(u))
    }

    /// [`Rhs::stage_into`] returning the derivative by value, for a method
    /// that keeps its stages in locals (registers and spill slots) rather
    /// than reading back what it stored (see `dopri5::stages`).
    #[inline(always)]
    pub fn stage<const N: usize, const M: usize>(
        &mut self,
        t: f64,
        t_input: f64,
        u: Option<&SVector<f64, M>>,
        y: &State<N>,
    ) -> Result<State<N>, SimError>
    where
        S: System<N, M>,
        I: Input<N, M>,
    {
        let mut out = *y;
        self.stage_into::<N, M, false>(t, t_input, u, y, &mut out)?;
        Ok(out)
    }

    /// [`Rhs::stage`] through [`System::accelerations_and_forces_deferred`]:
    /// a failed solve may come back as a derivative with a value that is
    /// not finite instead of an error. For a method that tests a value
    /// computed from every stage (DOPRI5's error norm) and evaluates the
    /// stages again with [`Rhs::stage`] when that test fails, to report
    /// what it would have.
    #[inline(always)]
    pub fn stage_deferred<const N: usize, const M: usize>(
        &mut self,
        t: f64,
        t_input: f64,
        u: Option<&SVector<f64, M>>,
        y: &State<N>,
    ) -> Result<State<N>, SimError>
    where
        S: System<N, M>,
        I: Input<N, M>,
    {
        let mut out = *y;
        self.stage_into::<N, M, true>(t, t_input, u, y, &mut out)?;
        Ok(out)
    }

    /// y' at time `t` written into `out` (left as it was on an error), with
    /// the input `u` when given (from [`Rhs::step_input`], already tested),
    /// else evaluated at `t_input`; without testing `y` first, for a method
    /// that tests its stages where that is cheap (DOPRI5: the error norm,
    /// which any non-finite stage makes non-finite, and the accepted step).
    /// A failure of the input or of the solve is still attributed to a
    /// non-finite `y` when `y` is one, as [`Rhs::eval`] would, so the errors
    /// are the same; with a finite `y` the results are the same bits. A
    /// non-finite `y` that the system maps to finite values is not reported
    /// here: the caller must test what it accepts. Through
    /// [`System::accelerations_and_forces_deferred`] when `DEFERRED` (see
    /// [`Rhs::stage_deferred`]).
    #[inline(always)]
    pub fn stage_into<const N: usize, const M: usize, const DEFERRED: bool>(
        &mut self,
        t: f64,
        t_input: f64,
        u: Option<&SVector<f64, M>>,
        y: &State<N>,
        out: &mut State<N>,
    ) -> Result<(), SimError>
    where
        S: System<N, M>,
        I: Input<N, M>,
    {
        let u = match u {
            Some(u) => *u,
            None => {
                let u = self.input.input(t_input, &y.q, &y.v);
                if !crate::all_finite(&u) {
                    return Err(input_failure(t, y, &u));
                }
                u
            }
        };
        self.stats.rhs_evaluations += 1;
        let (system, prepared) = (self.system, &self.prepared);
        let values = if DEFERRED {
            system.accelerations_and_forces_deferred(prepared, t, &y.q, &y.v, &u)
        } else {
            system.accelerations_and_forces_prepared(prepared, t, &y.q, &y.v, &u)
        };
        match values {
            Ok((a, forces)) => {
                *out = State {
                    q: y.v,
                    v: a,
                    w: forces.dot(&y.v),
                };
                Ok(())
            }
            Err(source) => Err(solve_failure(t, y, source)),
        }
    }
}

/// [`SimError::NonFiniteState`] at (t, y).
#[cold]
#[inline(never)]
fn non_finite_state<const N: usize>(t: f64, y: &State<N>) -> SimError {
    SimError::NonFiniteState {
        t,
        state: y.state_vec(),
        work: y.w,
    }
}

/// A non-finite input at (t, y): the state's fault when it is not finite.
#[cold]
#[inline(never)]
fn input_failure<const N: usize, const M: usize>(
    t: f64,
    y: &State<N>,
    u: &SVector<f64, M>,
) -> SimError {
    if !y.is_finite() {
        return non_finite_state(t, y);
    }
    SimError::NonFiniteInput {
        t,
        state: y.state_vec(),
        input: u.iter().copied().collect(),
    }
}

/// A failed solve for q̈ at (t, y): the state's fault when it is not finite.
#[cold]
#[inline(never)]
fn solve_failure<const N: usize>(t: f64, y: &State<N>, source: crate::MassMatrixError) -> SimError {
    if !y.is_finite() {
        return non_finite_state(t, y);
    }
    SimError::MassMatrix {
        t,
        state: y.state_vec(),
        stage: Box::new(error::FailedStage {
            t,
            state: y.state_vec(),
        }),
        source,
    }
}

/// An adaptive step that reaches within this factor of a stop is stretched
/// (or cut) onto it.
pub(crate) const STRETCH: f64 = 1.01;

/// The step proposal after an accepted step `h_step` that `lands` on a stop:
/// when it was cut short from the proposal `h` and its error allows growth
/// (`h_new ≥ h_step`), the uncut proposal still holds, which avoids creeping
/// up from a sliver step.
#[inline]
pub(crate) fn keep_uncut_proposal(lands: bool, h_step: f64, h: f64, h_new: f64) -> f64 {
    if lands && h_step < h && h_new >= h_step {
        h_new.max(h)
    } else {
        h_new
    }
}

/// Where a step starts and ends, and whether those are switch times.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Span {
    pub t: f64,
    pub t_new: f64,
    pub start_is_switch: bool,
    pub end_is_switch: bool,
}

impl Span {
    /// Step size.
    pub fn h(&self) -> f64 {
        self.t_new - self.t
    }

    /// Input time for a stage at the step start.
    pub fn input_at_start(&self) -> f64 {
        if self.start_is_switch {
            next_up(self.t)
        } else {
            self.t
        }
    }

    /// Input time for a stage at the step end.
    pub fn input_at_end(&self) -> f64 {
        if self.end_is_switch {
            next_down(self.t_new)
        } else {
            self.t_new
        }
    }
}

/// Output times in order.
pub(crate) struct OutputCursor<'a> {
    plan: &'a OutputPlan,
    next: u64,
    t0: f64,
    t_end: f64,
}

impl OutputCursor<'_> {
    /// Whether the sink wants every step.
    #[inline]
    pub fn every_step(&self) -> bool {
        matches!(self.plan, OutputPlan::Steps)
    }

    /// The next output time not yet emitted.
    #[inline]
    pub fn peek(&self) -> Option<f64> {
        self.at(self.next)
    }

    /// The index of the next output time.
    #[inline]
    pub fn index(&self) -> u64 {
        self.next
    }

    /// The output time of index `k`, if there is one.
    #[inline]
    pub fn at(&self, k: u64) -> Option<f64> {
        match self.plan {
            OutputPlan::Steps => None,
            OutputPlan::Every { dt, intervals } => match k.cmp(intervals) {
                std::cmp::Ordering::Less => Some(self.t0 + k as f64 * dt),
                std::cmp::Ordering::Equal => Some(self.t_end),
                std::cmp::Ordering::Greater => None,
            },
            OutputPlan::Times(times) => usize::try_from(k).ok().and_then(|k| times.get(k)).copied(),
        }
    }

    /// Marks the next output time as emitted.
    #[inline]
    pub fn advance(&mut self) {
        self.next += 1;
    }
}

/// What every method's step needs besides its own state: the right-hand
/// side with its counters, the input's switch times, the output cursor (the
/// fixed-step methods land on output times) and the step budget.
pub(crate) struct Run<'a, S: ?Sized, I: ?Sized> {
    pub rhs: Rhs<'a, S, I>,
    switches: Vec<f64>,
    next_switch: usize,
    pub outputs: OutputCursor<'a>,
    pub t0: f64,
    pub t_end: f64,
    pub max_steps: u64,
}

impl<S: ?Sized, I: ?Sized> Run<'_, S, I> {
    /// The next switch time after the current time, if any.
    pub fn next_switch(&self) -> Option<f64> {
        self.switches.get(self.next_switch).copied()
    }

    /// Marks the next switch time as reached.
    pub fn pass_switch(&mut self) {
        self.next_switch += 1;
    }

    /// The next time a step must end on: a switch time or `t_end`.
    pub fn next_stop(&self) -> f64 {
        self.next_switch().map_or(self.t_end, |s| s.min(self.t_end))
    }

    /// The adaptive step from `t` of proposed size `h`: stretched or cut to
    /// end exactly on the next stop (a switch time or `t_end`) when it
    /// reaches within [`STRETCH`] of it; with whether it does.
    #[inline]
    pub fn landing(&self, t: f64, h: f64, start_is_switch: bool) -> (Span, bool) {
        let stop = self.next_stop();
        let lands = t + STRETCH * h >= stop;
        let t_new = if lands { stop } else { t + h };
        let span = Span {
            t,
            t_new,
            start_is_switch,
            end_is_switch: lands && self.next_switch() == Some(stop),
        };
        (span, lands)
    }

    /// The smallest adaptive step allowed at `t`,
    /// [`MIN_STEP_FACTOR`]` · max(|t|, |t_end|)`.
    #[inline]
    pub fn min_step(&self, t: f64) -> f64 {
        MIN_STEP_FACTOR * t.abs().max(self.t_end.abs())
    }

    /// Fails when the step budget is spent.
    pub fn check_budget<const N: usize>(&self, t: f64, y: &State<N>) -> Result<(), SimError> {
        let stats = &self.rhs.stats;
        if stats.steps + stats.rejected_steps >= self.max_steps {
            Err(SimError::MaxStepsExceeded {
                t,
                state: y.state_vec(),
                max_steps: self.max_steps,
            })
        } else {
            Ok(())
        }
    }
}
