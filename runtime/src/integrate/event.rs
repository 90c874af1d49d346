//! Zero-crossing events of a [`Stepper`](super::stepper::Stepper): a
//! function g(t, q, q̇) whose sign change, in a chosen [`Direction`], is
//! located on the dense output of the step it happens in and then recorded,
//! ends the run, or applies a reset map to the state (an impact).
//!
//! After every accepted step from t to t_new each event's g is evaluated at
//! the step end. A sign change in the event's direction (g < 0 then g ≥ 0 is
//! rising, g > 0 then g ≤ 0 falling) is located on the step's interpolant by
//! the Illinois variant of regula falsi (Dowell & Jarratt 1971, "A modified
//! regula falsi method for computing the root of an equation", *BIT* 11,
//! 168–174), with a bisection whenever a pass does not halve the bracket,
//! until the bracket is at most the solver's
//! [`event_tolerance`](super::SolverBuilder::event_tolerance) wide. The
//! reported time is the end of the bracket on the side where g still has its
//! old sign (so a reset state stays on the side it came from), or the other
//! end when that would be the step's start. A zero within the tolerance of
//! the step's start is checked 2 tolerances later: where g has its old sign
//! again there, that zero was the interpolant's round-off (of order ε·|y|,
//! which is what g is worth right after a reset leaves the state on the
//! surface) and the crossing is located further on. The time is thus within the
//! tolerance of a zero of g along the interpolant; how close that is to the
//! zero of the exact solution is the method's own accuracy (order 4 for
//! DOPRI5's and Radau IIA's dense output, 3 for the Hermite interpolant of
//! RK4 and Gauss–Legendre).
//!
//! Several events in one step are handled earliest first: every located
//! event up to and including the first terminal or resetting one is
//! reported; that one cuts the step short at its time (later crossings of
//! the step are dropped, and found again by later steps if they still
//! happen). A recorded event does not change the integration.
//!
//! A g that returns NaN or an infinity is [`SimError::EventNotFinite`] with
//! the time, the state and the event's index.
//!
//! **Chattering and Zeno behaviour.** Resets that follow each other ever
//! faster (a bouncing ball's impacts accumulate at a finite time) cannot be
//! located one by one: once a flight is shorter than a step, or than the
//! location tolerance, crossings are missed and the state falls through the
//! surface. The stepper never integrates past that as if nothing happened.
//! Two promises:
//!
//! - **Accumulation is detected.** A resetting event that acts again less
//!   than its [`Event::min_interval`] after its previous reset (default
//!   [`DEFAULT_MIN_INTERVAL_FACTOR`] × the solver's event tolerance, 1e-9 s
//!   with the default 1e-12 s: below it each flight carries a location error
//!   of more than 0.1 % of its length, so the sequence of impacts is no
//!   longer resolved) ends the step with [`SimError::EventAccumulation`]
//!   (the event, the time and state at the hit, the two reset times and how
//!   many resets it made), or, with [`Event::stop_at_accumulation`], with a
//!   terminal stop at that hit
//!   ([`StopReason::Terminal`](super::stepper::StopReason::Terminal), the
//!   state at the event before its reset, and
//!   [`Stepper::accumulated`](super::stepper::Stepper::accumulated) saying
//!   which event).
//! - **A guard is never left violated.** When a crossing is located on the
//!   far side of the surface (the zero is within the tolerance of the
//!   step's start, so the state at the event already has g's new sign or is
//!   zero), the reset is applied there; the next accepted step must then
//!   bring g back to its old sign (a reset that reverses the motion does), or
//!   the run ends with [`SimError::EventGuardViolated`]: a crossing after
//!   the reset would not be located. A reset map that itself moves a state
//!   from the old side to the far side is the model's choice and is not
//!   checked.

use nalgebra::SVector;

use super::SimError;
use crate::Sample;

/// Which sign changes of g are events.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    /// From g < 0 to g ≥ 0.
    Rising,
    /// From g > 0 to g ≤ 0.
    Falling,
    /// Either.
    Either,
}

