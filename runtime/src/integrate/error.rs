//! Errors of a simulation run.
//!
//! Every variant that happens during integration carries the time `t` and the
//! state (q then q̇, flattened into a `Vec<f64>` so that the error type has no
//! generic parameters) at which it happened. Times and step sizes print
//! plainly when that is short and in scientific notation otherwise (`1e308`,
//! not 309 digits).

use std::fmt;

use super::stats::Stats;
use crate::MassMatrixError;

/// Boxed error returned by an output sink.
pub type SinkError = Box<dyn std::error::Error + Send + Sync + 'static>;

/// Why a simulation run stopped before reaching `t_end`.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    /// The accelerations could not be computed: the mass matrix is singular,
    /// indefinite, or M or f is not finite. Reported at the last accepted
    /// time `t` with the state there, and the trial time and state of the
    /// stage that failed (an implicit method's trial step may reach far
    /// past where the failure starts).
    #[error(
        "{source} at a stage of the step from t = {} s, the last accepted time (state \
         {state:?}): the stage at t = {} s (stage state {:?})",
        num(.t), num(&.stage.t), .stage.state
    )]
    MassMatrix {
        /// The last accepted time: the start of the step whose stage failed
        /// (the stage's time when the failure was outside a step).
        t: f64,
        /// The state at `t`, q then q̇.
        state: Vec<f64>,
        /// The stage whose evaluation failed: its trial time (at or after
        /// `t`) and state (boxed, so that the error stays small).
        stage: Box<FailedStage>,
        /// What the factorization reported.
        source: MassMatrixError,
    },
    /// The adaptive step size fell below its floor
    /// [`MIN_STEP_FACTOR`](super::MIN_STEP_FACTOR)` · max(|t|, |t_end|)`.
    /// When the step shrank down to it, the solution is probably singular (a
    /// blow-up) or the problem too stiff; when the step is far below it from
    /// the start, the floor itself is the cause: the times are so large that
    /// f64 cannot resolve the steps the system needs (`t_end = 1e308`), and
    /// the message says so.
    #[error(
        "step size {} s at t = {} s is below the smallest step allowed, {} s \
         (1e-14 × max(|t|, |t_end|)): {} (state {state:?})",
        num(.h), num(.t), num(.min_step), step_floor_cause(*.h, *.min_step)
    )]
    StepSizeTooSmall {
        /// Time of the step start.
        t: f64,
        /// The rejected step size.
        h: f64,
        /// The floor it fell below, `1e-14 · max(|t|, |t_end|)`.
        min_step: f64,
        /// The state at `t`, q then q̇.
        state: Vec<f64>,
    },
    /// The state (or the integrated work) became NaN or infinite.
    #[error("state is not finite at t = {} s (state {state:?}, work {})", num(.t), num(.work))]
    NonFiniteState {
        /// Time of the non-finite state.
        t: f64,
        /// The state, q then q̇.
        state: Vec<f64>,
        /// The integrated work at `t`.
        work: f64,
    },
    /// The input law returned NaN or an infinity.
    #[error("input is not finite at t = {} s (input {input:?}, state {state:?})", num(.t))]
    NonFiniteInput {
        /// Time at which the input was evaluated.
        t: f64,
        /// The state passed to the input, q then q̇.
        state: Vec<f64>,
        /// The value the input returned.
        input: Vec<f64>,
    },
    /// The run needed more steps (accepted plus rejected) than `max_steps`.
    #[error("step budget of {max_steps} steps exhausted at t = {} s (state {state:?})", num(.t))]
    MaxStepsExceeded {
        /// Time reached.
        t: f64,
        /// The state at `t`, q then q̇.
        state: Vec<f64>,
        /// The budget that was exhausted.
        max_steps: u64,
    },
    /// The implicit stage equations did not converge within the iteration limit.
    #[error(
        "implicit stage equations did not converge in {iterations} iterations \
         (last increment {increment:e}, tolerance {tolerance:e}) in the step \
         of size {} s from t = {} s (state {state:?})",
        num(.h),
        num(.t)
    )]
    ImplicitNotConverged {
        /// Time of the step start.
        t: f64,
        /// Step size.
        h: f64,
        /// The state at `t`, q then q̇.
        state: Vec<f64>,
        /// Iterations done.
        iterations: u32,
        /// Scaled size of the last increment.
        increment: f64,
        /// The tolerance it had to reach.
        tolerance: f64,
    },
    /// An event function g(t, q, q̇) returned NaN or an infinity.
    #[error(
        "event {event} is not finite at t = {} s (g = {value}, state {state:?})",
        num(.t)
    )]
    EventNotFinite {
        /// Time at which g was evaluated.
        t: f64,
        /// The state passed to g, q then q̇.
        state: Vec<f64>,
        /// The index of the event, in the order the events were added.
        event: usize,
        /// The value g returned.
        value: f64,
    },
    /// A resetting event acted again sooner than its
    /// [`min_interval`](super::event::Event::min_interval) after its
    /// previous reset: its resets accumulate (Zeno behaviour, as a bouncing
    /// ball's impacts do at a finite time), and integrating on would miss
    /// crossings and leave the state beyond the event's surface.
    #[error(
        "event {event} accumulates at t = {} s: its reset acted {resets} times, the last two \
         {} s apart (at {} s and {} s), below its least interval of {} s; the events have an \
         accumulation point (Zeno behaviour), past which crossings cannot be located: end the \
         run there (`Event::stop_at_accumulation`) and continue with a model of the contact \
         (state {state:?})",
        num(.t), num(&(.t - .previous)), num(.previous), num(.t), num(.min_interval)
    )]
    EventAccumulation {
        /// The time of the hit that accumulates.
        t: f64,
        /// The state at the hit, before its reset, q then q̇.
        state: Vec<f64>,
        /// The index of the event, in the order the events were added.
        event: usize,
        /// The time of the event's previous reset.
        previous: f64,
        /// The least interval it fell below.
        min_interval: f64,
        /// How many resets the event made before this hit.
        resets: u64,
    },
    /// A crossing was located on the far side of the event's surface (within
    /// the event tolerance of the step's start) and reset there, and the
    /// next step ended with g still on that side: a crossing after the reset
    /// would not be located, and the state stays beyond the surface (a ball
    /// below the floor). Typically the last of an accumulation of events
    /// whose least interval was set to 0.
    #[error(
        "event {event}'s guard is violated at t = {} s: the crossing located at {} s was reset \
         past the surface and g = {g:e} still has its new sign at the end of the next step, so \
         the crossings that follow cannot be located (an accumulation of events, or a reset \
         that does not turn the motion back) (state {state:?})",
        num(.t), num(.reset_at)
    )]
    EventGuardViolated {
        /// The end of the step after the reset.
        t: f64,
        /// The state there, q then q̇.
        state: Vec<f64>,
        /// The index of the event, in the order the events were added.
        event: usize,
        /// The time of the reset.
        reset_at: f64,
        /// g at `t`.
        g: f64,
    },
    /// [`Stepper::interpolate`](super::stepper::Stepper::interpolate) was
    /// asked for a time outside the last accepted step.
    #[error(
        "cannot interpolate at t = {} s: the last step spans [{}, {}] s",
        num(.t), num(.from), num(.to)
    )]
    OutsideLastStep {
        /// The time asked for.
        t: f64,
        /// Start of the last accepted step (the current time when there is none).
        from: f64,
        /// End of the last accepted step (the current time when there is none).
        to: f64,
    },
    /// An option given to the builder (or a switch time of the input) is invalid.
    #[error("invalid option `{option}`: {reason}")]
    InvalidOption {
        /// Name of the option, as the builder method is called.
        option: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// The output sink returned an error.
    #[error("output sink failed at t = {} s: {source}", num(.t))]
    Sink {
        /// Time of the sample the sink was given.
        t: f64,
        /// The sink's error.
        source: SinkError,
    },
}

