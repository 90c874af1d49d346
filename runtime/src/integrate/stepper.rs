//! [`Stepper`]: an integrator advanced one accepted step at a time, with
//! dense output, events and a state that may be replaced between steps.
//!
//! [`Solver::stepper`](super::Solver::stepper) creates one for a system, an
//! input and an initial state; [`Stepper::step`] takes one accepted step
//! (after as many rejected attempts as the method needs) and tells why it
//! stopped there ([`StopReason`]); [`Stepper::interpolate`] evaluates the
//! last step's dense output; [`Stepper::set_state`] replaces (q, q̇) between
//! steps. [`Solver::solve`](super::Solver::solve) is [`Stepper::run`], this
//! loop with the samples at the output times handed to a
//! [`Sink`]:
//!
//! - **Steps** land exactly on the input's switch times and on `t_end`, and
//!   for RK4 and Gauss–Legendre on the output times too.
//! - **Dense output** of the last step: DOPRI5's order-4 interpolant
//!   (`CONTD5`), Radau IIA's collocation polynomial (`CONTR5`), and for RK4
//!   and Gauss–Legendre the cubic Hermite interpolant of the step's end
//!   values and derivatives (order 3; the two derivatives cost two
//!   right-hand-side evaluations, made when the step is first interpolated).
//! - **Events** ([`Event`], added by [`Stepper::add_event`]) are located on
//!   that dense output; see [`event`](super::event).
//! - **Replacing the state** ([`Stepper::set_state`]) invalidates what the
//!   method carries over from the last step: DOPRI5's first-same-as-last
//!   stage, Radau IIA's f(t, y) and Newton starting values,
//!   Gauss–Legendre's stage guess. Reset maps use it, and so can a
//!   correction after every step (a projection onto a constraint):
//!
//! ```
//! use lagrangian_runtime::integrate::Solver;
//! use lagrangian_runtime::integrate::stepper::StopReason;
//! use lagrangian_runtime::test_systems::{HarmonicOscillator, ZeroInput};
//! use nalgebra::SVector;
//!
//! let solver = Solver::builder().dopri5(1e-8, 1e-10).t_span(0.0, 10.0).build()?;
//! let oscillator = HarmonicOscillator { mass: 1.0, stiffness: 1.0 };
//! let v = SVector::<f64, 1>::new;
//! let mut stepper = solver.stepper(&oscillator, &ZeroInput, v(1.0), v(0.0))?;
//! while stepper.step()? != StopReason::End {
//!     // Project onto the energy level q² + q̇² = 1 after every step.
//!     let s = stepper.state();
//!     let r = (s.q[0] * s.q[0] + s.v[0] * s.v[0]).sqrt();
//!     stepper.set_state(s.q / r, s.v / r)?;
//! }
//! let end = stepper.state();
//! assert_eq!(end.t, 10.0);
//! assert!((end.q[0] - 10f64.cos()).abs() < 1e-6);
//! # Ok::<(), lagrangian_runtime::integrate::SimError>(())
//! ```

use nalgebra::SVector;

use super::dopri5::Dopri5;
use super::event::{Event, EventHit, locate, past};
use super::fixed::Fixed;
use super::radau5::Radau5State;
use super::{Run, RunError, SimError, SinkError, Span, State, Stats};
use crate::sink::Sink;
use crate::{Sample, System, input::Input};

/// Why [`Stepper::step`] stopped where it did. When several apply, the first
/// in this list is given.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopReason {
    /// A terminal event: the state is the one at the event, and the run is
    /// over (further calls return [`StopReason::End`]).
    Terminal,
    /// `t_end` is reached (further calls take no step and return `End`).
    End,
    /// One or more events were located in the step ([`Stepper::events`]);
    /// when one resets the state, the step ends at its time with the new
    /// state.
    Event,
    /// The step ended on a switch time of the input.
    Switch,
    /// The step ended on an output time (RK4 and Gauss–Legendre land on
    /// them; DOPRI5 and Radau IIA interpolate and end on one only by chance).
    Output,
    /// An accepted step, nothing else.
    Step,
}

