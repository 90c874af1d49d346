//! Errors of a simulation run.
//!
//! Every variant that happens during integration carries the time `t` and the
//! state (q then q̇, flattened into a `Vec<f64>` so that the error type has no
//! generic parameters) at which it happened.

use super::stats::Stats;
use crate::MassMatrixError;

/// Boxed error returned by an output sink.
pub type SinkError = Box<dyn std::error::Error + Send + Sync + 'static>;

/// Why a simulation run stopped before reaching `t_end`.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    /// The accelerations could not be computed: the mass matrix is singular,
    /// indefinite, or M or f is not finite.
    #[error("{source} at t = {t} s (state {state:?})")]
    MassMatrix {
        /// Time of the failed evaluation (a stage time inside the step).
        t: f64,
        /// The stage state, q then q̇.
        state: Vec<f64>,
        /// What the factorization reported.
        source: MassMatrixError,
    },
    /// The adaptive step size fell below `1e-14 · max(|t|, |t_end|)`: the
    /// solution is probably singular (a blow-up) or the problem is too stiff.
    #[error("step size {h:e} s too small at t = {t} s (state {state:?})")]
    StepSizeTooSmall {
        /// Time of the step start.
        t: f64,
        /// The rejected step size.
        h: f64,
        /// The state at `t`, q then q̇.
        state: Vec<f64>,
    },
    /// The state (or the integrated work) became NaN or infinite.
    #[error("state is not finite at t = {t} s (state {state:?}, work {work})")]
    NonFiniteState {
        /// Time of the non-finite state.
        t: f64,
        /// The state, q then q̇.
        state: Vec<f64>,
        /// The integrated work at `t`.
        work: f64,
    },
    /// The input law returned NaN or an infinity.
    #[error("input is not finite at t = {t} s (input {input:?}, state {state:?})")]
    NonFiniteInput {
        /// Time at which the input was evaluated.
        t: f64,
        /// The state passed to the input, q then q̇.
        state: Vec<f64>,
        /// The value the input returned.
        input: Vec<f64>,
    },
    /// The run needed more steps (accepted plus rejected) than `max_steps`.
    #[error("step budget of {max_steps} steps exhausted at t = {t} s (state {state:?})")]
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
         of size {h} s from t = {t} s (state {state:?})"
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
    /// An option given to the builder (or a switch time of the input) is invalid.
    #[error("invalid option `{option}`: {reason}")]
    InvalidOption {
        /// Name of the option, as the builder method is called.
        option: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// The output sink returned an error.
    #[error("output sink failed at t = {t} s: {source}")]
    Sink {
        /// Time of the sample the sink was given.
        t: f64,
        /// The sink's error.
        source: SinkError,
    },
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
            | SimError::Sink { t, .. } => Some(*t),
            SimError::InvalidOption { .. } => None,
        }
    }

    pub(crate) fn invalid(option: &'static str, reason: impl Into<String>) -> Self {
        SimError::InvalidOption {
            option,
            reason: reason.into(),
        }
    }
}

/// A [`SimError`] with how far the run got: the [`Stats`] up to the failure,
/// as [`Solver::solve_with_stats`](super::Solver::solve_with_stats) returns it.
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
    /// before the first step).
    pub stats: Stats,
}

impl From<RunError> for SimError {
    fn from(e: RunError) -> Self {
        e.error
    }
}