/// The stage of a step at which an evaluation failed
/// ([`SimError::MassMatrix`]).
#[derive(Debug, Clone, PartialEq)]
pub struct FailedStage {
    /// The stage's trial time.
    pub t: f64,
    /// The stage's state, q then q̇.
    pub state: Vec<f64>,
}

impl SimError {
    /// The time at which the error happened, if it happened during the run
    /// (`None` for invalid options).
    pub fn time(&self) -> Option<f64> {
        match self {
            SimError::MassMatrix { t, .. }
            | SimError::StepSizeTooSmall { t, .. }
            | SimError::NonFiniteState { t, .. }
            | SimError::NonFiniteInput { t, .. }
            | SimError::MaxStepsExceeded { t, .. }
            | SimError::ImplicitNotConverged { t, .. }
            | SimError::Sink { t, .. }
            | SimError::EventNotFinite { t, .. }
            | SimError::EventAccumulation { t, .. }
            | SimError::EventGuardViolated { t, .. }
            | SimError::OutsideLastStep { t, .. } => Some(*t),
            SimError::InvalidOption { .. } => None,
        }
    }

    /// A failure inside the step from (t, state): [`SimError::MassMatrix`]
    /// gets the step's start as its last accepted time and state.
    #[cold]
    #[inline(never)]
    pub(crate) fn in_step_from(mut self, t0: f64, state0: impl FnOnce() -> Vec<f64>) -> Self {
        if let SimError::MassMatrix { t, state, .. } = &mut self {
            *t = t0;
            *state = state0();
        }
        self
    }

    pub(crate) fn invalid(option: &'static str, reason: impl Into<String>) -> Self {
        SimError::InvalidOption {
            option,
            reason: reason.into(),
        }
    }
}

/// A time, step or value as messages print it: plainly when that is short,
/// otherwise in scientific notation, so that no number prints with hundreds
/// of digits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Num(pub f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let x = self.0;
        if x == 0.0 || !x.is_finite() || (1e-3..1e16).contains(&x.abs()) {
            write!(f, "{x}")
        } else {
            write!(f, "{x:e}")
        }
    }
}

fn num(x: &f64) -> Num {
    Num(*x)
}

/// Why a step fell below its floor: shrunk down to it (a step is cut by at
/// most a factor 10 at a time), or far below it from the start.
fn step_floor_cause(h: f64, min_step: f64) -> &'static str {
    if h < 1e-3 * min_step {
        "the step the run needs is far below that floor, which is set by the magnitude of \
         the times (f64 resolves about 1e-16 of them): shorten the time span or move it \
         nearer to 0"
    } else {
        "the solution is probably singular (a blow-up) or the problem too stiff for this \
         method"
    }
}

/// A [`SimError`] with how far the run got: the [`Stats`] up to the failure,
/// as [`Solver::solve`](super::Solver::solve) returns it.
#[derive(Debug, thiserror::Error)]
#[error(
    "{error} after {} steps ({} rejected, {} right-hand-side evaluations)",
    .stats.steps,
    .stats.rejected_steps,
    .stats.rhs_evaluations
)]
pub struct RunError {
    /// Why the run stopped.
    pub error: SimError,
    /// The counts of the run until it stopped (all zero when it stopped
    /// before the first step); boxed, so that a `Result` carrying this error
    /// stays small.
    pub stats: Box<Stats>,
}

impl From<RunError> for SimError {
    fn from(e: RunError) -> Self {
        e.error
    }
}