/// The integrator of one method, between steps.
pub(crate) enum MethodState<const N: usize> {
    Fixed(Fixed<N>),
    Dopri5(Dopri5<N>),
    /// On the heap: its Jacobians and LU factors are N × N (67 MB at N =
    /// 1000), which an explicit run must not carry on its stack.
    Radau5(Box<Radau5State<N>>),
}

impl<const N: usize> MethodState<N> {
    /// The solution at the end of the last accepted step.
    fn end_value(&self) -> State<N> {
        match self {
            MethodState::Fixed(m) => *m.y_new(),
            MethodState::Dopri5(m) => *m.y_new(),
            MethodState::Radau5(m) => *m
                .y_new()
                .unwrap_or_else(|| unreachable!("called after a step")),
        }
    }

    /// The state was replaced: nothing carried over from the last step.
    fn forget(&mut self) {
        match self {
            MethodState::Fixed(m) => m.forget(),
            MethodState::Dopri5(m) => m.forget(),
            MethodState::Radau5(m) => m.forget(),
        }
    }
}

/// The last accepted step: its span and where it was cut short by an event
/// (else `span.t_new`); the stepper keeps its start value, the method its
/// end value.
#[derive(Clone, Copy)]
struct LastStep {
    span: Span,
    end: f64,
}

/// The dense output of `last` at t ∈ [span.t, span.t_new].
fn dense_at<S, I, const N: usize, const M: usize>(
    method: &mut MethodState<N>,
    run: &mut Run<'_, S, I>,
    last: &LastStep,
    y0: &State<N>,
    t: f64,
) -> Result<State<N>, SimError>
where
    S: System<N, M> + ?Sized,
    I: Input<N, M> + ?Sized,
{
    if t == last.span.t_new {
        return Ok(method.end_value());
    }
    if t == last.span.t {
        return Ok(*y0);
    }
    match method {
        MethodState::Fixed(m) => m.interpolate(run, &last.span, y0, t),
        MethodState::Dopri5(m) => Ok(m.interpolate(&last.span, y0, t)),
        MethodState::Radau5(m) => Ok(m
            .interpolate(&last.span, t)
            .unwrap_or_else(|| unreachable!("Radau IIA keeps its last step's polynomial"))),
    }
}

/// An integrator for one system, input and initial state, advanced one
/// accepted step at a time: see the [module documentation](self).
pub struct Stepper<'a, S: ?Sized, I: ?Sized, const N: usize, const M: usize> {
    run: Run<'a, S, I>,
    method: MethodState<N>,
    t: f64,
    /// The current state `ys[cur]` and the last step's start value
    /// `ys[1 − cur]`: a step writes its end value into the other slot and
    /// flips `cur`, so neither is copied twice.
    ys: [State<N>; 2],
    cur: usize,
    start_is_switch: bool,
    last: Option<LastStep>,
    events: Vec<Event<'a, N>>,
    /// g of each event at (t, y).
    g: Vec<f64>,
    /// The events located in the last step.
    hits: Vec<EventHit<N>>,
    /// (time, event, rising) of the crossings of the last step.
    crossings: Vec<(f64, usize, bool)>,
    event_tolerance: f64,
    /// Each event's least time between two resets.
    min_interval: Vec<f64>,
    /// Each event's last reset time (−∞ before the first) and count.
    resets: Vec<(f64, u64)>,
    /// A reset applied on the far side of its event's surface: (event,
    /// reset time, g's sign before the crossing); the next step must bring g
    /// back to that sign.
    behind: Option<(usize, f64, f64)>,
    /// The event whose accumulation stopped the run.
    accumulated: Option<usize>,
    /// The output times of the last step not yet handed out: indices
    /// `[from, to)`, or for `Output::Steps` whether the current state is one.
    due: (u64, u64),
    due_step: bool,
    /// Whether every step end is an output (`Output::Steps`).
    every_step: bool,
    /// The next output time not yet due (infinite when none is left).
    next_out: f64,
    finished: bool,
}