/// The event function's type: g(t, q, q̇).
type EventFn<'a, const N: usize> = dyn FnMut(f64, &SVector<f64, N>, &SVector<f64, N>) -> f64 + 'a;
/// The reset map's type: (t, q, q̇) ↦ (q⁺, q̇⁺).
type ResetFn<'a, const N: usize> =
    dyn FnMut(f64, &SVector<f64, N>, &SVector<f64, N>) -> (SVector<f64, N>, SVector<f64, N>) + 'a;

/// What happens at an event.
enum Action<'a, const N: usize> {
    Record,
    Stop,
    Reset(Box<ResetFn<'a, N>>),
}

/// A zero-crossing event: g, its direction and what it does.
///
/// ```
/// use lagrangian_runtime::integrate::event::Event;
/// // A ball at height q[0] hitting the floor, bouncing back with
/// // restitution 0.8.
/// let bounce = Event::<1>::new(|_t, q, _v| q[0])
///     .falling()
///     .reset(|_t, q, v| (*q, -0.8 * v));
/// # let _ = bounce;
/// ```
pub struct Event<'a, const N: usize> {
    g: Box<EventFn<'a, N>>,
    direction: Direction,
    action: Action<'a, N>,
    /// The least time between two resets; `None`: the solver's default.
    min_interval: Option<f64>,
    /// Whether an accumulation is a terminal stop rather than an error.
    stop_at_accumulation: bool,
}

/// The default least time between two resets of one event, as a multiple of
/// the solver's event tolerance: 1000 (1e-9 s with the default tolerance of
/// 1e-12 s). Each located time is within one tolerance of its zero and the
/// error is passed on to the next flight, so below 1000 tolerances each
/// flight's length is off by more than 0.1 %: the impacts are no longer
/// resolved.
pub const DEFAULT_MIN_INTERVAL_FACTOR: f64 = 1000.0;

impl<'a, const N: usize> Event<'a, N> {
    /// An event at the zeros of g(t, q, q̇), in either direction, recorded.
    pub fn new(g: impl FnMut(f64, &SVector<f64, N>, &SVector<f64, N>) -> f64 + 'a) -> Self {
        Event {
            g: Box::new(g),
            direction: Direction::Either,
            action: Action::Record,
            min_interval: None,
            stop_at_accumulation: false,
        }
    }

    /// The least time, in seconds, between two resets of this event (default
    /// [`DEFAULT_MIN_INTERVAL_FACTOR`] × the solver's event tolerance): a
    /// reset sooner than that after the previous one is an accumulation of
    /// events (Zeno behaviour), [`SimError::EventAccumulation`] or, with
    /// [`Event::stop_at_accumulation`], a terminal stop. Only resetting
    /// events are checked. `0.0` turns the check off (the guard check of the
    /// [module documentation](self) still holds). Must be finite and not
    /// negative, else [`Stepper::add_event`](super::stepper::Stepper::add_event)
    /// refuses the event.
    pub fn min_interval(mut self, seconds: f64) -> Self {
        self.min_interval = Some(seconds);
        self
    }

    /// An accumulation of this event's resets (see [`Event::min_interval`])
    /// ends the run as a terminal event at the hit that accumulates, with
    /// the state there before its reset, instead of an error.
    pub fn stop_at_accumulation(mut self) -> Self {
        self.stop_at_accumulation = true;
        self
    }

    /// The least time between two resets, given the solver's event
    /// tolerance; an error unless finite and not negative.
    pub(crate) fn resolve_min_interval(&mut self, index: usize, tol: f64) -> Result<f64, SimError> {
        let interval = *self
            .min_interval
            .get_or_insert(DEFAULT_MIN_INTERVAL_FACTOR * tol);
        if interval.is_finite() && interval >= 0.0 {
            Ok(interval)
        } else {
            Err(SimError::invalid(
                "min_interval",
                format!(
                    "the least time between two resets of event {index} must be finite and not \
                     negative, not {interval}"
                ),
            ))
        }
    }