impl<'a, S, I, const N: usize, const M: usize> Stepper<'a, S, I, N, M>
where
    S: System<N, M> + ?Sized,
    I: Input<N, M> + ?Sized,
{
    pub(crate) fn new(
        run: Run<'a, S, I>,
        method: MethodState<N>,
        y0: State<N>,
        t0_is_switch: bool,
        event_tolerance: f64,
    ) -> Self {
        let t = run.t0;
        let mut stepper = Stepper {
            run,
            method,
            t,
            ys: [y0; 2],
            cur: 0,
            start_is_switch: t0_is_switch,
            last: None,
            events: Vec::new(),
            g: Vec::new(),
            hits: Vec::new(),
            crossings: Vec::new(),
            event_tolerance,
            min_interval: Vec::new(),
            resets: Vec::new(),
            behind: None,
            accumulated: None,
            due: (0, 0),
            due_step: false,
            every_step: false,
            next_out: f64::NEG_INFINITY,
            finished: false,
        };
        stepper.every_step = stepper.run.outputs.every_step();
        stepper.collect_due();
        stepper
    }

    /// The current time.
    pub fn t(&self) -> f64 {
        self.t
    }

    /// The current time and state, with the work done so far.
    pub fn state(&self) -> Sample<N> {
        sample(self.t, &self.ys[self.cur])
    }

    /// The counts of the run so far.
    pub fn stats(&self) -> Stats {
        self.run.rhs.stats
    }

    /// The events located in the last step, earliest first (empty when it
    /// had none).
    pub fn events(&self) -> &[EventHit<N>] {
        &self.hits
    }

    /// The span [t, t_new] of the last accepted step, ending at the event
    /// that cut it short if one did; `None` before the first step.
    pub fn last_step(&self) -> Option<(f64, f64)> {
        self.last.map(|l| (l.span.t, l.end))
    }

    /// The event whose resets accumulated and ended the run as a terminal
    /// stop ([`Event::stop_at_accumulation`]); `None` otherwise.
    pub fn accumulated(&self) -> Option<usize> {
        self.accumulated
    }

    /// Adds an event and returns its index (as [`EventHit::event`] and
    /// [`SimError::EventNotFinite`] name it). Its g is evaluated at the
    /// current state, so only crossings from here on are events; an error
    /// when that value is not finite, or when its
    /// [`min_interval`](Event::min_interval) is not finite or negative.
    pub fn add_event(&mut self, event: Event<'a, N>) -> Result<usize, SimError> {
        let index = self.events.len();
        let mut event = event;
        let min_interval = event.resolve_min_interval(index, self.event_tolerance)?;
        let g = event.value(index, self.t, &self.ys[self.cur].q, &self.ys[self.cur].v)?;
        self.events.push(event);
        self.g.push(g);
        self.min_interval.push(min_interval);
        self.resets.push((f64::NEG_INFINITY, 0));
        Ok(index)
    }

    /// [`Stepper::add_event`] for a builder chain.
    pub fn with_event(mut self, event: Event<'a, N>) -> Result<Self, SimError> {
        self.add_event(event)?;
        Ok(self)
    }

    /// Replaces (q, q̇) at the current time (the work W is kept). What the
    /// method carries over from the last step is dropped (see the
    /// [module documentation](self)), the events' g are evaluated at the new
    /// state, and [`Stepper::interpolate`] still describes the last step as
    /// it was integrated. Errors when the state or an event's g is not
    /// finite.
    pub fn set_state(&mut self, q: SVector<f64, N>, v: SVector<f64, N>) -> Result<(), SimError> {
        let y = State {
            q,
            v,
            w: self.ys[self.cur].w,
        };
        if !y.is_finite() {
            return Err(SimError::NonFiniteState {
                t: self.t,
                state: y.state_vec(),
                work: y.w,
            });
        }
        self.ys[self.cur] = y;
        self.method.forget();
        self.refresh_events()
    }

    /// The solution at `t` on the dense output of the last accepted step
    /// (before any reset or [`Stepper::set_state`] at its end; see the
    /// [module documentation](self) for each method's interpolant); at the
    /// current time before the first step. An error outside the step.
    pub fn interpolate(&mut self, t: f64) -> Result<Sample<N>, SimError> {
        match self.last {
            Some(last) if t >= last.span.t && t <= last.end => {
                let y0 = self.ys[1 - self.cur];
                let y = dense_at(&mut self.method, &mut self.run, &last, &y0, t)?;
                Ok(sample(t, &y))
            }
            None if t == self.t => Ok(self.state()),
            _ => {
                let (from, to) = self.last_step().unwrap_or((self.t, self.t));
                Err(SimError::OutsideLastStep { t, from, to })
            }
        }
    }

    /// Takes one accepted step and tells why it ended there. After a
    /// terminal event or at `t_end` it takes none and returns
    /// [`StopReason::End`]. Errors carry the time and state (the stepper
    /// should not be stepped further after one).
    ///
    /// Always inlined (into [`Stepper::run`] and a caller's own loop): the
    /// thrust sweep's `run`, monomorphized in `lagrangian-jobs`, called it
    /// out of line, its `Result` through memory; inlined, 3–6 % more
    /// simulations per second (`BENCHMARKS.md`).
    #[inline(always)]
    pub fn step(&mut self) -> Result<StopReason, SimError> {
        self.hits.clear();
        self.due.0 = self.due.1;
        self.due_step = false;
        if self.finished || self.t >= self.run.t_end {
            self.finished = true;
            return Ok(StopReason::End);
        }
        let (t, start_is_switch) = (self.t, self.start_is_switch);
        let y0 = &self.ys[self.cur];
        let span = match &mut self.method {
            MethodState::Fixed(m) => m.step(&mut self.run, t, y0, start_is_switch),
            MethodState::Dopri5(m) => m.step(&mut self.run, t, y0, start_is_switch),
            MethodState::Radau5(m) => m.step(&mut self.run, t, y0, start_is_switch),
        }
        .map_err(|e| e.in_step_from(t, || y0.state_vec()))?;
        self.last = Some(LastStep {
            span,
            end: span.t_new,
        });
        self.cur = 1 - self.cur;
        let mut reason = StopReason::Step;
        let mut cut = None;
        let behind = self.behind.take();
        if !self.events.is_empty() {
            cut = self.locate_events(&span)?;
        }
        if cut.is_none() {
            self.t = span.t_new;
            self.ys[self.cur] = match &self.method {
                MethodState::Fixed(m) => *m.y_new(),
                MethodState::Dopri5(m) => *m.y_new(),
                MethodState::Radau5(m) => *m
                    .y_new()
                    .unwrap_or_else(|| unreachable!("a step was accepted")),
            };
        }
        if let Some(behind) = behind {
            self.check_guard(behind, cut)?;
        }
        let reached_end = self.t == span.t_new;
        if reached_end && span.end_is_switch {
            self.run.pass_switch();
            self.start_is_switch = true;
            reason = StopReason::Switch;
        } else {
            self.start_is_switch = false;
        }
        if self.every_step {
            self.due_step = true;
        } else if self.t >= self.next_out {
            self.collect_due();
            if reason == StopReason::Step && self.run.outputs.at(self.due.1 - 1) == Some(self.t) {
                reason = StopReason::Output;
            }
        }
        if !self.hits.is_empty() {
            reason = StopReason::Event;
        }
        if self.t >= self.run.t_end {
            self.finished = true;
            reason = StopReason::End;
        }
        if cut == Some(true) {
            self.finished = true;
            reason = StopReason::Terminal;
        }
        Ok(reason)
    }

    /// Runs to `t_end` (or a terminal event), handing the samples at the
    /// output times to `sink` in time order, and each step's located events
    /// to [`Sink::event`] after its samples; returns the [`Stats`]. This is
    /// the loop of [`Solver::solve`](super::Solver::solve), which starts it
    /// from a new stepper. It first hands out the samples due at the
    /// current state and not handed out yet (a new stepper's initial ones,
    /// or those of the last step taken by hand); earlier output times are
    /// not emitted.
    pub fn run<K>(&mut self, mut sink: K) -> Result<Stats, RunError>
    where
        K: Sink<N>,
        K::Error: Into<SinkError>,
    {
        let result = (|| {
            self.emit_due(&mut sink)?;
            loop {
                let reason = self.step()?;
                if self.due_step || self.due.0 < self.due.1 {
                    self.emit_due(&mut sink)?;
                }
                for hit in &self.hits {
                    sink.event(hit).map_err(|e| SimError::Sink {
                        t: hit.sample.t,
                        source: e.into(),
                    })?;
                }
                if matches!(reason, StopReason::End | StopReason::Terminal) {
                    return Ok(());
                }
            }
        })();
        let stats = self.run.rhs.stats;
        result.map(|()| stats).map_err(|error| RunError {
            error,
            stats: Box::new(stats),
        })
    }

    /// Hands the samples due since the last step to `sink` (and marks them
    /// handed out): the step end value where an output time is the current
    /// time, the dense output otherwise.
    fn emit_due<K>(&mut self, sink: &mut K) -> Result<(), SimError>
    where
        K: Sink<N>,
        K::Error: Into<SinkError>,
    {
        let mut emit = |run: &mut Run<'_, S, I>, t: f64, y: &State<N>| {
            run.rhs.stats.outputs += 1;
            sink.record(&sample(t, y)).map_err(|e| SimError::Sink {
                t,
                source: e.into(),
            })
        };
        if self.due_step {
            self.due_step = false;
            return emit(&mut self.run, self.t, &self.ys[self.cur]);
        }
        let (from, to) = self.due;
        self.due.0 = to;
        for k in from..to {
            let Some(t_out) = self.run.outputs.at(k) else {
                break;
            };
            if t_out == self.t {
                emit(&mut self.run, t_out, &self.ys[self.cur])?;
            } else {
                let Some(last) = self.last else {
                    unreachable!("output times before the current time follow a step")
                };
                let y0 = &self.ys[1 - self.cur];
                let y = dense_at(&mut self.method, &mut self.run, &last, y0, t_out)?;
                emit(&mut self.run, t_out, &y)?;
            }
        }
        Ok(())
    }

    /// Marks the output times up to the current time as due, and finds the
    /// next one.
    #[inline(never)]
    fn collect_due(&mut self) {
        if self.every_step {
            self.due_step = true;
            return;
        }
        let from = self.run.outputs.index();
        self.next_out = f64::INFINITY;
        while let Some(t_out) = self.run.outputs.peek() {
            if t_out > self.t {
                self.next_out = t_out;
                break;
            }
            self.run.outputs.advance();
        }
        self.due = (from, self.run.outputs.index());
    }

    /// After the step that follows a reset on the far side of event i's
    /// surface (`cut`: what `locate_events` returned for it): g must be back
    /// on its old side (`before`'s sign) at the state the step ended with,
    /// else the guard is violated. A step cut short by event i itself (a
    /// crossing back) passes; one cut short by another event's reset carries
    /// the check over to the next step.
    #[inline(never)]
    fn check_guard(
        &mut self,
        (i, reset_at, before): (usize, f64, f64),
        cut: Option<bool>,
    ) -> Result<(), SimError> {
        let by = self.hits.last().map(|h| h.event);
        let g = match cut {
            None => self.g[i],
            Some(_) if by == Some(i) => return Ok(()),
            Some(false) => {
                if self.behind.is_none() {
                    self.behind = Some((i, reset_at, before));
                }
                return Ok(());
            }
            Some(true) => {
                let y = self.ys[self.cur];
                self.events[i].value(i, self.t, &y.q, &y.v)?
            }
        };
        if past(before, g) {
            return Err(SimError::EventGuardViolated {
                t: self.t,
                state: self.ys[self.cur].state_vec(),
                event: i,
                reset_at,
                g,
            });
        }
        Ok(())
    }

    /// g of every event at the current state.
    fn refresh_events(&mut self) -> Result<(), SimError> {
        for (i, event) in self.events.iter_mut().enumerate() {
            self.g[i] = event.value(i, self.t, &self.ys[self.cur].q, &self.ys[self.cur].v)?;
        }
        Ok(())
    }

    /// Finds the events of the step `span` (into `hits`) and,
    /// when a terminal or resetting one is among them, cuts the step short
    /// at the earliest such: `Some(true)` for a terminal event, `Some(false)`
    /// for a reset (the state is then the reset state at the event time).
    #[inline(never)]
    fn locate_events(&mut self, span: &Span) -> Result<Option<bool>, SimError> {
        let Some(last) = self.last else {
            unreachable!("called after a step")
        };
        let y1 = self.method.end_value();
        let y0 = self.ys[1 - self.cur];
        self.crossings.clear();
        let tol = self.event_tolerance;
        for i in 0..self.events.len() {
            let g_new = self.events[i].value(i, span.t_new, &y1.q, &y1.v)?;
            let g_old = std::mem::replace(&mut self.g[i], g_new);
            let Some(rising) = self.events[i].crosses(g_old, g_new) else {
                continue;
            };
            let (method, run, event) = (&mut self.method, &mut self.run, &mut self.events[i]);
            let mut g = |t: f64| {
                let y = dense_at(method, run, &last, &y0, t)?;
                event.value(i, t, &y.q, &y.v)
            };
            let (lo, hi) = locate(&mut g, span.t, span.t_new, g_old, g_new, tol)?;
            let mut t_event = if lo > span.t { lo } else { hi };
            let guard = span.t + 2.0 * tol;
            if t_event - span.t <= tol && guard < span.t_new {
                // A zero within the tolerance of the step start, as a state
                // left on the surface by a reset gives: if g has its old
                // sign again just after, it was the interpolant's round-off
                // (of order ε·|y| where g is tiny), and the crossing is
                // further on.
                let g_guard = g(guard)?;
                if g_guard != 0.0 && (g_guard > 0.0) == (g_old > 0.0) {
                    let (lo, _) = locate(&mut g, guard, span.t_new, g_guard, g_new, tol)?;
                    t_event = lo;
                }
            }
            self.crossings.push((t_event, i, rising));
        }
        if self.crossings.is_empty() {
            return Ok(None);
        }
        self.crossings
            .sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let acting = self
            .crossings
            .iter()
            .position(|&(_, i, _)| self.events[i].acts());
        let reported = acting.map_or(self.crossings.len(), |p| p + 1);
        for c in 0..reported {
            let (t_event, event, rising) = self.crossings[c];
            let y = dense_at(&mut self.method, &mut self.run, &last, &y0, t_event)?;
            self.hits.push(EventHit {
                event,
                rising,
                sample: sample(t_event, &y),
            });
        }
        self.run.rhs.stats.events += reported as u64;
        let Some(p) = acting else { return Ok(None) };
        let (t_event, i, rising) = self.crossings[p];
        let Some(hit) = self.hits.last().copied() else {
            unreachable!("the acting event was reported")
        };
        let at_event = State {
            q: hit.sample.q,
            v: hit.sample.v,
            w: hit.sample.work,
        };
        self.t = t_event;
        if let Some(l) = self.last.as_mut() {
            l.end = t_event;
        }
        if let (true, MethodState::Fixed(m)) = (t_event < span.t_new, &mut self.method) {
            m.cut_short();
        }
        if self.events[i].is_terminal() {
            self.ys[self.cur] = at_event;
            return Ok(Some(true));
        }
        let (previous, count) = self.resets[i];
        if t_event - previous < self.min_interval[i] {
            if self.events[i].stops_at_accumulation() {
                self.ys[self.cur] = at_event;
                self.accumulated = Some(i);
                return Ok(Some(true));
            }
            return Err(SimError::EventAccumulation {
                t: t_event,
                state: at_event.state_vec(),
                event: i,
                previous,
                min_interval: self.min_interval[i],
                resets: count,
            });
        }
        self.resets[i] = (t_event, count + 1);
        let before = if rising { -1.0 } else { 1.0 };
        if past(
            before,
            self.events[i].value(i, t_event, &at_event.q, &at_event.v)?,
        ) {
            self.behind = Some((i, t_event, before));
        }
        let (q, v) = self.events[i]
            .reset_state(t_event, &at_event.q, &at_event.v)
            .unwrap_or((at_event.q, at_event.v));
        self.ys[self.cur] = at_event;
        self.set_state(q, v)?;
        Ok(Some(false))
    }
}

impl<S: ?Sized, I: ?Sized, const N: usize, const M: usize> std::fmt::Debug
    for Stepper<'_, S, I, N, M>
{
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Stepper")
            .field("t", &self.t)
            .field("q", &self.ys[self.cur].q)
            .field("v", &self.ys[self.cur].v)
            .field("work", &self.ys[self.cur].w)
            .field("events", &self.events)
            .field("stats", &self.run.rhs.stats)
            .finish_non_exhaustive()
    }
}

fn sample<const N: usize>(t: f64, y: &State<N>) -> Sample<N> {
    Sample {
        t,
        q: y.q,
        v: y.v,
        work: y.w,
    }
}