    /// Whether an accumulation is a terminal stop.
    pub(crate) fn stops_at_accumulation(&self) -> bool {
        self.stop_at_accumulation
    }

    /// Only sign changes in `direction` are events.
    pub fn direction(mut self, direction: Direction) -> Self {
        self.direction = direction;
        self
    }

    /// Only g going from negative to zero or positive.
    pub fn rising(self) -> Self {
        self.direction(Direction::Rising)
    }

    /// Only g going from positive to zero or negative.
    pub fn falling(self) -> Self {
        self.direction(Direction::Falling)
    }

    /// The event ends the run: [`Stepper::step`](super::stepper::Stepper::step)
    /// returns [`StopReason::Terminal`](super::stepper::StopReason::Terminal)
    /// with the state at the event.
    pub fn terminal(mut self) -> Self {
        self.action = Action::Stop;
        self
    }

    /// At the event the state (q, q̇) is replaced by `map(t, q, q̇)` (the work
    /// W is kept: an impulse's loss is not a work of the generalized forces,
    /// so it shows in the energy balance) and integration restarts from it.
    pub fn reset(
        mut self,
        map: impl FnMut(f64, &SVector<f64, N>, &SVector<f64, N>) -> (SVector<f64, N>, SVector<f64, N>)
        + 'a,
    ) -> Self {
        self.action = Action::Reset(Box::new(map));
        self
    }

    /// g at (t, q, q̇), an error unless finite.
    pub(crate) fn value(
        &mut self,
        index: usize,
        t: f64,
        q: &SVector<f64, N>,
        v: &SVector<f64, N>,
    ) -> Result<f64, SimError> {
        let value = (self.g)(t, q, v);
        if value.is_finite() {
            Ok(value)
        } else {
            Err(SimError::EventNotFinite {
                t,
                state: q.iter().chain(v.iter()).copied().collect(),
                event: index,
                value,
            })
        }
    }

    /// Whether g going from `old` to `new` is a crossing of this event, and
    /// whether it is rising.
    pub(crate) fn crosses(&self, old: f64, new: f64) -> Option<bool> {
        let rising = old < 0.0 && new >= 0.0;
        let falling = old > 0.0 && new <= 0.0;
        match self.direction {
            Direction::Rising if rising => Some(true),
            Direction::Falling if falling => Some(false),
            Direction::Either if rising || falling => Some(rising),
            _ => None,
        }
    }

    /// Whether the event cuts the step short (terminal or resetting).
    pub(crate) fn acts(&self) -> bool {
        !matches!(self.action, Action::Record)
    }

    /// Whether the event ends the run.
    pub(crate) fn is_terminal(&self) -> bool {
        matches!(self.action, Action::Stop)
    }

    /// The reset map applied to (t, q, q̇), if the event has one.
    #[allow(clippy::type_complexity)]
    pub(crate) fn reset_state(
        &mut self,
        t: f64,
        q: &SVector<f64, N>,
        v: &SVector<f64, N>,
    ) -> Option<(SVector<f64, N>, SVector<f64, N>)> {
        match &mut self.action {
            Action::Reset(map) => Some(map(t, q, v)),
            _ => None,
        }
    }
}

impl<const N: usize> std::fmt::Debug for Event<'_, N> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let action = match self.action {
            Action::Record => "record",
            Action::Stop => "terminal",
            Action::Reset(_) => "reset",
        };
        f.debug_struct("Event")
            .field("direction", &self.direction)
            .field("action", &action)
            .field("min_interval", &self.min_interval)
            .field("stop_at_accumulation", &self.stop_at_accumulation)
            .finish_non_exhaustive()
    }
}

/// A located event.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EventHit<const N: usize> {
    /// The event's index, in the order the events were added.
    pub event: usize,
    /// Whether g rose through zero (else it fell).
    pub rising: bool,
    /// The time and the state there, on the dense output (before any reset).
    pub sample: Sample<N>,
}

/// Whether g at `value` is on the far side of a crossing (zero, or of the
/// sign opposite to `before`, g's nonzero value before the crossing).
pub(crate) fn past(before: f64, value: f64) -> bool {
    if before > 0.0 {
        value <= 0.0
    } else {
        value >= 0.0
    }
}

/// Most passes of the root finder; with a bisection at least every other
/// pass, 2 × 1100 passes reach adjacent `f64`s from any bracket.
const MAX_PASSES: u32 = 2200;

/// The zero of `f` in [a, b] (f(a) = fa, f(b) = fb of opposite signs, or fb
/// zero), by Illinois with bisection, to a bracket of width ≤ `tol`: the
/// bracket (lo, hi), f(lo) of fa's sign.
pub(crate) fn locate(
    f: &mut impl FnMut(f64) -> Result<f64, SimError>,
    a: f64,
    b: f64,
    fa: f64,
    fb: f64,
    tol: f64,
) -> Result<(f64, f64), SimError> {
    let (mut lo, mut hi, mut flo, mut fhi) = (a, b, fa, fb);
    // Which side was kept by the last Illinois pass (−1 lo, +1 hi).
    let mut kept = 0i8;
    let mut width = hi - lo;
    let mut passes = 0;
    while hi - lo > tol && passes < MAX_PASSES {
        passes += 1;
        let illinois = passes % 2 == 1 || hi - lo <= 0.5 * width;
        if passes % 2 == 1 {
            width = hi - lo;
        }
        let mut t = if illinois && fhi != flo {
            hi - fhi * (hi - lo) / (fhi - flo)
        } else {
            0.5 * (lo + hi)
        };
        if !(t > lo && t < hi) {
            t = 0.5 * (lo + hi);
            if !(t > lo && t < hi) {
                // lo and hi are adjacent floating-point numbers.
                break;
            }
        }
        let ft = f(t)?;
        if ft == 0.0 || (ft > 0.0) != (flo > 0.0) {
            // Zero in (lo, t]: t is the new hi.
            hi = t;
            fhi = ft;
            if kept == -1 {
                flo *= 0.5;
            }
            kept = -1;
        } else {
            lo = t;
            flo = ft;
            if kept == 1 {
                fhi *= 0.5;
            }
            kept = 1;
        }
    }
    Ok((lo, hi))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The bracket closes on the root of smooth, flat and steep functions,
    /// within the tolerance, from either sign.
    #[test]
    fn locates_roots_to_the_tolerance() {
        let root = 0.3_f64;
        type Case = (&'static str, fn(f64) -> f64);
        let cases: [Case; 4] = [
            ("linear", |t| t - 0.3),
            ("cubic", |t| (t - 0.3).powi(3)),
            ("falling", |t| (0.3 - t) * (1.0 + t * t)),
            ("steep", |t| (50.0 * (t - 0.3)).tanh()),
        ];
        for (name, f) in cases {
            for tol in [1e-6, 1e-12, 1e-15] {
                let mut calls = 0;
                let (lo, hi) = locate(
                    &mut |t| {
                        calls += 1;
                        Ok(f(t))
                    },
                    0.0,
                    1.0,
                    f(0.0),
                    f(1.0),
                    tol,
                )
                .unwrap();
                assert!(lo <= root && root <= hi, "{name}: [{lo}, {hi}]");
                // Adjacent doubles near 0.3 are 5.6e-17 apart, so a bracket
                // of two ulps is the tightest possible for tol = 1e-15.
                assert!(hi - lo <= tol.max(2e-16), "{name}: width {}", hi - lo);
                assert!(
                    (f(lo) > 0.0) == (f(0.0) > 0.0),
                    "{name}: lo on the old side"
                );
                assert!(calls < 200, "{name}: {calls} evaluations at tol {tol:e}");
            }
        }
    }
}
